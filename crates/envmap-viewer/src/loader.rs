//! Loading environments without freezing the UI.
//!
//! On the desktop the decode runs on a worker thread and the old environment stays on
//! screen until the new one is ready. (The browser has no threads here; it decodes on
//! the UI thread after one frame has shown the loading indicator.)

use envmap_core::{CubeMap, LoadOptions};
use std::sync::mpsc::{Receiver, TryRecvError, channel};

/// A load in progress.
pub struct Loading {
    /// What is being loaded.
    pub spec: String,
    /// `ui.input(|i| i.time)` when it started, for the elapsed time shown.
    pub started: f64,
    rx: Receiver<Result<CubeMap, String>>,
}

/// Where a finished load stands.
pub enum Poll {
    /// Still working.
    Pending,
    /// Done: the cube map, or the error message.
    Done(Result<CubeMap, String>),
}

impl Loading {
    /// Start loading `spec`; `ctx` is asked to repaint when it is done.
    pub fn start(spec: String, now: f64, ctx: &egui::Context) -> Loading {
        let (tx, rx) = channel();
        let job = {
            let spec = spec.clone();
            let ctx = ctx.clone();
            move || {
                let result =
                    envmap_core::load_environment(&spec, &LoadOptions::default()).map_err(|e| e.to_string());
                let _ = tx.send(result);
                ctx.request_repaint();
            }
        };
        #[cfg(not(target_arch = "wasm32"))]
        {
            let spawned = std::thread::Builder::new().name("envmap-load".into()).spawn(job);
            if let Err(e) = spawned {
                let (tx, rx2) = channel();
                let _ = tx.send(Err(format!("{spec}: cannot start a loader thread: {e}")));
                return Loading { spec, started: now, rx: rx2 };
            }
        }
        #[cfg(target_arch = "wasm32")]
        job();
        Loading { spec, started: now, rx }
    }

    /// Check for the result without waiting.
    pub fn poll(&self) -> Poll {
        match self.rx.try_recv() {
            Ok(r) => Poll::Done(r),
            Err(TryRecvError::Empty) => Poll::Pending,
            Err(TryRecvError::Disconnected) => {
                Poll::Done(Err(format!("{}: the loader stopped without a result", self.spec)))
            }
        }
    }
}
