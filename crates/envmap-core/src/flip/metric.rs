//! LDR-ꟻLIP, written from the paper: Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström
//! and Fairchild, *ꟻLIP: A Difference Evaluator for Alternating Images* (HPG 2020).
//!
//! Two pipelines meet in one error a pixel:
//! - **colour**: both pictures in the opponent space YCxCz (linear in XYZ, so that it can
//!   be filtered), blurred by the contrast sensitivity of each channel at the viewing
//!   distance (sums of Gaussians in degrees of visual angle), back to linear RGB clamped
//!   to the display's gamut, then to L\*a\*b\* with the Hunt effect (chroma scales with
//!   lightness) and compared with HyAB (city-block lightness, Euclidean chroma); the
//!   distance is compressed and remapped so that 0.95 falls at 40 % of the largest
//!   difference a display can show (green against blue);
//! - **features**: edges and points (the first and second derivatives of a Gaussian the
//!   width of a feature the eye resolves, 0.082°) of the achromatic channel, whose
//!   difference between the pictures sharpens the colour error where structure changed:
//!   `error = colour^(1 - features)`.
//!
//! Filters are separable (the chromatic Cz filter, a sum of two Gaussians, as two) and
//! read past the picture's border as its edge pixel.

use glam::{Mat3, Vec3};
use image::RgbaImage;
use rayon::prelude::*;

/// The paper's viewing condition: a 0.7 m wide 3840-pixel monitor seen from 0.7 m, about
/// 67 pixels a degree.
pub fn default_pixels_per_degree() -> f32 {
    let (distance, width, resolution) = (0.7f32, 0.7f32, 3840.0f32);
    distance * (resolution / width) * std::f32::consts::PI / 180.0
}

/// The colour pipeline's constants: the exponent on HyAB, where the remap's knee falls
/// (a share of the largest difference) and the error it gives there.
const QC: f32 = 0.7;
const PC: f32 = 0.4;
const PT: f32 = 0.95;
/// The feature pipeline's: the feature width in degrees, and the exponent on the
/// feature difference.
const FEATURE_WIDTH: f32 = 0.082;
const QF: f32 = 0.5;

/// Contrast sensitivity of each opponent channel (Y, Cx, Cz) as a sum of two Gaussians
/// `a · sqrt(π / b) · exp(−π² x² / b)` of the visual angle x in degrees (the paper's
/// table 1): the achromatic and red-green channels have one, blue-yellow two.
const CSF_A1: [f32; 3] = [1.0, 1.0, 34.1];
const CSF_B1: [f32; 3] = [0.0047, 0.0053, 0.04];
const CSF_A2: [f32; 3] = [0.0, 0.0, 13.5];
const CSF_B2: [f32; 3] = [1e-5, 1e-5, 0.025];

/// Linear sRGB to CIE XYZ (D65), from the sRGB primaries and white point.
fn rgb_to_xyz() -> Mat3 {
    let xyz = |x: f32, y: f32| Vec3::new(x / y, 1.0, (1.0 - x - y) / y);
    let (r, g, b) = (xyz(0.64, 0.33), xyz(0.30, 0.60), xyz(0.15, 0.06));
    let primaries = Mat3::from_cols(r, g, b);
    // Scale the primaries so that RGB (1, 1, 1) is the white point.
    let s = primaries.inverse() * xyz(0.3127, 0.3290);
    Mat3::from_cols(r * s.x, g * s.y, b * s.z)
}

/// The colour spaces one comparison works in.
struct Spaces {
    to_xyz: Mat3,
    to_rgb: Mat3,
    /// The white point's XYZ (linear RGB 1, 1, 1).
    white: Vec3,
}

impl Spaces {
    fn new() -> Spaces {
        let to_xyz = rgb_to_xyz();
        Spaces { to_xyz, to_rgb: to_xyz.inverse(), white: to_xyz * Vec3::ONE }
    }

