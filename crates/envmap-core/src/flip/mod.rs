//! The ꟻLIP comparison of two pictures (the perceptual error metric of Andersson et al.,
//! 2020, LDR variant, written here in Rust: [`metric`]), for showing how far environment
//! mapping is from the ray-traced truth: `envmap compare`, the viewer's comparison window
//! (in the browser too) and the golden-image tests. Checked against NVIDIA's C++
//! implementation (the `nv-flip` crate) in `tests/flip.rs`.

use image::{Rgba, RgbaImage};

mod magma;
pub mod metric;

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
        self.summary_over(name, mask, "the object")
    }

    /// [`FlipResult::summary`], saying what `mask` picks.
    pub fn summary_over(&self, name: &str, mask: &[bool], what: &str) -> String {
        let all = self.mean(None).unwrap_or(0.0);
        match self.mean(Some(mask)) {
            Some(o) => format!("{name}: mean FLIP {all:.4} over the picture, {o:.4} over {what}"),
            None => format!("{name}: mean FLIP {all:.4} over the picture"),
        }
    }
}

/// Compare `test` with `reference` at ꟻLIP's default viewing distance (67 pixels a
/// degree). Both must have the same size.
pub fn flip(reference: &RgbaImage, test: &RgbaImage) -> FlipResult {
    let values = metric::flip_values(reference, test, metric::default_pixels_per_degree());
    let (w, h) = reference.dimensions();
    let picture = RgbaImage::from_fn(w, h, |x, y| {
        let [r, g, b] = paint(values[(y * w + x) as usize]);
        Rgba([r, g, b, 255])
    });
    FlipResult { values, picture }
}

/// The colour of error `v` on the magma scale (rounded to the nearest of its 256).
pub fn paint(v: f32) -> [u8; 3] {
    magma::MAGMA[(v.clamp(0.0, 1.0) * 255.0).round() as usize]
}

/// The error-weighted percentile ꟻLIP reports (`p` in [0, 1]): the smallest error at
/// which the errors up to it hold more than `p` of the total error (0 for none).
pub fn weighted_percentile(values: &[f32], p: f32) -> f32 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f32::total_cmp);
    let total: f64 = sorted.iter().map(|v| *v as f64).sum();
    let mut running = 0.0f64;
    for v in &sorted {
        running += *v as f64;
        if running > p as f64 * total {
            return *v;
        }
    }
    0.0
}

/// The magma scale ꟻLIP paints errors with, 256 sRGB colours from no error to the most.
pub fn magma() -> Vec<[u8; 3]> {
    magma::MAGMA.to_vec()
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
