//! The footprint filter against the pixel it stands for, on a real photograph (Creek): the
//! box average of the cube map (its bilinear reconstruction) over one pixel's footprint,
//! by brute force, is what a path tracer's box-filtered pixel sees of it.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_core::color::linear_to_srgb;
use envmap_core::cube::face_uv_to_dir;
use envmap_core::footprint::{Spread, footprint};
use envmap_core::mips::MipChain;
use envmap_core::{Face, load_environment};
use envmap_testkit::data as testdata;
use glam::{Vec2, Vec3};

fn codes(v: Vec3) -> [f32; 3] {
    v.to_array().map(|x| 255.0 * linear_to_srgb(x.clamp(0.0, 1.0)))
}

fn mean_codes(a: Vec3, b: Vec3) -> f32 {
    let (p, q) = (codes(a), codes(b));
    (0..3).map(|c| (p[c] - q[c]).abs()).sum::<f32>() / 3.0
}

#[test]
fn footprint_lookups_are_the_pixels_box_where_one_trilinear_lookup_is_not() {
    let Some(dir) = testdata::data("cubemaps/Creek") else { return };
    let cube = load_environment(dir.to_str().unwrap(), &Default::default()).unwrap().to_linear_f32();
    let size = cube.size();
    let chain = MipChain::build(cube);
    // (pixel's extent along the face's u and v, in texels; the most codes the taps may be
    // off on average). A GPU's trilinear lookup at log2 of the longer axis is measured too.
    let cases = [(1.5, 1.5, 1.5), (4.0, 4.0, 2.5), (8.0, 8.0, 3.0), (20.0, 2.0, 1.5), (3.0, 40.0, 2.5)];
    for (lx, ly, most) in cases {
        let (mut taps, mut trilinear) = (0.0, 0.0);
        let places = 120;
        for k in 0..places {
            let face = Face::ALL[k % 6];
            let (x, y) = (40.0 + (k as f32 * 37.3) % 430.0, 40.0 + (k as f32 * 91.7) % 430.0);
            let at = |x: f32, y: f32| face_uv_to_dir(face, Vec2::new(x, y) / size as f32);
            let c = at(x, y);
            let (dx, dy) = (at(x + lx, y) - c, at(x, y + ly) - c);
            let mut truth = Vec3::ZERO;
            let n = 32;
            for i in 0..n {
                for j in 0..n {
                    let s = (i as f32 + 0.5) / n as f32 - 0.5;
                    let t = (j as f32 + 0.5) / n as f32 - 0.5;
                    truth += chain.sample_cube_lod(c + dx * s + dy * t, 0.0);
                }
            }
            truth /= (n * n) as f32;
            let f = footprint(size, c, dx, dy, Spread::Wide);
            taps += mean_codes(f.filter(c, |d, lod| chain.sample_cube_lod(d, lod)), truth);
            trilinear += mean_codes(chain.sample_cube_lod(c, lx.max(ly).log2()), truth);
        }
        let (taps, trilinear) = (taps / places as f32, trilinear / places as f32);
        eprintln!("{lx} x {ly} texels: footprint {taps:.2} codes, trilinear {trilinear:.2}");
        assert!(taps <= most, "{lx} x {ly}: the footprint's taps are {taps:.2} codes from the box");
        assert!(
            taps < 0.8 * trilinear,
            "{lx} x {ly}: taps {taps:.2}, no better than trilinear {trilinear:.2}"
        );
    }
}