    /// Linear RGB to YCxCz: L\*a\*b\* without its cube root, so linear in XYZ.
    fn ycxcz(&self, rgb: Vec3) -> Vec3 {
        let n = self.to_xyz * rgb / self.white;
        Vec3::new(116.0 * n.y - 16.0, 500.0 * (n.x - n.y), 200.0 * (n.y - n.z))
    }

    fn ycxcz_to_rgb(&self, c: Vec3) -> Vec3 {
        let y = (c.x + 16.0) / 116.0;
        let n = Vec3::new(y + c.y / 500.0, y, y - c.z / 200.0);
        self.to_rgb * (n * self.white)
    }

    /// Linear RGB to L\*a\*b\*, with the Hunt adjustment of a\* and b\*.
    fn hunt_lab(&self, rgb: Vec3) -> Vec3 {
        let n = self.to_xyz * rgb / self.white;
        let d = 6.0f32 / 29.0;
        let f = |t: f32| if t > d * d * d { t.cbrt() } else { t / (3.0 * d * d) + 4.0 / 29.0 };
        let (fx, fy, fz) = (f(n.x), f(n.y), f(n.z));
        let l = 116.0 * fy - 16.0;
        Vec3::new(l, 0.01 * l * 500.0 * (fx - fy), 0.01 * l * 200.0 * (fy - fz))
    }
}

/// HyAB: city-block lightness plus Euclidean chroma.
fn hyab(a: Vec3, b: Vec3) -> f32 {
    (a.x - b.x).abs() + ((a.y - b.y).powi(2) + (a.z - b.z).powi(2)).sqrt()
}

/// A one-dimensional filter: taps from `-radius` to `radius`.
type Taps = Vec<f32>;

/// `plane` (`w` × `h`) convolved with `along_x`, then `along_y`, the border extended.
fn separable(plane: &[f32], w: usize, h: usize, along_x: &[f32], along_y: &[f32]) -> Vec<f32> {
    let (rx, ry) = (along_x.len() / 2, along_y.len() / 2);
    let mut mid = vec![0.0f32; w * h];
    mid.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let src = &plane[y * w..][..w];
        for (x, out) in row.iter_mut().enumerate() {
            *out =
                along_x.iter().enumerate().map(|(k, t)| t * src[(x + k).saturating_sub(rx).min(w - 1)]).sum();
        }
    });
    let mut out = vec![0.0f32; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (k, t) in along_y.iter().enumerate() {
            let src = &mid[(y + k).saturating_sub(ry).min(h - 1) * w..][..w];
            for (o, s) in row.iter_mut().zip(src) {
                *o += t * s;
            }
        }
    });
    out
}

/// The colour pipeline's filters at `ppd` pixels a degree, for each channel: one or two
/// separable Gaussians with their weights, together summing to one over the plane.
fn csf_filters(ppd: f32) -> [Vec<(f32, Taps)>; 3] {
    let pi2 = std::f32::consts::PI.powi(2);
    let widest = CSF_B1.iter().chain(&CSF_B2).fold(0.0f32, |m, b| m.max(*b));
    // Three standard deviations of the widest Gaussian (σ² = b / 2π²).
    let radius = (3.0 * (widest / (2.0 * pi2)).sqrt() * ppd).ceil() as i32;
    std::array::from_fn(|c| {
        let mut parts: Vec<(f32, Taps)> = [(CSF_A1[c], CSF_B1[c]), (CSF_A2[c], CSF_B2[c])]
            .into_iter()
            .filter(|(a, _)| *a > 0.0)
            .map(|(a, b)| {
                let taps = (-radius..=radius).map(|k| (-pi2 * (k as f32 / ppd).powi(2) / b).exp()).collect();
                (a * (std::f32::consts::PI / b).sqrt(), taps)
            })
            .collect();
        // The 2D filter is Σ weight · g(x) g(y): normalise it to sum to one.
        let total: f32 = parts.iter().map(|(a, t)| a * t.iter().sum::<f32>().powi(2)).sum();
        for (a, _) in &mut parts {
            *a /= total;
        }
        parts
    })
}

