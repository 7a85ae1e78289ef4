//! Loading environments and models without freezing the UI.
//!
//! On the desktop the decode runs on a worker thread and what is on screen stays until
//! the new one is ready. The browser has no threads here: the decode runs on the UI
//! thread, but only after one frame has shown the loading indicator.
//!
//! An environment is prepared where it is loaded ([`PreparedEnvironment`]: the content
//! key, and the derived parts the scene needs from the CPU), so the UI thread only
//! uploads it. A part needed later (diffuse light switched on) is prepared the same way,
//! from a cheap clone of the environment on screen ([`Source::Prepare`]).
//!
//! Each load holds a [`Cancel`] flag that it raises when it is dropped: the app keeps one
//! load per kind (environment, model), so a newer request replaces the older one, whose
//! worker stops at its next checkpoint. A worker that panics reports the panic as an
//! error; what is on screen stays.

use envmap_core::load::Cancel;
use envmap_core::model::{Model, ModelLimits};
use envmap_core::{LoadOptions, Needs, PreparedEnvironment};
use std::sync::mpsc::{Receiver, TryRecvError, channel};

/// How loads may use memory: the viewer's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Most bytes of decoded data a load may hold.
    pub memory: u64,
    /// Face size to resample environments to, if any.
    pub face_size: Option<u32>,
}

/// What to load.
#[derive(Clone, Debug)]
pub enum Source {
    /// An environment: `builtin:NAME` or a path.
    Spec(String),
    /// An environment from files held in memory (picked or dropped in a browser): one
    /// image, or six faces.
    Files(Vec<(String, Vec<u8>)>),
    /// A glTF model on disk.
    ModelPath(String),
    /// A glTF model on disk placed by a transform, and a scene file's other models placed
    /// into its space.
    ModelParts(String, envmap_core::Transform, Vec<envmap_core::model::placed::PlacedModel>),
    /// A glTF model held in memory (a `.glb`, or a `.gltf` with embedded data).
    ModelBytes(String, Vec<u8>),
    /// More parts of an environment already shown.
    Prepare(Box<PreparedEnvironment>),
    /// A request that failed before it could load (a browser file over the budget).
    Failed(String),
}

/// What a load produced.
pub enum Loaded {
    /// An environment, prepared, and notes on what loading changed.
    Env(Box<PreparedEnvironment>, Vec<String>),
    /// A model.
    Model(Box<Model>),
}

impl Source {
    /// How the source is named in the UI.
    pub fn label(&self) -> String {
        match self {
            Source::Spec(s) | Source::ModelPath(s) | Source::ModelBytes(s, _) => s.clone(),
            Source::ModelParts(s, _, more) => format!("{s} and {} more models", more.len()),
            Source::Files(f) => f.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", "),
            Source::Prepare(env) => env.label().to_string(),
            Source::Failed(e) => e.clone(),
        }
    }

    /// Whether this is a model rather than an environment.
    pub fn is_model(&self) -> bool {
        matches!(self, Source::ModelPath(_) | Source::ModelParts(..) | Source::ModelBytes(..))
    }

    /// Whether a file name is a glTF model's.
    pub fn is_model_name(name: &str) -> bool {
        let lower = name.to_ascii_lowercase();
        lower.ends_with(".gltf") || lower.ends_with(".glb")
    }

    fn load(self, needs: Needs, budget: Budget, cancel: &Cancel) -> Result<Loaded, String> {
        let opts = LoadOptions {
            face_size: budget.face_size,
            memory_budget: budget.memory,
            cancel: Some(cancel.clone()),
            ..LoadOptions::default()
        };
        let limits = ModelLimits {
            memory_budget: budget.memory,
            cancel: Some(cancel.clone()),
            ..ModelLimits::default()
        };
        let prepared = |l: envmap_core::LoadedEnv| {
            Loaded::Env(Box::new(PreparedEnvironment::with(l.cube, needs)), l.notes)
        };
        match self {
            Source::Spec(s) => envmap_core::load::load(&s, &opts).map(prepared).map_err(|e| e.to_string()),
            Source::Files(f) => {
                envmap_core::load::load_files(&f, &opts).map(prepared).map_err(|e| e.to_string())
            }
            Source::Prepare(mut env) => {
                env.prepare(needs);
                Ok(Loaded::Env(env, Vec::new()))
            }
            Source::Failed(e) => Err(e),
            Source::ModelPath(p) => envmap_core::model::load_model(std::path::Path::new(&p), &limits)
                .map(|m| Loaded::Model(Box::new(m)))
                .map_err(|e| e.to_string()),
            Source::ModelParts(p, at, more) => {
                envmap_core::model::placed::load_placed((std::path::Path::new(&p), &at), &more, &limits)
                    .map(|m| Loaded::Model(Box::new(m)))
                    .map_err(|e| e.to_string())
            }
            Source::ModelBytes(name, bytes) => envmap_core::model::load_model_bytes(&name, &bytes, &limits)
                .map(|m| Loaded::Model(Box::new(m)))
                .map_err(|e| e.to_string()),
        }
    }
}

