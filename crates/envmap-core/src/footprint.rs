//! How one pixel's cube-map lookup is filtered: the footprint of the pixel on the face,
//! a few taps along its long axis where it is long and thin, and each tap's level of
//! detail chosen so that the filter is as wide as the pixel, no wider.
//!
//! A GPU's trilinear lookup takes the level `log2(ρ)`, `ρ` the longer of the footprint's
//! two axes in texels. That level's texels are already `ρ` wide, and the bilinear tent
//! over them doubles it, so the lookup blurs about twice as wide as the pixel along the
//! short axis, and much more where the footprint is long and thin (a mirror sphere's
//! rim, where one pixel sweeps across the sky along the radius). Measured against a
//! path tracer's box-filtered pixels (`tests/data/truth`), that blur was the whole of the
//! difference on the skybox and most of it on curved mirrors.
//!
//! Here the footprint's axes (`major` ≥ `minor`, in level-0 texels, on the centre's face:
//! the neighbouring pixels' direction changes through the projection's derivative, as a
//! GPU measures them, [`crate::cube::face_st_derivative`]) set the taps:
//!
//! - **Long** (`major ≥ 2·max(minor, 1)`): `N = ⌊major / max(minor, 1)⌋` taps spread over
//!   the pixel along the major axis, at most [`MAX_TAPS`], each covering `major / N`.
//! - **Round and wide** (over a texel across, [`Spread::Wide`]): 2 × 2 taps, each
//!   covering half the pixel each way. One lookup's filter changes shape with where it
//!   falls between texels, and four even that out: on a photograph, a footprint of 1.5
//!   texels went from 1.1 codes off its box to 0.4. On a software rasterizer the GPU's
//!   objects keep one tap there ([`Spread::Long`], the frame plan's `DeviceLod` step):
//!   they are most of a curved mirror, and it pays every extra tap of a lane's group in
//!   every lane (two extra taps over the default sphere cost more than its whole frame).
//! - Otherwise (magnified, or round): one tap, as before.
//!
//! Each tap reads the level a GPU picks for its width `w`, `log2(w)`, plus [`BIAS`] (and
//! never below level 0): that level's texels are `w` wide already and the bilinear tent
//! over them doubles it, so unbiased the filter is about twice as wide as the pixel. The
//! bias is measured against the path-traced references (`tests/truth.rs`): on the sky it
//! is the nearest; on the GPU's objects, a level sharper took the mirror sphere from 4.7
//! to 3.8 codes but the mirror cube's worst face from 2.6 to 3.2, and no bias made both
//! worse (7.5 and 2.8), so one bias serves both. On the GPU a single tap takes gradients
//! along the face's axes, which give the exact level on any sampler, or on a software
//! rasterizer the device's own biased lookup (the frame plan's `DeviceLod` step: on
//! lavapipe the same level, at half the cost).
//!
//! Hardware anisotropic filtering (`anisotropy_clamp`) does the same in spirit, but how
//! a device shapes its footprint, counts its taps and picks their level is its own: the
//! CPU reference could not be its twin. These taps are explicit in both renderers
//! (`shaders/cube.wgsl`'s `footprint_lookup`).

use crate::camera::{OrbitCamera, RayGen};
use crate::cube::{face_st_derivative, world_to_cube};
use crate::scene::Scene;
use glam::{Vec2, Vec3};

/// The most taps one lookup takes (a longer footprint blurs along its length).
pub const MAX_TAPS: u32 = 8;

/// Levels of detail added to a GPU's `log2(w)` for a tap covering `w` texels.
pub const BIAS: f32 = -0.5;

/// Which footprints take several taps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spread {
    /// Long footprints only: an object's lookups under the GPU's `DeviceLod` step, which
    /// a software rasterizer would pay 2 × 2 taps for in every lane.
    Long,
    /// Long ones, and round ones over a texel wide (2 × 2): every lookup of the CPU
    /// reference and of the GPU's plain path.
    Wide,
}

/// How to read one pixel's lookup: a grid of `along.0 × across.0` taps, tap `(i, j)` at
/// `centre + along.1 · ((i + ½) / along.0 − ½) + across.1 · ((j + ½) / across.0 − ½)`, each
/// at level of detail `lod`. All in cube space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Taps along the major axis, and the direction change across the pixel along it.
    pub along: (u32, Vec3),
    /// Taps along the minor axis (2 only for a round footprint over a texel wide), and
    /// the direction change across the pixel along it.
    pub across: (u32, Vec3),
    /// Each tap's level of detail.
    pub lod: f32,
}

/// The level of detail of a tap covering `w` level-0 texels: a GPU's `log2(w)` plus
/// [`BIAS`], never below 0 (see the module docs).
pub fn level_for_width(w: f32) -> f32 {
    let l = w.log2() + BIAS;
    if l.is_finite() { l.max(0.0) } else { 0.0 }
}

