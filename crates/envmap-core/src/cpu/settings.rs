//! What a CPU picture is asked for: its size and samples a pixel.

use crate::material::ParamError;
use glam::Vec2;

/// The standard 4× MSAA sample positions (D3D and Vulkan), relative to the pixel's
/// top-left corner.
pub const MSAA4_POSITIONS: [Vec2; 4] =
    [Vec2::new(0.375, 0.125), Vec2::new(0.875, 0.375), Vec2::new(0.125, 0.625), Vec2::new(0.625, 0.875)];

/// The largest image side the renderers accept.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Image size and antialiasing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples a pixel: 1 (the pixel centre) or 4 (the MSAA pattern).
    pub samples: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings { width: 1280, height: 720, samples: 4 }
    }
}

impl RenderSettings {
    /// Check the size (1 to [`MAX_IMAGE_SIDE`] a side) and the sample count (1 or 4).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(ParamError::new(name, "between 1 and 16384 pixels", v));
            }
        }
        if !matches!(self.samples, 1 | 4) {
            return Err(ParamError::new("samples", "1 or 4", self.samples));
        }
        Ok(())
    }

    pub(super) fn offsets(&self) -> &'static [Vec2] {
        static CENTRE: [Vec2; 1] = [Vec2::new(0.5, 0.5)];
        if self.samples == 4 { &MSAA4_POSITIONS } else { &CENTRE }
    }
}
