//! sRGB transfer functions, exactly as the GPU's `*Srgb` formats apply them.
//!
//! All shading happens on linear values. 8-bit images are sRGB-encoded on disk and on
//! the GPU (`Rgba8UnormSrgb`), so reading one decodes it and writing one encodes it.

use glam::Vec3;
use std::sync::OnceLock;

/// sRGB electro-optical transfer: encoded `[0, 1]` to linear `[0, 1]` (IEC 61966-2-1).
#[inline]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Inverse of [`srgb_to_linear`]; clamps to `[0, 1]` first, as a UNORM store does.
#[inline]
pub fn linear_to_srgb(l: f32) -> f32 {
    // NaN compares false everywhere; treat it as black, as a GPU store would.
    let l = if l.is_nan() { 0.0 } else { l.clamp(0.0, 1.0) };
    if l <= 0.003_130_8 { l * 12.92 } else { 1.055 * l.powf(1.0 / 2.4) - 0.055 }
}

/// The linear value of each 8-bit sRGB code.
pub fn srgb8_lut() -> &'static [f32; 256] {
    static LUT: OnceLock<[f32; 256]> = OnceLock::new();
    LUT.get_or_init(|| std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)))
}

/// Decode an 8-bit sRGB colour to linear.
#[inline]
pub fn srgb8_to_linear(rgb: [u8; 3]) -> Vec3 {
    let lut = srgb8_lut();
    Vec3::new(lut[rgb[0] as usize], lut[rgb[1] as usize], lut[rgb[2] as usize])
}

/// Encode a linear colour to 8-bit sRGB, rounding to nearest.
#[inline]
pub fn linear_to_srgb8(c: Vec3) -> [u8; 3] {
    let q = |x: f32| (linear_to_srgb(x) * 255.0 + 0.5) as u8;
    [q(c.x), q(c.y), q(c.z)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_round_trips() {
        for i in 0..=255u8 {
            let l = srgb8_to_linear([i, i, i]);
            assert_eq!(linear_to_srgb8(l), [i, i, i]);
        }
    }

    #[test]
    fn known_values() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        // Mid-grey code 188 is about linear 0.5.
        assert!((srgb8_lut()[188] - 0.5).abs() < 0.005);
        assert_eq!(linear_to_srgb8(Vec3::new(-1.0, 2.0, f32::NAN)), [0, 255, 0]);
    }
}