/// The footprint of a lookup along cube-space direction `c` in a cube of faces `size`,
/// whose neighbours one pixel to the right and one down look along `c + dx` and `c + dy`.
pub fn footprint(size: u32, c: Vec3, dx: Vec3, dy: Vec3, spread: Spread) -> Footprint {
    // Face coordinates span [-1, 1] across `size` texels.
    let half = size as f32 * 0.5;
    let ax = (face_st_derivative(c, dx) * half).length();
    let ay = (face_st_derivative(c, dy) * half).length();
    let ((major, along), (minor, across)) =
        if ax >= ay { ((ax, dx), (ay, dy)) } else { ((ay, dy), (ax, dx)) };
    if !(major.is_finite() && minor.is_finite()) {
        return Footprint { along: (1, Vec3::ZERO), across: (1, Vec3::ZERO), lod: 0.0 };
    }
    let ratio = (major / minor.max(1.0)).floor();
    // A footprint over half a face (a silhouette's neighbour looking elsewhere) is no
    // patch to spread taps over: one tap, at its level.
    let (n, m) = if major > half {
        (1, 1)
    } else if ratio >= 2.0 {
        (ratio.min(MAX_TAPS as f32) as u32, 1)
    } else if spread == Spread::Wide && minor > 1.0 {
        (2, 2)
    } else {
        (1, 1)
    };
    let w = (major / n as f32).max(minor / m as f32);
    Footprint { along: (n, along), across: (m, across), lod: level_for_width(w) }
}

/// Whether every sky pixel of a `width × height` picture of `scene` from `camera`, looking
/// up a cube of faces `size`, takes a single tap (a magnified sky: under two texels along
/// its longer axis, one along its shorter), so that the sky is the plain biased lookup.
/// The footprint changes smoothly over the picture; it is sampled on a grid, and each
/// bound kept with a quarter to spare. A box-projected sky (a local probe) never is.
pub fn sky_takes_one_tap(
    scene: &Scene,
    camera: &OrbitCamera,
    (width, height): (u32, u32),
    size: u32,
) -> bool {
    if scene.probe.local || width == 0 || height == 0 {
        return false;
    }
    let rays = RayGen::new(camera, width, height);
    let look = |p: Vec2| world_to_cube(scene.env_dir(rays.dir(rays.ndc(p))));
    let half = size as f32 * 0.5;
    let (gx, gy) = (32, 18);
    (0..=gy).all(|j| {
        (0..=gx).all(|i| {
            let p = Vec2::new(
                i as f32 / gx as f32 * (width - 1) as f32,
                j as f32 / gy as f32 * (height - 1) as f32,
            );
            let c = look(p);
            let ax = (face_st_derivative(c, look(p + Vec2::X) - c) * half).length();
            let ay = (face_st_derivative(c, look(p + Vec2::Y) - c) * half).length();
            1.25 * ax.max(ay) < 2.0 && 1.25 * ax.min(ay) <= 1.0
        })
    })
}

impl Footprint {
    /// How many taps in all.
    pub fn taps(&self) -> u32 {
        self.along.0 * self.across.0
    }