/// The feature pipeline's filters at `ppd`: the Gaussian (summing to one), its first and
/// second derivatives (positive and negative taps each summing to ±1, so that a flat
/// picture gives zero and a step of one gives one).
fn feature_filters(ppd: f32) -> (Taps, Taps, Taps) {
    let sigma = 0.5 * FEATURE_WIDTH * ppd;
    let radius = (3.0 * sigma).ceil() as i32;
    let g: Taps = (-radius..=radius).map(|k| (-(k * k) as f32 / (2.0 * sigma * sigma)).exp()).collect();
    let ks = (-radius..=radius).map(|k| k as f32);
    let dg: Taps = ks.clone().zip(&g).map(|(k, g)| -k * g).collect();
    let ddg: Taps = ks.zip(&g).map(|(k, g)| (k * k / (sigma * sigma) - 1.0) * g).collect();
    let balance = |t: Taps| {
        let pos: f32 = t.iter().filter(|v| **v > 0.0).sum();
        let neg: f32 = -t.iter().filter(|v| **v < 0.0).sum::<f32>();
        t.into_iter().map(|v| if v > 0.0 { v / pos } else { v / neg }).collect()
    };
    let sum: f32 = g.iter().sum();
    (g.iter().map(|v| v / sum).collect(), balance(dg), balance(ddg))
}

/// One picture's planes: Y, Cx and Cz.
fn opponent(img: &RgbaImage, spaces: &Spaces) -> [Vec<f32>; 3] {
    let lut: Vec<f32> = (0..=255u8).map(|v| crate::color::srgb8_to_linear([v, v, v]).x).collect();
    let mut planes: [Vec<f32>; 3] = Default::default();
    for p in img.pixels() {
        let c = spaces.ycxcz(Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize]));
        planes[0].push(c.x);
        planes[1].push(c.y);
        planes[2].push(c.z);
    }
    planes
}

/// The colour pipeline's error a pixel, in [0, 1].
fn colour_error(r: &[Vec<f32>; 3], t: &[Vec<f32>; 3], w: usize, h: usize, ppd: f32, s: &Spaces) -> Vec<f32> {
    let filters = csf_filters(ppd);
    let blur = |planes: &[Vec<f32>; 3]| -> [Vec<f32>; 3] {
        std::array::from_fn(|c| {
            let mut sum = vec![0.0f32; w * h];
            for (weight, taps) in &filters[c] {
                for (o, v) in sum.iter_mut().zip(separable(&planes[c], w, h, taps, taps)) {
                    *o += weight * v;
                }
            }
            sum
        })
    };
    let (fr, ft) = (blur(r), blur(t));
    let green = s.hunt_lab(Vec3::Y);
    let blue = s.hunt_lab(Vec3::Z);
    let cmax = hyab(green, blue).powf(QC);
    let knee = PC * cmax;
    (0..w * h)
        .into_par_iter()
        .map(|i| {
            let lab = |f: &[Vec<f32>; 3]| {
                let rgb = s.ycxcz_to_rgb(Vec3::new(f[0][i], f[1][i], f[2][i]));
                s.hunt_lab(rgb.clamp(Vec3::ZERO, Vec3::ONE))
            };
            let d = hyab(lab(&fr), lab(&ft)).powf(QC);
            if d < knee { d * PT / knee } else { PT + (d - knee) / (cmax - knee) * (1.0 - PT) }
        })
        .collect()
}

