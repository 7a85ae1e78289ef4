//! The browser benchmark: the viewer as it runs, timed frame by frame.
//!
//! `window.envmap.startBench(frames, warmup)` (the page's `?bench` does it) times `frames`
//! frames after `warmup` untimed ones. Each frame is waited for by a one-pixel readback of
//! the 3D view (a copy and a buffer map, which on WebGL2 is a `getBufferSubData` after a
//! fence), and the next frame starts only once that pixel has arrived: a frame's time runs
//! from the start of its UI pass to the moment the GPU has finished it, with nothing of the
//! next frame overlapping. `benchResult()` then gives the median and the 95th percentile.

pub use crate::frame_sync::FrameSync;
use crate::frame_sync::Outcome;
use std::sync::Arc;

/// What a finished run measured, in milliseconds.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BenchResult {
    /// Timed frames.
    pub frames: usize,
    /// Median frame time.
    pub median_ms: f64,
    /// 95th percentile (nearest rank).
    pub p95_ms: f64,
    /// Fastest frame.
    pub min_ms: f64,
    /// Slowest frame.
    pub max_ms: f64,
    /// The last frame's read-back pixel (RGBA, sRGB): proof that something was drawn.
    pub pixel: [u8; 4],
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
}

/// A run in progress (or finished, with its result kept until the next run).
pub struct Bench {
    warmup: usize,
    frames: usize,
    seen: usize,
    times: Vec<f64>,
    started: Option<web_time::Instant>,
    sync: Option<Arc<FrameSync>>,
    result: Option<BenchResult>,
}

impl Bench {
    /// A run of `frames` timed frames (at least one) after `warmup` untimed ones.
    pub fn new(frames: usize, warmup: usize) -> Self {
        Bench {
            warmup,
            frames: frames.max(1),
            seen: 0,
            times: Vec::new(),
            started: None,
            sync: None,
            result: None,
        }
    }

    /// The result, once the run has finished.
    pub fn result(&self) -> Option<&BenchResult> {
        self.result.as_ref()
    }

    /// Called at the start of every UI pass: takes the last frame's time if its pixel has
    /// arrived, and gives the readback this frame must make, if it is a frame of the run.
    /// A pass that something else asked for while a pixel is on its way is drawn, not timed.
    pub fn frame(&mut self, ctx: &egui::Context) -> Option<Arc<FrameSync>> {
        if self.result.is_some() {
            return None;
        }
        if let Some(sync) = &self.sync {
            match sync.outcome() {
                Outcome::Waiting => return None,
                Outcome::Arrived { at, pixel } => {
                    let end = at.unwrap_or_else(web_time::Instant::now);
                    let ms = self.started.map_or(0.0, |t| (end - t).as_secs_f64() * 1e3);
                    self.seen += 1;
                    if self.seen > self.warmup {
                        self.times.push(ms);
                    }
                    if self.times.len() >= self.frames {
                        self.result = Some(summary(&self.times, pixel, None));
                        self.sync = None;
                        return None;
                    }
                }
                Outcome::Failed(why) => {
                    self.result = Some(summary(&self.times, [0; 4], Some(why)));
                    self.sync = None;
                    return None;
                }
            }
        }
        let sync = Arc::new(FrameSync::new(ctx.clone()));
        self.sync = Some(sync.clone());
        self.started = Some(web_time::Instant::now());
        Some(sync)
    }
}

/// Median, nearest-rank 95th percentile and range of `times`.
pub fn summary(times: &[f64], pixel: [u8; 4], error: Option<String>) -> BenchResult {
    let mut t = times.to_vec();
    t.sort_by(f64::total_cmp);
    let n = t.len();
    let median = match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => t[n / 2],
        _ => 0.5 * (t[n / 2 - 1] + t[n / 2]),
    };
    // Nearest rank: the smallest time that at least 95 % of the frames do not exceed.
    let p95 = if n == 0 { f64::NAN } else { t[((0.95 * n as f64).ceil() as usize).clamp(1, n) - 1] };
    BenchResult {
        frames: n,
        median_ms: median,
        p95_ms: p95,
        min_ms: t.first().copied().unwrap_or(f64::NAN),
        max_ms: t.last().copied().unwrap_or(f64::NAN),
        pixel,
        error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_nearest_rank_p95() {
        let times: Vec<f64> = (1..=20).rev().map(f64::from).collect();
        let r = summary(&times, [0; 4], None);
        assert_eq!((r.frames, r.median_ms, r.p95_ms, r.min_ms, r.max_ms), (20, 10.5, 19.0, 1.0, 20.0));
        let r = summary(&[3.0, 1.0, 2.0], [0; 4], None);
        assert_eq!((r.median_ms, r.p95_ms), (2.0, 3.0));
        assert!(summary(&[], [0; 4], None).median_ms.is_nan());
    }

    #[test]
    fn frames_are_timed_only_once_their_pixel_has_arrived() {
        let ctx = egui::Context::default();
        let mut bench = Bench::new(2, 1);
        let first = bench.frame(&ctx).expect("the first frame reads back");
        // A pass asked for by something else while the pixel is on its way: not timed.
        assert!(bench.frame(&ctx).is_none());
        first.arrived([1, 2, 3, 255]);
        // The warm-up frame is done; two timed ones follow.
        let second = bench.frame(&ctx).expect("a timed frame");
        assert!(bench.result().is_none());
        second.arrived([1, 2, 3, 255]);
        bench.frame(&ctx).expect("the last frame").arrived([9, 8, 7, 255]);
        assert!(bench.frame(&ctx).is_none());
        let r = bench.result().expect("finished");
        assert_eq!((r.frames, r.pixel, r.error.as_deref()), (2, [9, 8, 7, 255], None));
    }

    #[test]
    fn a_frame_that_cannot_be_read_back_ends_the_run_with_why() {
        let ctx = egui::Context::default();
        let mut bench = Bench::new(5, 0);
        bench.frame(&ctx).expect("a frame").failed("no 3D view".into());
        assert!(bench.frame(&ctx).is_none());
        assert_eq!(bench.result().and_then(|r| r.error.as_deref()), Some("no 3D view"));
    }
}
