//! The ꟻLIP comparison of two pictures (NVIDIA's perceptual error metric, through nv-flip),
//! for showing how far environment mapping is from the ray-traced truth: `envmap compare`
//! and the viewer's comparison window. Behind the `flip` feature (nv-flip is C++, so the
//! browser build goes without).

use image::{Rgba, RgbaImage};

/// What ꟻLIP says of a test picture against a reference of the same size.
pub struct FlipResult {
    /// Per-pixel error in [0, 1], row-major from the top.
    pub values: Vec<f32>,
    /// The error picture (the magma scale: black is none, pale yellow the most).
    pub picture: RgbaImage,
}

impl FlipResult {
    /// The mean error over the pixels `mask` picks (all when `None`); `None` when it picks
    /// none.
    pub fn mean(&self, mask: Option<&[bool]>) -> Option<f32> {
        let (sum, n) = match mask {
            Some(m) => self
                .values
                .iter()
                .zip(m)
                .filter(|(_, on)| **on)
                .fold((0.0, 0), |(s, n), (v, _)| (s + v, n + 1)),
            None => (self.values.iter().sum(), self.values.len()),
        };
        (n > 0).then(|| sum / n as f32)
    }

    /// One line for `name`: the mean error over the picture and, where `mask` picks any
    /// pixel, over those (the object).
    pub fn summary(&self, name: &str, mask: &[bool]) -> String {
        let all = self.mean(None).unwrap_or(0.0);
        match self.mean(Some(mask)) {
            Some(o) => format!("{name}: mean FLIP {all:.4} over the picture, {o:.4} over the object"),
            None => format!("{name}: mean FLIP {all:.4} over the picture"),
        }
    }
}

/// Compare `test` with `reference` at ꟻLIP's default viewing distance (67 pixels a
/// degree). Both must have the same size.
pub fn flip(reference: &RgbaImage, test: &RgbaImage) -> FlipResult {
    assert_eq!(reference.dimensions(), test.dimensions(), "ꟻLIP compares pictures of one size");
    let (w, h) = reference.dimensions();
    let rgb = |img: &RgbaImage| -> Vec<u8> { img.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    let err = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let map = err.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    let picture = RgbaImage::from_fn(w, h, |x, y| {
        let i = ((y * w + x) * 3) as usize;
        Rgba([map[i], map[i + 1], map[i + 2], 255])
    });
    FlipResult { values: err.to_vec(), picture }
}

/// The magma scale ꟻLIP paints errors with, 256 sRGB colours from no error to the most.
pub fn magma() -> Vec<[u8; 3]> {
    nv_flip::magma_lut().to_vec().chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_pictures_have_no_error_and_different_ones_do() {
        let a = RgbaImage::from_fn(32, 24, |x, y| Rgba([(x * 8) as u8, (y * 10) as u8, 128, 255]));
        let same = flip(&a, &a);
        assert_eq!(same.mean(None), Some(0.0));
        let mut b = a.clone();
        for x in 8..24 {
            for y in 6..18 {
                b.put_pixel(x, y, Rgba([255, 255, 255, 255]));
            }
        }
        let diff = flip(&a, &b);
        let inside: Vec<bool> = (0..24)
            .flat_map(|y| (0..32).map(move |x| (8..24).contains(&x) && (6..18).contains(&y)))
            .collect();
        let outside: Vec<bool> = inside.iter().map(|m| !m).collect();
        assert!(diff.mean(Some(&inside)).unwrap() > 0.3);
        assert!(diff.mean(Some(&inside)).unwrap() > 3.0 * diff.mean(Some(&outside)).unwrap());
        assert_eq!(diff.mean(Some(&vec![false; 32 * 24])), None);
        assert_eq!(magma().len(), 256);
    }
}