/// The feature difference a pixel, in [0, 1].
fn feature_difference(r: &[f32], t: &[f32], w: usize, h: usize, ppd: f32) -> Vec<f32> {
    let (g, dg, ddg) = feature_filters(ppd);
    // The achromatic channel as linear luminance in [0, 1].
    let gray = |y: &[f32]| -> Vec<f32> { y.iter().map(|v| (v + 16.0) / 116.0).collect() };
    let features = |y: &[f32]| {
        let y = gray(y);
        let magnitude = |a: Vec<f32>, b: Vec<f32>| -> Vec<f32> {
            a.iter().zip(&b).map(|(a, b)| (a * a + b * b).sqrt()).collect()
        };
        let edges = magnitude(separable(&y, w, h, &dg, &g), separable(&y, w, h, &g, &dg));
        let points = magnitude(separable(&y, w, h, &ddg, &g), separable(&y, w, h, &g, &ddg));
        (edges, points)
    };
    let ((er, pr), (et, pt)) = (features(r), features(t));
    (0..w * h)
        .into_par_iter()
        .map(|i| {
            let d = (er[i] - et[i]).abs().max((pr[i] - pt[i]).abs());
            (d / std::f32::consts::SQRT_2).powf(QF)
        })
        .collect()
}

/// LDR-ꟻLIP error a pixel of `test` against `reference` (8-bit sRGB, the same size) at
/// `ppd` pixels a degree: 0 where they cannot be told apart, up to 1.
pub fn flip_values(reference: &RgbaImage, test: &RgbaImage, ppd: f32) -> Vec<f32> {
    assert_eq!(reference.dimensions(), test.dimensions(), "ꟻLIP compares pictures of one size");
    let (w, h) = (reference.width() as usize, reference.height() as usize);
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let spaces = Spaces::new();
    let (r, t) = (opponent(reference, &spaces), opponent(test, &spaces));
    let colour = colour_error(&r, &t, w, h, ppd, &spaces);
    let features = feature_difference(&r[0], &t[0], w, h, ppd);
    colour.iter().zip(&features).map(|(c, f)| c.powf(1.0 - f)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_spaces_are_srgbs() {
        let s = Spaces::new();
        // The standard matrix's first row, and D65.
        let m = rgb_to_xyz();
        assert!((m.row(0) - Vec3::new(0.4124, 0.3576, 0.1805)).abs().max_element() < 2e-4, "{m}");
        assert!((s.white - Vec3::new(0.9505, 1.0, 1.089)).abs().max_element() < 1e-3, "{}", s.white);
        // White is L* 100 with no chroma; YCxCz round-trips.
        let lab = s.hunt_lab(Vec3::ONE);
        assert!((lab - Vec3::new(100.0, 0.0, 0.0)).abs().max_element() < 1e-3, "{lab}");
        let c = Vec3::new(0.2, 0.5, 0.9);
        assert!((s.ycxcz_to_rgb(s.ycxcz(c)) - c).abs().max_element() < 1e-5);
    }

    #[test]
    fn the_filters_keep_flat_pictures_flat() {
        let ppd = default_pixels_per_degree();
        assert!((ppd - 67.02).abs() < 0.01, "{ppd}");
        for parts in csf_filters(ppd) {
            let total: f32 = parts.iter().map(|(a, t)| a * t.iter().sum::<f32>().powi(2)).sum();
            assert!((total - 1.0).abs() < 1e-5);
        }
        let (g, dg, ddg) = feature_filters(ppd);
        assert!((g.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        assert!(dg.iter().sum::<f32>().abs() < 1e-5 && ddg.iter().sum::<f32>().abs() < 1e-5);
        // A step of one under the first derivative reads one.
        let step: f32 = dg.iter().enumerate().map(|(k, t)| if k < dg.len() / 2 { 0.0 } else { *t }).sum();
        assert!((step.abs() - 1.0).abs() < 1e-5, "{step}");
    }

    #[test]
    fn the_largest_colour_difference_is_green_against_blue() {
        let one = |c: [u8; 4]| RgbaImage::from_pixel(24, 24, image::Rgba(c));
        let ppd = default_pixels_per_degree();
        let e = flip_values(&one([0, 255, 0, 255]), &one([0, 0, 255, 255]), ppd);
        assert!(e.iter().all(|v| (v - 1.0).abs() < 1e-4), "{}", e[0]);
        let e = flip_values(&one([90, 90, 90, 255]), &one([90, 90, 90, 255]), ppd);
        assert!(e.iter().all(|v| *v == 0.0));
    }
}
