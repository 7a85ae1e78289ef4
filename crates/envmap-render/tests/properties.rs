//! Property tests of the GPU renderer: random valid scenes (the strategies the CPU
//! properties use) render without error or panic on the GPU, every pixel opaque, and
//! close to the CPU reference: where the reference is lit, the GPU is not black (a NaN
//! shows as black), and the mean difference stays small.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

mod support;

use envmap_core::cpu::{self, RenderSettings};
use envmap_testkit::strategies::{cameras, envs, scenes};
use proptest::prelude::*;
use std::sync::{Mutex, OnceLock};

/// One device for every case; a static, never dropped (wgpu's drop at thread exit runs
/// after its own thread-locals are gone).
fn gpu() -> &'static Mutex<Option<envmap_render::Headless>> {
    static GPU: OnceLock<Mutex<Option<envmap_render::Headless>>> = OnceLock::new();
    GPU.get_or_init(|| Mutex::new(support::headless()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn any_valid_scene_renders_on_the_gpu_as_on_the_cpu(
        scene in scenes(),
        camera in cameras(),
        env in 0usize..3,
        width in 1u32..24,
        height in 1u32..24,
    ) {
        prop_assume!(camera.validate().is_ok());
        {
            let mut guard = gpu().lock().unwrap_or_else(|e| e.into_inner());
            let Some(gpu) = guard.as_mut() else { return Ok(()) };
            let prepared = &envs()[env];
            gpu.set_environment(prepared).unwrap();
            let got = gpu.render(&scene, &camera, (width, height)).unwrap();
            prop_assert_eq!(got.dimensions(), (width, height));
            prop_assert!(got.pixels().all(|p| p.0[3] == 255));
            let settings = RenderSettings { width, height, samples: 4 };
            let want = cpu::render(&scene, &camera, prepared, &settings, None).unwrap();
            let (mut dark, mut diff) = (0u32, 0u64);
            for (g, w) in got.pixels().zip(want.pixels()) {
                if g.0[..3] == [0, 0, 0] && w.0[..3].iter().any(|&c| c > 40) {
                    dark += 1;
                }
                diff += (0..3).map(|k| g.0[k].abs_diff(w.0[k]) as u64).sum::<u64>();
            }
            // The GPU picks mip levels from screen derivatives, the CPU from neighbouring
            // rays. They agree closely, but not to the 1/60000 that a sun of 60000 (env 1)
            // needs to look the same in a level blend, nor at a field of view near 180° on
            // a picture of a few pixels: the pictures are compared where level selection
            // means the same thing. (Every case above still renders, opaque, no error.)
            if env != 1 && camera.fov_y_deg <= 120.0 && width.min(height) >= 4 {
                let n = width * height;
                prop_assert!(dark * 20 <= n.max(20), "{} of {} pixels black on the GPU only", dark, n);
                let mean = diff as f64 / (3 * n) as f64;
                prop_assert!(mean < 24.0, "mean difference {:.1} codes", mean);
            }
        }
    }
}
