//! The resolution scale: the 3D view drawn at a fraction of its pixels and filtered up,
//! so that a slow GPU (a software rasteriser above all) stays usable. The panel sets the
//! most it may be (100 % by default); with the automatic setting on, while frames come
//! back to back slower than [`SLOW_MS`] it steps down (to [`LOWEST`] at the least), and
//! climbs back when they are under [`FAST_MS`]. The status line says when it is below
//! 100 %.

use super::ViewerApp;

/// Frames slower than this lower the scale.
pub const SLOW_MS: f32 = 50.0;
/// Frames faster than this raise it again (well under [`SLOW_MS`], so that it settles).
pub const FAST_MS: f32 = 20.0;
/// The lowest the automatic scale goes.
pub const LOWEST: f32 = 0.5;
/// Frames between two steps: enough to see the last step's effect.
const EVERY: u64 = 12;

/// Where the automatic scale stands.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Resolution {
    /// The scale the view is drawn at now.
    pub scale: f32,
    // The frame of the last step.
    last_step: u64,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution { scale: 1.0, last_step: 0 }
    }
}

impl Resolution {
    /// Take one frame's measure: `mean_ms` over recent back-to-back frames (none while
    /// nothing moves), at frame `frame`, with the panel's `most` and `auto`.
    pub fn update(&mut self, mean_ms: Option<f32>, frame: u64, most: f32, auto: bool) {
        let most = most.clamp(0.25, 1.0);
        if !auto {
            self.scale = most;
            return;
        }
        self.scale = self.scale.min(most);
        let Some(ms) = mean_ms else { return };
        if frame < self.last_step + EVERY {
            return;
        }
        let next = if ms > SLOW_MS {
            (self.scale * 0.8).max(LOWEST.min(most))
        } else if ms < FAST_MS {
            (self.scale * 1.25).min(most)
        } else {
            self.scale
        };
        if next != self.scale {
            self.scale = next;
            self.last_step = frame;
        }
    }
}

impl ViewerApp {
    /// Step the automatic scale on this frame's measure.
    pub(super) fn update_resolution(&mut self) {
        // Only frames drawn back to back measure the GPU (egui sleeps while nothing
        // changes): the last few, once there are enough of them.
        let recent = &self.dt_history[self.dt_history.len().saturating_sub(8)..];
        let mean = (recent.len() == 8).then(|| recent.iter().sum::<f32>() / 8.0 * 1e3);
        let (most, auto) = (self.settings.resolution_scale, self.settings.auto_resolution);
        self.resolution.update(mean, self.frames, most, auto);
    }

    /// The status line's words on the scale, when it is below 100 %.
    pub(super) fn resolution_words(&self) -> Option<String> {
        let scale = self.resolution.scale;
        (scale < 0.999).then(|| {
            let why = if self.settings.auto_resolution && scale < self.settings.resolution_scale {
                format!(" (automatic: frames over {SLOW_MS:.0} ms)")
            } else {
                String::new()
            };
            format!("drawn at {:.0} %{why}", scale * 100.0)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slow_frames_step_down_to_the_floor_and_fast_ones_climb_back() {
        let mut r = Resolution::default();
        let mut frame = 100;
        for _ in 0..20 {
            frame += EVERY;
            r.update(Some(120.0), frame, 1.0, true);
        }
        assert_eq!(r.scale, LOWEST, "slow frames bring it to the floor, no lower");
        // Between the thresholds: it stays.
        frame += EVERY;
        r.update(Some(35.0), frame, 1.0, true);
        assert_eq!(r.scale, LOWEST);
        for _ in 0..20 {
            frame += EVERY;
            r.update(Some(8.0), frame, 1.0, true);
        }
        assert_eq!(r.scale, 1.0, "fast frames bring it back to the panel's most");
        // Steps wait for the last one's effect.
        frame += 10 * EVERY;
        r.update(Some(120.0), frame, 1.0, true);
        assert_eq!(r.scale, 0.8);
        r.update(Some(120.0), frame + 1, 1.0, true);
        assert_eq!(r.scale, 0.8, "a step waits for the frames that measure the last one");
    }

    #[test]
    fn the_panel_sets_the_most_and_off_means_exactly_that() {
        let mut r = Resolution::default();
        r.update(Some(120.0), 1000, 0.75, false);
        assert_eq!(r.scale, 0.75, "automatic off: the panel's scale, whatever the frames");
        r.update(None, 1001, 0.6, true);
        assert_eq!(r.scale, 0.6, "never above the panel's");
        r.update(Some(120.0), 2000, 0.3, true);
        assert_eq!(r.scale, 0.3, "a panel below the floor is kept");
    }
}
