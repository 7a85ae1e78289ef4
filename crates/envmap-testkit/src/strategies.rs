//! Random valid scenes, cameras and environments for property tests (feature
//! `strategies`): shared by the CPU properties (envmap-core) and the GPU ones
//! (envmap-render).

use envmap_core::tonemap::ToneMapper;
use envmap_core::{
    CubeMap, DirectionalLight, F0, Needs, OrbitCamera, PreparedEnvironment, Scene, SceneObject, Shape,
};
use glam::{Quat, Vec3};
use proptest::prelude::*;
use std::sync::OnceLock;

/// The environments, prepared once with everything the CPU may need.
pub fn envs() -> &'static [PreparedEnvironment; 3] {
    static ENVS: OnceLock<[PreparedEnvironment; 3]> = OnceLock::new();
    ENVS.get_or_init(|| {
        let all = Needs { mips: true, prefiltered: true, sh9: true };
        let sun = CubeMap::from_fn_linear_supersampled(8, 1, "sun", true, |d| {
            if d.dot(Vec3::new(0.3, 0.8, 0.5).normalize()) > 0.97 {
                Vec3::splat(60000.0)
            } else {
                d.abs() * 0.3
            }
        });
        let tiny = CubeMap::from_linear_f32(1, (0..24).map(|i| (i % 5) as f32 * 0.25).collect(), "tiny")
            .expect("24 floats are a 1x1 cube");
        [
            PreparedEnvironment::with(envmap_core::builtin::debug(8), all),
            PreparedEnvironment::with(sun, all),
            PreparedEnvironment::with(tiny, all),
        ]
    })
}

fn unit_vec() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_map(|(x, y, z)| Vec3::new(x, y, z))
        .prop_filter("not zero", |v| v.length() > 1e-3)
}

prop_compose! {
    /// Valid scenes: a sphere, a cube or none, anywhere, turned and scaled, of any F0,
    /// roughness, exposure and tone mapper, lit from any side.
    pub fn scenes()(
        shape in prop::option::of(prop_oneof![Just(Shape::Sphere), Just(Shape::Cube)]),
        translation in (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0),
        axis in unit_vec(), angle in -10.0f32..10.0,
        scale in (0.01f32..5.0, 0.01f32..5.0, 0.01f32..5.0),
        f0 in 0.0f32..=1.0,
        roughness in 0.0f32..=1.0,
        shininess in 1.0f32..=10000.0,
        base in (0.0f32..=1.0, 0.0f32..=1.0, 0.0f32..=1.0),
        env_mapping in any::<bool>(),
        light in unit_vec(),
        skybox in any::<bool>(),
        exposure in Scene::EXPOSURE_RANGE,
        tonemap in prop_oneof![Just(ToneMapper::None), Just(ToneMapper::AcesFitted), Just(ToneMapper::PbrNeutral), Just(ToneMapper::Reinhard)],
        env_rotation_deg in -1e4f32..1e4,
        diffuse_ibl in any::<bool>(),
        probe in (
            any::<bool>(),
            (-6.0f32..-0.5, -6.0f32..-0.5, -6.0f32..-0.5),
            (0.5f32..6.0, 0.5f32..6.0, 0.5f32..6.0),
            (0.0f32..=1.0, 0.0f32..=1.0, 0.0f32..=1.0),
        ),
    ) -> Scene {
        let object = shape.map(|shape| {
            let mut o = SceneObject::new(shape);
            o.transform.translation = translation.into();
            o.transform.rotation = Quat::from_axis_angle(axis.normalize(), angle);
            o.transform.scale = scale.into();
            o
        });
        let d = Scene::default();
        let material = envmap_core::Material {
            f0: F0::new(f0).expect("drawn in [0, 1]"),
            roughness,
            shininess,
            base_color: base.into(),
            env_mapping,
            ..d.material
        };
        Scene {
            object,
            material,
            light: DirectionalLight::new(light, Vec3::ONE).expect("a unit direction"),
            skybox,
            exposure,
            tonemap,
            env_rotation_deg,
            diffuse_ibl,
            probe: {
                // A box around the origin and a capture point anywhere inside it.
                let (local, min, max, t) = probe;
                let (min, max) = (Vec3::from(min), Vec3::from(max));
                envmap_core::LocalProbe { local, position: min + (max - min) * Vec3::from(t), min, max }
            },
            ..d
        }
    }
}

prop_compose! {
    /// Valid orbit cameras: any yaw, pitch, distance and field of view.
    pub fn cameras()(
        yaw_deg in -1e4f32..1e4,
        pitch_deg in -OrbitCamera::MAX_PITCH..=OrbitCamera::MAX_PITCH,
        distance in 0.01f32..100.0,
        fov_y_deg in 1.0f32..=179.0,
        target in (-5.0f32..5.0, -5.0f32..5.0, -5.0f32..5.0),
        near in 0.001f32..1.0,
        far_over_near in 1.01f32..1e5,
    ) -> OrbitCamera {
        OrbitCamera { yaw_deg, pitch_deg, distance, fov_y_deg, target: target.into(), near, far: near * far_over_near }
    }
}
