//! Loading in the background and preparing environments off the UI thread: starting
//! loads, installing what they produce, and preparing parts a changed scene needs.

use super::{EnvInfo, ViewerApp};
use crate::gpu_view::ViewerGpu;
use crate::loader::{Loaded, Loading, Poll, Source};
use crate::settings::ObjectChoice;
use envmap_core::model::placed::PlacedModel;
use envmap_core::{Needs, PreparedEnvironment, Scene, Transform};

impl ViewerApp {
    /// Start loading `spec` in the background; the current environment stays meanwhile.
    pub fn load(&mut self, ctx: &egui::Context, spec: String, now: f64) {
        let stamp = modified(&spec);
        if let Some((_, _, env)) = self.recent.iter().find(|(s, t, _)| *s == spec && *t == stamp) {
            // Shown a moment ago and unchanged on disk: no need to decode it again.
            self.env_text = spec.clone();
            self.loading_env = None;
            self.ready = Some((spec, env.clone()));
            ctx.request_repaint();
            return;
        }
        self.load_source(ctx, Source::Spec(spec), now);
    }

    /// Start loading the glTF model at `path`; `model_f0` takes F0 from its materials.
    pub fn load_model(&mut self, ctx: &egui::Context, path: String, now: f64) {
        self.load_source(ctx, Source::ModelPath(path), now);
    }

    /// Queue a model load to start on the next frame (a second load may be running), with
    /// `more` models placed into its space (the main object's transform, and theirs).
    pub(super) fn queue_model(
        &mut self,
        path: String,
        model_f0: bool,
        more: Option<(Transform, Vec<PlacedModel>)>,
    ) {
        self.settings.material.f0_from_model = model_f0;
        let seq = self.request(true);
        let _ = self.incoming_tx.send(super::files::Incoming {
            seq,
            model: true,
            source: match more {
                Some((at, others)) => Source::ModelParts(path, at, others),
                None => Source::ModelPath(path),
            },
        });
        self.ctx.request_repaint();
    }

    /// Start loading `spec`, from outside a frame (the page's JavaScript API).
    pub fn request_load(&mut self, spec: String) {
        let (ctx, now) = (self.ctx.clone(), self.ctx.input(|i| i.time));
        self.load(&ctx, spec, now);
    }

    /// Start loading `source` in the background; what is on screen stays meanwhile. A load
    /// of the same kind still running is cancelled: the last request wins.
    pub fn load_source(&mut self, ctx: &egui::Context, source: Source, now: f64) {
        let budget = self.settings.budget();
        if source.is_model() {
            self.loading_model = Some(Loading::start(source, Needs::NOTHING, budget, now, ctx));
            return;
        }
        self.env_text = source.label();
        // A recent environment queued for install is superseded too, and so is the one
        // asked for at start: what arrives now is a switch from what is on screen.
        self.ready = None;
        self.placeholder_env = false;
        // The harmonics are prepared with the load when the scene shows diffuse light; what
        // depends on the format (the fallback chains) follows once the file is decoded.
        let needs = Needs { sh9: self.cpu_needs(false).sh9, ..Needs::NOTHING };
        self.loading_env = Some(Loading::start(source, needs, budget, now, ctx));
    }

    pub(super) fn install_model(
        &mut self,
        rs: Option<&egui_wgpu::RenderState>,
        model: envmap_core::model::Model,
    ) {
        let Some(rs) = rs else { return };
        let mut renderer = rs.renderer.write();
        let Some(gpu) = renderer.callback_resources.get_mut::<ViewerGpu>() else { return };
        match gpu.set_model(&rs.device, &rs.queue, &model) {
            Ok(()) => {
                let label = format!(
                    "{} ({} vertices, {} triangles)",
                    model.label,
                    model.vertex_count(),
                    model.triangle_count()
                );
                self.model = Some((label, model.center(), model.radius()));
                self.model_warnings = model.warnings.clone();
                self.settings.model = Some(model.label.clone());
                self.settings.object = ObjectChoice::Model;
                if !std::mem::take(&mut self.keep_camera) {
                    self.settings.camera = self.framed(self.settings.camera);
                }
                self.last_error = None;
                self.pick_model = Some(std::sync::Arc::new(model));
            }
            Err(e) => self.last_error = Some(e.to_string()),
        }
    }

    pub(super) fn install(
        &mut self,
        rs: Option<&egui_wgpu::RenderState>,
        env: &PreparedEnvironment,
        spec: &str,
    ) {
        let Some(rs) = rs else { return };
        let mut renderer = rs.renderer.write();
        let Some(gpu) = renderer.callback_resources.get_mut::<ViewerGpu>() else { return };
        match gpu.set_environment(&rs.device, &rs.queue, env) {
            Ok(()) => {
                self.prepared = Some(env.clone());
                let cube = env.cube();
                // The environment shown until now (none at start, or the placeholder sky,
                // when the settings' probe stays as remembered or chosen).
                if let Some(from) = self.env.as_ref().filter(|_| !self.placeholder_env) {
                    self.settings.probe = super::panel::probe_for(self.settings.probe, &from.label, spec);
                }
                self.placeholder_env = false;
                self.env = Some(EnvInfo { label: spec.to_string(), size: cube.size(), hdr: cube.is_hdr() });
                self.settings.env = spec.to_string();
                self.env_text = spec.to_string();
                self.last_error = None;
            }
            Err(e) => self.last_error = Some(e.to_string()),
        }
    }

