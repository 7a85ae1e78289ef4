//! The scene's reflection probes in the viewer: their baked cube maps loaded and given to
//! the renderer, or captured from the scene on the GPU (*Bake probes here*, both
//! platforms), and the scene drawn without them (with a note saying why) where they
//! cannot be: not baked yet, a cube that does not load, the browser's baked files (it
//! reads no paths), or dynamic reflections on (the two are not blended together). A probe
//! set to *Search by depth* whose cube keeps no distances is drawn box-projected, with a
//! note.

use super::ViewerApp;
use crate::gpu_view::ViewerGpu;
use envmap_core::{PreparedEnvironment, Scene};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Where a bake's cubes arrive (the browser's after its readbacks map), one a probe.
pub type BakeSlot = Arc<Mutex<Option<Result<Vec<envmap_core::CubeMap>, String>>>>;

/// Face size and samples a texel side of a bake in the viewer (`envmap bake-probes`'s
/// default).
pub const BAKE_HERE: (u32, u32) = (128, 2);

/// The cube maps the renderer holds for the probes, and for which.
#[derive(Default)]
pub struct ProbeCubes {
    /// The cube paths they were loaded for (one a probe, in the scene's order).
    pub for_cubes: Option<Vec<Option<PathBuf>>>,
    /// The renderer holds a cube for every probe.
    pub installed: bool,
    /// Why the probes are not drawn, when they are not.
    pub note: Option<String>,
    /// For each installed cube, whether it keeps no distances (alpha 1 everywhere).
    pub flat: Vec<bool>,
    /// Which probes searched by depth are drawn box-projected for want of distances.
    pub depth_note: Option<String>,
    /// The cubes as loaded, for the truth window's CPU pictures.
    pub prepared: Vec<PreparedEnvironment>,
    /// The weights overlay as the renderer last had it.
    pub overlay: Option<bool>,
    /// A bake whose cubes have not been installed yet.
    pub baking: Option<BakeSlot>,
    /// *Bake probes here* was pressed (the bake needs the GPU, which the panel has not).
    pub bake_asked: bool,
}

impl ViewerApp {
    /// Load and install the probes' cubes when the probes' cube paths changed.
    pub(super) fn sync_probes(&mut self, rs: Option<&egui_wgpu::RenderState>) {
        let flat: Vec<usize> = (self.settings.probes.iter().zip(&self.probes.flat).enumerate())
            .filter(|(_, (p, flat))| p.parallax == envmap_core::Parallax::Depth && **flat)
            .map(|(i, _)| i + 1)
            .collect();
        self.probes.depth_note = (!flat.is_empty()).then(|| {
            let n: Vec<String> = flat.iter().map(|i| i.to_string()).collect();
            format!(
                "probe {} searched by depth, but its cube keeps no distances: drawn box-projected (Bake probes here, or envmap bake-probes)",
                n.join(", ")
            )
        });
        if std::mem::take(&mut self.probes.bake_asked) {
            self.bake_probes_here(rs);
        }
        let want: Vec<Option<PathBuf>> = self.settings.probes.iter().map(|p| p.cube.clone()).collect();
        if let Some(slot) = &self.probes.baking
            && let Some(result) = slot.lock().ok().and_then(|mut r| r.take())
        {
            self.probes.baking = None;
            match result {
                Ok(cubes) if cubes.len() == want.len() => {
                    self.probes.for_cubes = Some(want);
                    self.install_probe_cubes(rs, cubes);
                }
                Ok(_) => {
                    self.probes.note = Some("the probes changed while they were baked: bake again".into())
                }
                Err(e) => self.probes.note = Some(format!("probes not baked: {e}")),
            }
            return;
        }
        if self.probes.for_cubes.as_ref() == Some(&want) {
            let on = self.settings.probe_weights;
            if self.probes.installed
                && self.probes.overlay != Some(on)
                && let Some(rs) = rs
                && let Some(gpu) = rs.renderer.write().callback_resources.get_mut::<ViewerGpu>()
            {
                gpu.set_probe_overlay(on);
                self.probes.overlay = Some(on);
            }
            return;
        }
        let Some(rs) = rs else { return };
        self.probes = ProbeCubes { for_cubes: Some(want.clone()), ..ProbeCubes::default() };
        if want.is_empty() {
            if let Some(gpu) = rs.renderer.write().callback_resources.get_mut::<ViewerGpu>() {
                let _ = gpu.set_probes(&rs.device, &rs.queue, &[]);
            }
            return;
        }
        match self.load_probe_cubes(&want) {
            Ok(cubes) => self.install_probe_cubes(Some(rs), cubes),
            Err(e) => self.probes.note = Some(format!("probes not drawn: {e}")),
        }
    }

