//! The one-pixel readback the browser benchmark waits on: the GPU side (the 3D view's
//! paint callback) says when a frame's pixel has arrived, the benchmark (the app) reads it.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU8, Ordering};

/// The readback of one frame: set by the GPU side when the pixel has arrived (or cannot).
pub struct FrameSync {
    // 0: waiting, 1: arrived, 2: failed.
    state: AtomicU8,
    pixel: Mutex<[u8; 4]>,
    // When the pixel arrived: the frame's end, not the next UI pass's start, which waits
    // for the browser's next animation frame.
    at: Mutex<Option<web_time::Instant>>,
    why: Mutex<Option<String>>,
    ctx: egui::Context,
}

impl FrameSync {
    pub(crate) fn new(ctx: egui::Context) -> Self {
        FrameSync {
            state: AtomicU8::new(0),
            pixel: Mutex::new([0; 4]),
            at: Mutex::new(None),
            why: Mutex::new(None),
            ctx,
        }
    }

    /// The pixel has arrived: the GPU has finished the frame.
    pub fn arrived(&self, pixel: [u8; 4]) {
        if let Ok(mut at) = self.at.lock() {
            *at = Some(web_time::Instant::now());
        }
        if let Ok(mut p) = self.pixel.lock() {
            *p = pixel;
        }
        self.state.store(1, Ordering::Release);
        self.ctx.request_repaint();
    }

    /// The frame could not be waited for (no 3D view drawn, a failed map).
    pub fn failed(&self, why: String) {
        if let Ok(mut w) = self.why.lock() {
            *w = Some(why);
        }
        self.state.store(2, Ordering::Release);
        self.ctx.request_repaint();
    }

    /// Where the readback stands.
    pub(crate) fn outcome(&self) -> Outcome {
        match self.state.load(Ordering::Acquire) {
            0 => Outcome::Waiting,
            1 => Outcome::Arrived {
                at: self.at.lock().ok().and_then(|a| *a),
                pixel: self.pixel.lock().map(|p| *p).unwrap_or_default(),
            },
            _ => Outcome::Failed(self.why.lock().ok().and_then(|w| w.clone()).unwrap_or_default()),
        }
    }
}

/// Where a frame's readback stands.
pub(crate) enum Outcome {
    /// The pixel is on its way.
    Waiting,
    /// It arrived, at this moment (when known), with this value.
    Arrived { at: Option<web_time::Instant>, pixel: [u8; 4] },
    /// The frame could not be waited for, and why.
    Failed(String),
}
