//! The resolution scale: the view drawn at fewer pixels and filtered up to its pane (the
//! same picture, softer), the status line saying so, and the automatic scale stepping
//! down while frames are slow (the harness's are a quarter of a second apart).

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;
use envmap_viewer::ViewerOptions;
use support::{settle, viewer};

/// The 3D view's pixels, as the harness shows them.
fn view_pixels(h: &mut egui_kittest::Harness<'static, envmap_viewer::ViewerApp>) -> image::RgbaImage {
    let img = h.render().unwrap();
    let r = h.state().view_rect().unwrap();
    let ppp = img.width() as f32 / 1000.0;
    let (x, y) = ((r.min.x * ppp) as u32, (r.min.y * ppp) as u32);
    let (w, hh) = ((r.width() * ppp) as u32, (r.height() * ppp) as u32);
    image::imageops::crop_imm(&img, x, y, w - 1, hh - 1).to_image()
}

#[test]
fn half_the_pixels_make_the_same_picture_softer_and_the_status_line_says_so() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    h.run_steps(4);
    let full = view_pixels(&mut h);
    h.state_mut().settings_mut().resolution_scale = 0.5;
    h.run_steps(4);
    assert_eq!(h.state().resolution_scale(), 0.5);
    let half = view_pixels(&mut h);
    h.run_steps(1);
    assert!(!h.state().drawn_into_pass(), "scaled, it is drawn into a texture and filtered up");
    assert_eq!(full.dimensions(), half.dimensions(), "it still fills its pane");
    let (mut diff, mut n) = (0f64, 0f64);
    for (a, b) in full.pixels().zip(half.pixels()) {
        for c in 0..3 {
            diff += (a[c] as f64 - b[c] as f64).abs();
        }
        n += 3.0;
    }
    let mean = diff / n;
    // Softer: less contrast between neighbouring pixels (the grid lines, the rim).
    let edges = |img: &image::RgbaImage| -> f64 {
        let mut e = 0.0;
        for y in 0..img.height() {
            for x in 1..img.width() {
                let (a, b) = (img.get_pixel(x - 1, y), img.get_pixel(x, y));
                e += (0..3).map(|c| (a[c] as f64 - b[c] as f64).abs()).sum::<f64>();
            }
        }
        e
    };
    let (sharp, soft) = (edges(&full), edges(&half));
    assert!(soft < 0.9 * sharp, "drawn at half the pixels, the view is as sharp ({soft} against {sharp})");
    assert!(mean < 6.0, "the half-size picture is another picture (mean difference {mean} of 255)");
    use egui_kittest::kittest::Queryable;
    h.get_by_label("drawn at 50 %");
    let dir = envmap_testkit::snapshot::failure_dir();
    std::fs::create_dir_all(&dir).unwrap();
    half.save(dir.join("viewer-resolution-50.png")).unwrap();
}

#[test]
fn slow_frames_lower_the_automatic_scale_and_the_status_line_says_why() {
    let Some(mut h) = viewer(ViewerOptions { fresh: true, ..Default::default() }) else { return };
    settle(&mut h);
    h.state_mut().settings_mut().auto_resolution = true;
    // Frames back to back, each a quarter of a second (an orbit keeps them coming).
    h.state_mut().set_continuous(true);
    h.run_steps(60);
    assert_eq!(h.state().resolution_scale(), 0.5, "250 ms frames bring it to the floor");
    use egui_kittest::kittest::Queryable;
    h.get_by_label("drawn at 50 % (automatic: frames over 50 ms)");
    // Fast frames bring it back.
    h.state_mut().settings_mut().auto_resolution = false;
    h.run_steps(2);
    assert_eq!(h.state().resolution_scale(), 1.0, "automatic off: the panel's 100 %");
}