    /// Give the renderer `cubes`, one a probe in the scene's order.
    fn install_probe_cubes(&mut self, rs: Option<&egui_wgpu::RenderState>, cubes: Vec<envmap_core::CubeMap>) {
        let Some(rs) = rs else { return };
        let mut renderer = rs.renderer.write();
        let Some(gpu) = renderer.callback_resources.get_mut::<ViewerGpu>() else { return };
        let mut rough = self.settings.scene();
        rough.material.roughness = 0.5;
        let prepared: Vec<PreparedEnvironment> = cubes
            .into_iter()
            .map(|c| {
                let needs = gpu.cpu_needs(&rough, c.is_hdr());
                PreparedEnvironment::with(c, needs)
            })
            .collect();
        let refs: Vec<&PreparedEnvironment> = prepared.iter().collect();
        match gpu.set_probes(&rs.device, &rs.queue, &refs) {
            Ok(()) => {
                (self.probes.installed, self.probes.overlay, self.probes.note) = (true, None, None);
                self.probes.flat = prepared.iter().map(|e| !e.cube().has_alpha()).collect();
                self.probes.prepared = prepared;
            }
            Err(e) => self.probes.note = Some(format!("probes not drawn: {e}")),
        }
    }

    /// Capture every probe's cube from the scene as it is now on the GPU (128² faces, 2 x 2
    /// texels drawn a texel, as `envmap bake-probes`); they are drawn once read back, and
    /// not saved (`envmap bake-probes` writes them).
    pub(super) fn bake_probes_here(&mut self, rs: Option<&egui_wgpu::RenderState>) {
        let Some(rs) = rs else { return };
        if self.prepared.is_none() {
            self.probes.note = Some("probes not baked: the environment is still loading".into());
            return;
        }
        let scene = self.settings.scene();
        let slot = BakeSlot::default();
        let mut renderer = rs.renderer.write();
        let Some(gpu) = renderer.callback_resources.get_mut::<ViewerGpu>() else { return };
        #[cfg(not(target_arch = "wasm32"))]
        {
            let cubes =
                gpu.capture_probes(&rs.device, &rs.queue, &scene, BAKE_HERE).map_err(|e| e.to_string());
            if let Ok(mut s) = slot.lock() {
                *s = Some(cubes);
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let unread = match gpu.capture_probes_unread(&rs.device, &rs.queue, &scene, BAKE_HERE) {
                Ok(u) => u,
                Err(e) => {
                    self.probes.note = Some(format!("probes not baked: {e}"));
                    return;
                }
            };
            let (done, device, ctx, gl) = (slot.clone(), rs.device.clone(), self.ctx.clone(), gpu.is_gl());
            wasm_bindgen_futures::spawn_local(async move {
                let result = async {
                    let mut cubes = Vec::with_capacity(unread.len());
                    for probe in &unread {
                        for buffer in &probe.buffers {
                            crate::gpu_view::map_for_reading(buffer, probe.bytes(), &device, gl).await?;
                        }
                        cubes.push(probe.cube().map_err(|e| e.to_string())?);
                    }
                    Ok::<_, String>(cubes)
                }
                .await;
                if let Ok(mut s) = done.lock() {
                    *s = Some(result);
                }
                ctx.request_repaint();
            });
        }
        self.probes.baking = Some(slot);
    }

    /// Whether a bake is running.
    pub fn baking_probes(&self) -> bool {
        self.probes.baking.is_some()
    }

    /// Each probe's cube map from its file (the viewer reads them as it reads environments).
    #[cfg(not(target_arch = "wasm32"))]
    fn load_probe_cubes(&self, paths: &[Option<PathBuf>]) -> Result<Vec<envmap_core::CubeMap>, String> {
        let opts =
            envmap_core::LoadOptions { memory_budget: self.settings.memory_budget, ..Default::default() };
        paths
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let p = p.as_ref().ok_or_else(|| {
                    format!("probe {} has no cube map (bake them: envmap bake-probes SCENE --out DIR)", i + 1)
                })?;
                envmap_core::load_environment(&p.display().to_string(), &opts)
                    .map_err(|e| format!("probe {}: {e}", i + 1))
            })
            .collect()
    }

    /// The browser reads no files by path: its probes are drawn once baked here.
    #[cfg(target_arch = "wasm32")]
    fn load_probe_cubes(&self, _: &[Option<PathBuf>]) -> Result<Vec<envmap_core::CubeMap>, String> {
        Err("the browser reads no baked cube maps from a scene file: press Bake probes here to capture them on the GPU".into())
    }

    /// `scene` as it can be drawn: without probes where their cubes are not installed, or
    /// with dynamic reflections on; box-projected where a cube keeps no distances.
    pub(super) fn with_drawable_probes(&self, mut scene: Scene) -> Scene {
        if !self.probes.installed || scene.dynamic.on {
            scene.probes.clear();
        }
        for (p, _) in scene.probes.iter_mut().zip(&self.probes.flat).filter(|(_, flat)| **flat) {
            p.parallax = envmap_core::Parallax::Box;
        }
        scene
    }
}

impl ViewerApp {
    /// Whether the scene's probes are drawn (their cubes loaded and given to the renderer).
    pub fn probes_drawn(&self) -> bool {
        self.probes.installed && !self.settings.probes.is_empty()
    }

    /// Capture the probes' cubes on the GPU at the next frame (*Bake probes here*).
    pub fn ask_probe_bake(&mut self) {
        self.probes.bake_asked = true;
    }

    /// Why the scene's probes are not drawn, where they are not, or not as asked.
    pub fn probe_note(&self) -> Option<&str> {
        self.probes.note.as_deref().or(self.probes.depth_note.as_deref())
    }
}