    /// What the CPU must prepare of an environment (HDR or not) for the current settings,
    /// the compare mode's panes included.
    pub(super) fn cpu_needs(&self, hdr: bool) -> Needs {
        let Some(renderable) = self.renderable else { return Needs::NOTHING };
        let mut scene = self.settings.scene();
        let needs = renderable.cpu_needs(&scene, hdr);
        scene.material.env_mapping = true;
        needs.union(renderable.cpu_needs(&scene, hdr))
    }

    /// The scene as it can be drawn this frame: a part of the environment still being
    /// prepared off the UI thread (diffuse light just switched on) is left out until it
    /// arrives, a frame or two later.
    pub(super) fn drawable(&self, scene: Scene) -> Scene {
        let mut scene = self.with_drawable_probes(scene);
        let (Some(env), Some(renderable)) = (&self.prepared, self.renderable) else { return scene };
        let missing = env.missing(renderable.cpu_needs(&scene, env.cube().is_hdr()));
        if missing.sh9 {
            scene.diffuse_ibl = false;
        }
        if missing.prefiltered || missing.mips {
            scene.material.roughness = 0.0;
        }
        scene
    }

    /// Start preparing what the settings need and the environment on screen lacks, and
    /// take the result when it is ready.
    pub(super) fn prepare_missing(
        &mut self,
        rs: Option<&egui_wgpu::RenderState>,
        ctx: &egui::Context,
        now: f64,
    ) {
        if let Some(job) = &mut self.preparing {
            match job.poll() {
                Poll::Pending => return,
                Poll::Done(result) => {
                    self.preparing = None;
                    match result {
                        // Only for the environment still on screen.
                        Ok(Loaded::Env(env, _))
                            if self.prepared.as_ref().is_some_and(|p| p.key() == env.key()) =>
                        {
                            let spec = self.settings.env.clone();
                            self.install(rs, &env, &spec);
                        }
                        Ok(_) => {}
                        Err(e) => self.last_error = Some(e),
                    }
                }
            }
        }
        let Some(env) = &self.prepared else { return };
        let needs = self.cpu_needs(env.cube().is_hdr());
        if !env.has(needs) {
            let source = Source::Prepare(Box::new(env.clone()));
            self.preparing = Some(Loading::start(source, needs, self.settings.budget(), now, ctx));
        }
    }

    /// Keep `env` among the recently prepared environments (the last few).
    fn remember(&mut self, spec: &str, env: &PreparedEnvironment) {
        const KEPT: usize = 3;
        self.recent.retain(|(s, _, _)| s != spec);
        self.recent.push((spec.to_string(), modified(spec), env.clone()));
        if self.recent.len() > KEPT {
            self.recent.remove(0);
        }
    }

    pub(super) fn poll_loading(
        &mut self,
        rs: Option<&egui_wgpu::RenderState>,
        ctx: &egui::Context,
        now: f64,
    ) {
        if let Some((spec, env)) = self.ready.take() {
            self.install(rs, &env, &spec);
        }
        while let Ok(incoming) = self.incoming.try_recv() {
            // A pick or drop superseded by a newer one of its kind is dropped unread.
            if self.is_newest(&incoming) {
                if let Source::Failed(e) = incoming.source {
                    self.last_error = Some(e);
                    continue;
                }
                self.load_source(ctx, incoming.source, now);
            }
        }
        self.prepare_missing(rs, ctx, now);
        if let Some(Poll::Done(result)) = self.loading_env.as_mut().map(Loading::poll) {
            let spec = self.loading_env.take().map(|l| l.spec.clone()).unwrap_or_default();
            match result {
                Ok(Loaded::Env(env, notes)) => {
                    self.remember(&spec, &env);
                    self.install(rs, &env, &spec);
                    self.env_notes = notes;
                }
                Ok(Loaded::Model(_)) => {}
                Err(e) => {
                    // What was on screen stays, and is no longer only holding a place.
                    self.placeholder_env = false;
                    self.last_error = Some(e);
                    self.env_text = self.settings.env.clone();
                }
            }
        }
        if let Some(Poll::Done(result)) = self.loading_model.as_mut().map(Loading::poll) {
            self.loading_model = None;
            match result {
                Ok(Loaded::Model(model)) => self.install_model(rs, *model),
                Ok(Loaded::Env(..)) => {}
                // The model on screen stays.
                Err(e) => self.last_error = Some(e),
            }
        }
    }
}

/// When the file or folder `spec` names was last changed (`None` for built-ins, and for
/// what cannot be read, which then never matches a cached entry's time by accident).
fn modified(spec: &str) -> Option<std::time::SystemTime> {
    if spec.starts_with("builtin:") {
        return None;
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::fs::metadata(spec).and_then(|m| m.modified()).ok()
    }
    #[cfg(target_arch = "wasm32")]
    None
}