    /// The mean of `sample(direction, lod)` over the taps.
    pub fn filter(&self, c: Vec3, mut sample: impl FnMut(Vec3, f32) -> Vec3) -> Vec3 {
        let ((n, a), (m, b)) = (self.along, self.across);
        if self.taps() <= 1 {
            return sample(c, self.lod);
        }
        let mut sum = Vec3::ZERO;
        for i in 0..n {
            let s = (i as f32 + 0.5) / n as f32 - 0.5;
            for j in 0..m {
                let t = (j as f32 + 0.5) / m as f32 - 0.5;
                sum += sample(c + a * s + b * t, self.lod);
            }
        }
        sum / self.taps() as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cube::{Face, face_uv_to_dir};
    use glam::Vec2;

    /// The +Z face's direction at texel coordinates (x, y) of a face `size` wide.
    fn at(size: u32, x: f32, y: f32) -> Vec3 {
        face_uv_to_dir(Face::PosZ, Vec2::new(x, y) / size as f32)
    }

    #[test]
    fn footprints_take_taps_along_their_length_and_two_by_two_when_round_and_wide() {
        let c = at(256, 128.0, 128.0);
        let d = |x: f32, y: f32| at(256, 128.0 + x, 128.0 + y) - c;
        // Four texels by four: the sky takes 2 x 2 taps, each two texels wide; an object
        // one, four wide.
        let f = footprint(256, c, d(4.0, 0.0), d(0.0, 4.0), Spread::Wide);
        assert_eq!((f.along.0, f.across.0), (2, 2));
        assert!((f.lod - level_for_width(2.0)).abs() < 1e-5, "{f:?}");
        let f = footprint(256, c, d(4.0, 0.0), d(0.0, 4.0), Spread::Long);
        assert_eq!(f.taps(), 1);
        assert!((f.lod - (2.0 + BIAS)).abs() < 1e-5, "{f:?}");
        // Sixteen by two: eight taps along the long axis, each two texels wide.
        for spread in [Spread::Wide, Spread::Long] {
            let f = footprint(256, c, d(0.0, 16.0), d(2.0, 0.0), spread);
            assert_eq!((f.along.0, f.across.0, f.taps()), (8, 1, 8));
            assert!((f.along.1 - d(0.0, 16.0)).length() < 1e-6);
            assert!((f.lod - level_for_width(2.0)).abs() < 1e-5);
        }
        // Magnified (under a texel a pixel): one tap at level 0, however thin.
        let f = footprint(256, c, d(0.9, 0.0), d(0.0, 0.1), Spread::Wide);
        assert_eq!((f.taps(), f.lod), (1, 0.0));
        // Under twice as long as wide: round enough for one tap.
        assert_eq!(footprint(256, c, d(1.9, 0.0), d(0.0, 0.9), Spread::Long).taps(), 1);
        // Very long: capped, each tap then wider than the footprint's width.
        let f = footprint(256, c, d(100.0, 0.0), d(0.0, 1.0), Spread::Long);
        assert_eq!(f.taps(), MAX_TAPS);
        assert!((f.lod - level_for_width(100.0 / 8.0)).abs() < 1e-3);
        // Over half a face: one tap, however long, at the whole length's level.
        let f = footprint(256, c, d(140.0, 0.0), d(0.0, 1.0), Spread::Long);
        assert_eq!(f.taps(), 1);
        assert!((f.lod - level_for_width(140.0)).abs() < 1e-2, "{f:?}");
        // Nonsense neighbours give one plain tap, not a panic.
        let f = footprint(256, c, Vec3::NAN, Vec3::ZERO, Spread::Wide);
        assert_eq!((f.taps(), f.lod), (1, 0.0));
    }

    #[test]
    fn taps_cover_the_pixel_evenly() {
        // A linear function's mean over the taps is its value at the centre.
        let c = at(256, 100.0, 50.0);
        let d = |x: f32, y: f32| at(256, 100.0 + x, 50.0 + y) - c;
        for (dx, dy) in [(d(4.0, 0.0), d(0.0, 4.0)), (d(0.0, 30.0), d(3.0, 0.0)), (d(0.5, 0.0), d(0.0, 0.5))]
        {
            let f = footprint(256, c, dx, dy, Spread::Wide);
            let mut seen = Vec::new();
            let mean = f.filter(c, |q, _| {
                seen.push(q);
                q
            });
            assert_eq!(seen.len() as u32, f.taps());
            assert!((mean - c).length() < 1e-6, "{f:?}");
        }
    }

    #[test]
    fn a_window_sized_sky_is_one_tap_and_a_thumbnail_is_not() {
        let scene = Scene::default();
        let cam = OrbitCamera::default();
        // 512-texel faces: magnified at 1280x720, minified at 160x90.
        assert!(sky_takes_one_tap(&scene, &cam, (1280, 720), 512));
        assert!(!sky_takes_one_tap(&scene, &cam, (160, 90), 512));
        // What the grid says holds between its points: every pixel of a mid-sized frame
        // near the bound, by brute force.
        let (w, h) = (640, 360);
        let one = sky_takes_one_tap(&scene, &cam, (w, h), 512);
        let rays = RayGen::new(&cam, w, h);
        let look = |p: Vec2| world_to_cube(scene.env_dir(rays.dir(rays.ndc(p))));
        let all = (0..h).step_by(3).all(|y| {
            (0..w).step_by(3).all(|x| {
                let p = Vec2::new(x as f32, y as f32);
                let c = look(p);
                footprint(512, c, look(p + Vec2::X) - c, look(p + Vec2::Y) - c, Spread::Wide).taps() == 1
            })
        });
        assert!(!one || all, "the grid said one tap, a pixel takes more");
        // A local probe's sky is box-projected: never assumed.
        let local =
            Scene { probe: crate::LocalProbe { local: true, ..Default::default() }, ..Scene::default() };
        assert!(!sky_takes_one_tap(&local, &cam, (1280, 720), 512));
    }

    #[test]
    fn widths_map_to_a_gpus_level_with_the_bias() {
        assert_eq!(level_for_width(0.0), 0.0);
        assert_eq!(level_for_width(1.0), 0.0);
        assert!((level_for_width(8.0) - (3.0 + BIAS)).abs() < 1e-6);
        assert_eq!(level_for_width(f32::NAN), 0.0);
        assert_eq!(level_for_width(f32::INFINITY), 0.0);
    }
}
