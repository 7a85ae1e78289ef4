//! Our ꟻLIP (`envmap_core::flip`, written from the paper) against NVIDIA's own C++
//! implementation (the `nv-flip` crate, a dev-dependency for this test only), on the
//! project's image pairs: golden pictures that differ as renderings do (a material, a
//! roughness, a probe), and a golden against itself shifted by a pixel, blurred and
//! noised. The mean error must agree within 1 %, and the error maps pixel by pixel: 99 %
//! within 5e-4, every one within 5e-3 (measured: 0.02 %, 1.5e-4 and 9e-4 at most).

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use image::RgbaImage;
use std::path::Path;

fn golden(name: &str) -> RgbaImage {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/snapshots").join(name);
    image::open(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())).into_rgba8()
}

fn nvidia(reference: &RgbaImage, test: &RgbaImage) -> Vec<f32> {
    let (w, h) = reference.dimensions();
    let rgb = |img: &RgbaImage| -> Vec<u8> { img.pixels().flat_map(|p| [p[0], p[1], p[2]]).collect() };
    let r = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(reference));
    let t = nv_flip::FlipImageRgb8::with_data(w, h, &rgb(test));
    nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec()
}

/// `img` changed as a renderer's mistakes change a picture.
fn shifted(img: &RgbaImage) -> RgbaImage {
    RgbaImage::from_fn(img.width(), img.height(), |x, y| *img.get_pixel(x.saturating_sub(1), y))
}

fn blurred(img: &RgbaImage) -> RgbaImage {
    image::imageops::blur(img, 1.5)
}

fn noised(img: &RgbaImage) -> RgbaImage {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    RgbaImage::from_fn(img.width(), img.height(), |x, y| {
        let mut p = *img.get_pixel(x, y);
        for c in 0..3 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            p[c] = (p[c] as i32 + (state % 41) as i32 - 20).clamp(0, 255) as u8;
        }
        p
    })
}

#[test]
fn our_flip_agrees_with_nvidias() {
    let pairs = [
        ("debug-sphere-f0-0.04.png", "debug-sphere-f0-0.1.png"),
        ("debug-sphere-f0-0.1.png", "debug-sphere-f0-1.png"),
        ("debug-cube-no-envmap.png", "debug-cube-f0-1.png"),
        ("glossy-venice-sphere-r0.png", "glossy-venice-sphere-r0.25.png"),
        ("glossy-venice-sphere-r0.5.png", "glossy-venice-sphere-r1.png"),
        ("room-sphere-distant.png", "room-sphere-local.png"),
        ("refract-glass-sphere.png", "refract-frosted-glass-sphere.png"),
        ("scene-two-spheres.png", "scene-two-spheres-no-dynamic.png"),
        ("scene-fox-on-a-plane.png", "scene-room-mirror.png"),
    ];
    let mut cases: Vec<(String, RgbaImage, RgbaImage)> =
        pairs.iter().map(|(a, b)| (format!("{a} / {b}"), golden(a), golden(b))).collect();
    let base = golden("room-sphere-local.png");
    cases.push(("shifted a pixel".into(), base.clone(), shifted(&base)));
    cases.push(("blurred".into(), base.clone(), blurred(&base)));
    cases.push(("noised".into(), base.clone(), noised(&base)));
    let mut failures = Vec::new();
    for (name, r, t) in &cases {
        let ours = envmap_core::flip::flip(r, t).values;
        let theirs = nvidia(r, t);
        let mean = |v: &[f32]| v.iter().map(|x| *x as f64).sum::<f64>() / v.len() as f64;
        let (mo, mt) = (mean(&ours), mean(&theirs));
        let mut d: Vec<f32> = ours.iter().zip(&theirs).map(|(a, b)| (a - b).abs()).collect();
        d.sort_by(f32::total_cmp);
        let (p99, max) = (d[d.len() * 99 / 100], d[d.len() - 1]);
        let line = format!(
            "{name}: mean {mo:.5} (nv-flip {mt:.5}, {:+.3} %), map p99 {p99:.5}, max {max:.5}",
            100.0 * (mo - mt) / mt
        );
        eprintln!("{line}");
        if (mo - mt).abs() > 0.01 * mt || p99 > 5e-4 || max > 5e-3 {
            failures.push(line);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The error pictures' colours: our magma (from matplotlib) and NVIDIA's, code for code
/// within one.
#[test]
fn the_magma_scale_is_nvidias() {
    let ours = envmap_core::flip::magma();
    let theirs = nv_flip::magma_lut().to_vec();
    assert_eq!(ours.len() * 3, theirs.len());
    for (i, (o, t)) in ours.iter().zip(theirs.chunks(3)).enumerate() {
        assert!((0..3).all(|c| o[c].abs_diff(t[c]) <= 1), "colour {i}: {o:?} against {t:?}");
    }
}