/// What a finished load sends back.
type LoadResult = Result<Loaded, String>;

/// A load in progress.
pub struct Loading {
    /// What is being loaded, as shown.
    pub spec: String,
    /// Whether it is a model.
    pub model: bool,
    /// `ui.input(|i| i.time)` when it started, for the elapsed time shown.
    pub started: f64,
    rx: Receiver<LoadResult>,
    cancel: Cancel,
    /// In the browser: the work, and egui's frame number when it was asked for (see `poll`).
    #[cfg(target_arch = "wasm32")]
    deferred: Option<(Source, Needs, Budget, std::sync::mpsc::Sender<LoadResult>, u64)>,
    #[cfg(target_arch = "wasm32")]
    ctx: egui::Context,
}

impl Drop for Loading {
    /// A load nobody waits for any more stops at its next checkpoint.
    fn drop(&mut self) {
        self.cancel.cancel();
    }
}

/// Run a load, turning a panic into an error message.
fn run(source: Source, needs: Needs, budget: Budget, cancel: &Cancel) -> LoadResult {
    let spec = source.label();
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| source.load(needs, budget, cancel))) {
        Ok(r) => r,
        Err(payload) => {
            let why = envmap_core::load::panic_message(payload.as_ref()).unwrap_or_default();
            Err(format!("{spec}: the loader failed (a bug in envmap: {why}); what was on screen stays"))
        }
    }
}

/// Where a load stands.
pub enum Poll {
    /// Still working.
    Pending,
    /// Done: what was loaded, or the error message.
    Done(LoadResult),
}

impl Loading {
    /// Start loading `source`, an environment prepared with `needs`; `ctx` is asked to
    /// repaint when it is done.
    pub fn start(source: Source, needs: Needs, budget: Budget, now: f64, ctx: &egui::Context) -> Loading {
        let (spec, model) = (source.label(), source.is_model());
        let (tx, rx) = channel();
        let cancel = Cancel::new();
        #[cfg(not(target_arch = "wasm32"))]
        {
            let ctx = ctx.clone();
            let worker = std::thread::Builder::new().name("envmap-load".into()).spawn({
                let (tx, cancel) = (tx.clone(), cancel.clone());
                move || {
                    let result = run(source, needs, budget, &cancel);
                    if !cancel.is_cancelled() {
                        let _ = tx.send(result);
                        ctx.request_repaint();
                    }
                }
            });
            if let Err(e) = worker {
                let _ = tx.send(Err(format!("{spec}: cannot start a loader thread: {e}")));
            }
            Loading { spec, model, started: now, rx, cancel }
        }
        #[cfg(target_arch = "wasm32")]
        {
            ctx.request_repaint();
            let deferred = Some((source, needs, budget, tx, ctx.cumulative_frame_nr()));
            Loading { spec, model, started: now, rx, cancel, deferred, ctx: ctx.clone() }
        }
    }

    /// Check for the result without waiting (in the browser, do the work once the
    /// indicator has been on screen).
    pub fn poll(&mut self) -> Poll {
        // The browser's page has one thread, which the work holds until done: it waits
        // three of egui's frames (not calls: a frame may run its UI twice), so that the
        // frame showing the indicator, and at the start the first picture, is on screen
        // and the page's next animation frame is not held up by it (eframe paints its
        // first frame from the canvas's resize, before any animation frame).
        #[cfg(target_arch = "wasm32")]
        if let Some((_, _, _, _, asked)) = &self.deferred
            && self.ctx.cumulative_frame_nr() < asked + 3
        {
            self.ctx.request_repaint();
            return Poll::Pending;
        }
        #[cfg(target_arch = "wasm32")]
        if let Some((source, needs, budget, tx, _)) = self.deferred.take() {
            let _ = tx.send(run(source, needs, budget, &self.cancel));
        }
        match self.rx.try_recv() {
            Ok(r) => Poll::Done(r),
            Err(TryRecvError::Empty) => Poll::Pending,
            Err(TryRecvError::Disconnected) => {
                Poll::Done(Err(format!("{}: the loader stopped without a result", self.spec)))
            }
        }
    }
}
