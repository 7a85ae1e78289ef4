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

/// The 8-bit code of a linear value by the formula: `linear_to_srgb`, scaled, rounded to
/// nearest. [`linear_to_srgb8`] gives exactly this, faster.
#[inline]
pub fn linear_to_srgb8_by_formula(x: f32) -> u8 {
    (linear_to_srgb(x) * 255.0 + 0.5) as u8
}

/// `THRESHOLDS[k]` is the smallest `f32` whose code is above `k`: the formula is monotonic,
/// so a binary search among these gives its result bit for bit, with no `powf`.
fn thresholds() -> &'static [f32; 255] {
    static T: OnceLock<[f32; 255]> = OnceLock::new();
    T.get_or_init(|| {
        std::array::from_fn(|k| {
            // Bisect on the bit patterns of non-negative floats, which order as integers.
            let (mut lo, mut hi) = (0u32, 1.0f32.to_bits());
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if linear_to_srgb8_by_formula(f32::from_bits(mid)) as usize > k {
                    hi = mid
                } else {
                    lo = mid + 1
                }
            }
            f32::from_bits(lo)
        })
    })
}

/// Where to start looking among the thresholds for a value in `[0, 1)`, by the top 16 bits
/// of its pattern: the code of the smallest float with those bits. A bucket spans at most
/// a few codes, so one or two steps from there find the value's code (a binary search over
/// all 255 took a quarter of the built-in sky's making in the browser).
fn buckets() -> &'static [u8] {
    static B: OnceLock<Box<[u8]>> = OnceLock::new();
    B.get_or_init(|| {
        let t = thresholds();
        (0..=1.0f32.to_bits() >> 16)
            .map(|i| t.partition_point(|&th| th <= f32::from_bits(i << 16)) as u8)
            .collect()
    })
}

/// Encode one linear value to its 8-bit sRGB code, rounding to nearest (NaN is black,
/// and values clamp to `[0, 1]`, as a UNORM store does).
#[inline]
pub fn linear_to_srgb8_channel(x: f32) -> u8 {
    // NaN, zero and below are black; one and above white.
    if x.is_nan() || x <= 0.0 {
        return 0;
    }
    if x >= 1.0 {
        return 255;
    }
    // The code is the number of thresholds at or below x.
    let t = thresholds();
    let mut code = buckets()[(x.to_bits() >> 16) as usize] as usize;
    while code < t.len() && t[code] <= x {
        code += 1;
    }
    code as u8
}

/// Encode a linear colour to 8-bit sRGB, rounding to nearest.
#[inline]
pub fn linear_to_srgb8(c: Vec3) -> [u8; 3] {
    [linear_to_srgb8_channel(c.x), linear_to_srgb8_channel(c.y), linear_to_srgb8_channel(c.z)]
}

/// Average each `n × n` block of a `width × height` linear picture (row-major from the
/// top): the box filter that turns a picture drawn `n` times larger into one with `n × n`
/// samples a pixel on a regular grid. Light adds, so the mean is taken in linear values.
/// Rows and columns past the last whole block are left out.
pub fn downsample_linear(linear: &[Vec3], width: u32, height: u32, n: u32) -> Vec<Vec3> {
    let (w, n) = (width as usize, n.max(1) as usize);
    let (ow, oh) = (w / n, height as usize / n);
    let scale = 1.0 / (n * n) as f32;
    let mut out = vec![Vec3::ZERO; ow * oh];
    for (y, row) in out.chunks_mut(ow.max(1)).enumerate().take(oh) {
        for (x, px) in row.iter_mut().enumerate() {
            let mut sum = Vec3::ZERO;
            for j in 0..n {
                let start = (y * n + j) * w + x * n;
                sum += linear[start..start + n].iter().copied().sum::<Vec3>();
            }
            *px = sum * scale;
        }
    }
    out
}

/// [`downsample_linear`] for an 8-bit sRGB picture (such as a GPU's read-back): decoded,
/// averaged and encoded again; the result is opaque.
pub fn downsample_srgb8(img: &image::RgbaImage, n: u32) -> image::RgbaImage {
    let linear: Vec<Vec3> = img.pixels().map(|p| srgb8_to_linear([p[0], p[1], p[2]])).collect();
    let n = n.max(1);
    let (w, h) = (img.width() / n, img.height() / n);
    let mut out = image::RgbaImage::new(w, h);
    for (px, c) in out.pixels_mut().zip(downsample_linear(&linear, img.width(), img.height(), n)) {
        let [r, g, b] = linear_to_srgb8(c);
        *px = image::Rgba([r, g, b, 255]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_averages_light_not_codes() {
        // A 4x2 picture of 2x2 blocks: black and white average to linear 0.5 (code 188, not
        // the 128 that averaging codes gives); a flat block keeps its code.
        let mut img = image::RgbaImage::from_pixel(5, 3, image::Rgba([90, 90, 90, 255]));
        img.put_pixel(0, 0, image::Rgba([255, 255, 255, 255]));
        img.put_pixel(1, 1, image::Rgba([255, 255, 255, 255]));
        img.put_pixel(0, 1, image::Rgba([0, 0, 0, 255]));
        img.put_pixel(1, 0, image::Rgba([0, 0, 0, 255]));
        let small = downsample_srgb8(&img, 2);
        assert_eq!(small.dimensions(), (2, 1), "the odd column and row are left out");
        assert_eq!(small.get_pixel(0, 0).0, [188, 188, 188, 255]);
        assert_eq!(small.get_pixel(1, 0).0, [90, 90, 90, 255]);
        // n = 1 is the picture itself.
        let same = downsample_linear(&[Vec3::X, Vec3::Y], 2, 1, 1);
        assert_eq!(same, [Vec3::X, Vec3::Y]);
    }

    #[test]
    fn every_code_round_trips() {
        for i in 0..=255u8 {
            let l = srgb8_to_linear([i, i, i]);
            assert_eq!(linear_to_srgb8(l), [i, i, i]);
        }
    }

    #[test]
    fn the_table_encoder_is_the_formula_bit_for_bit() {
        // Every threshold and its neighbours, then a dense sweep and the edges.
        for &t in thresholds() {
            for x in [f32::from_bits(t.to_bits() - 1), t, f32::from_bits(t.to_bits() + 1)] {
                assert_eq!(linear_to_srgb8_channel(x), linear_to_srgb8_by_formula(x), "at {x:e}");
            }
        }
        for i in 0..=200_000u32 {
            let x = i as f32 / 200_000.0;
            assert_eq!(linear_to_srgb8_channel(x), linear_to_srgb8_by_formula(x), "at {x:e}");
        }
        // Each bucket's first and last value, and bit patterns spread over [0, 1).
        for i in 0..1.0f32.to_bits() >> 16 {
            for x in [f32::from_bits(i << 16), f32::from_bits((i << 16) | 0xffff)] {
                assert_eq!(linear_to_srgb8_channel(x), linear_to_srgb8_by_formula(x), "at {x:e}");
            }
        }
        for bits in (0..1.0f32.to_bits()).step_by(4099) {
            let x = f32::from_bits(bits);
            assert_eq!(linear_to_srgb8_channel(x), linear_to_srgb8_by_formula(x), "at {x:e}");
        }
        for x in [-1.0, -0.0, 0.0, 1e-30, 1.0, 1.5, f32::INFINITY, f32::NEG_INFINITY] {
            assert_eq!(linear_to_srgb8_channel(x), linear_to_srgb8_by_formula(x), "at {x:e}");
        }
        assert_eq!(linear_to_srgb8_channel(f32::NAN), 0);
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
