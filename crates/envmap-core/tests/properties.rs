//! Property tests of the CPU reference renderer: any valid scene (camera, F0, roughness,
//! exposure, tone mapper, sizes, rotations, light, object transform) on any of three
//! environments (8-bit, HDR with a sun of 60000, and one with faces of 1 texel) renders
//! without panicking, and every pixel is finite and non-negative in linear light.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_core::cpu::{self, RenderSettings};
use envmap_testkit::strategies::{cameras, envs, scenes};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn any_valid_scene_renders_finite_non_negative_pixels(
        scene in scenes(),
        camera in cameras(),
        env in 0usize..3,
        width in 1u32..24,
        height in 1u32..24,
        samples in prop_oneof![Just(1u32), Just(4u32)],
    ) {
        prop_assume!(camera.validate().is_ok());
        let settings = RenderSettings { width, height, samples };
        let px = cpu::render_linear(&scene, &camera, &envs()[env], &settings, None).unwrap();
        prop_assert_eq!(px.len(), (width * height) as usize);
        for (i, p) in px.iter().enumerate() {
            prop_assert!(p.is_finite() && p.min_element() >= 0.0, "pixel {} is {:?}", i, p);
        }
        let img = cpu::render(&scene, &camera, &envs()[env], &settings, None).unwrap();
        prop_assert!(img.pixels().all(|p| p.0[3] == 255));
    }
}
