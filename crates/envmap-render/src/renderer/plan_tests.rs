//! The frame plan's unit tests: where each step runs, without a device.

use super::*;
use envmap_core::{Prop, Transform};

fn caps(samples: u32, resolve: Option<Resolve>) -> Caps {
    Caps { samples, resolve, direct: true, software: false }
}

fn sphere() -> Vec<Vec3> {
    envmap_core::Builtin::Sphere.mesh().positions.iter().map(|p| Vec3::from_array(*p)).collect()
}

fn plan_of(scene: &Scene, camera: &OrbitCamera, size: (u32, u32), c: Caps, steps: Steps) -> FramePlan {
    let positions = sphere();
    let input =
        PlanInput { scene, camera, size, env_size: 512, model: ModelInfo::default(), sphere: &positions };
    plan(&input, &c, steps).0
}

#[test]
fn culling_leaves_out_only_what_cannot_show() {
    let at = |shape, scale: f32| SceneObject {
        shape,
        transform: Transform { scale: Vec3::splat(scale), ..Transform::default() },
    };
    let near = 0.05;
    let sphere = at(Shape::Sphere, 1.0);
    assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 3.0), near), Cull::Back);
    assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.2, 0.3), near), Cull::Front);
    // Between the mesh and the sphere it approximates, and where the near plane cuts in.
    assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 1.005), near), Cull::Nothing);
    assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 1.1), near), Cull::Nothing);
    assert_eq!(Cull::seen_from(&sphere, Vec3::new(0.0, 0.0, 0.9), near), Cull::Nothing);
    // Distances are the world's: a large sphere from far inside its own 1 %.
    assert_eq!(Cull::seen_from(&at(Shape::Sphere, 100.0), Vec3::new(0.0, 0.0, 98.0), near), Cull::Front);
    let cube = at(Shape::Cube, 1.0);
    assert_eq!(Cull::seen_from(&cube, Vec3::new(0.9, 3.0, 0.9), near), Cull::Back);
    assert_eq!(Cull::seen_from(&cube, Vec3::new(0.5, -0.5, 0.5), near), Cull::Front);
    let plane = at(Shape::Plane, 4.0);
    assert_eq!(Cull::seen_from(&plane, Vec3::new(9.0, 2.0, 0.0), near), Cull::Back);
    assert_eq!(Cull::seen_from(&plane, Vec3::new(0.0, -2.0, 0.0), near), Cull::Front);
    assert_eq!(Cull::seen_from(&at(Shape::Model, 1.0), Vec3::new(0.0, 0.0, 9.0), near), Cull::Nothing);
}

#[test]
fn no_step_is_the_reference_and_the_reference_takes_no_step() {
    let scene = Scene::default();
    let cam = OrbitCamera::default();
    for samples in [1, 4] {
        let p = plan_of(&scene, &cam, (1280, 720), caps(samples, Some(Resolve::Shader)), Steps::NONE);
        assert_eq!(p, FramePlan::reference(&scene, samples));
        assert_eq!(p.steps(), Steps::NONE);
    }
}

#[test]
fn each_step_runs_where_it_applies_and_only_when_allowed() {
    let cam = OrbitCamera::default();
    let big = (1280, 720);
    let all = Steps::all();
    let shader = caps(4, Some(Resolve::Shader));
    // The default sphere at 1280x720: layered, culled, no depth, its ring and hull.
    let p = plan_of(&Scene::default(), &cam, big, shader, all);
    for s in [Step::Layers, Step::Cull, Step::NoDepth, Step::SkyRing, Step::SphereHull, Step::GrownHull] {
        assert!(p.ran(s), "{s:?} at 1280x720: {p:?}");
        assert!(!plan_of(&Scene::default(), &cam, big, shader, all.without(s)).ran(s), "{s:?} left out");
    }
    assert!(!p.ran(Step::SkyAlone) && !p.ran(Step::DeviceLod));
    assert_eq!((p.samples, p.sky_samples), (4, 1));
    // The device's own level of detail, on a software rasterizer only; with it, faces
    // of 512 under 720 rows are a magnified sky, under 90 rows not.
    let soft = Caps { software: true, ..shader };
    assert!(!p.ran(Step::MagnifiedSky), "a hardware GPU's one tap is the exact one: {p:?}");
    let q = plan_of(&Scene::default(), &cam, big, soft, all);
    assert!(q.ran(Step::MagnifiedSky), "{q:?}");
    for steps in [all.without(Step::MagnifiedSky), all.without(Step::DeviceLod)] {
        assert!(!plan_of(&Scene::default(), &cam, big, soft, steps).ran(Step::MagnifiedSky));
    }
    assert!(!plan_of(&Scene::default(), &cam, (160, 90), soft, all).ran(Step::MagnifiedSky));
    assert!(plan_of(&Scene::default(), &cam, big, soft, all).ran(Step::DeviceLod));
    assert!(!plan_of(&Scene::default(), &cam, big, soft, all.without(Step::DeviceLod)).ran(Step::DeviceLod));
    // The ring needs a hole of 160 px: the default sphere at 256x160 spans about 105.
    assert!(!plan_of(&Scene::default(), &cam, (256, 160), shader, all).ran(Step::SkyRing));
    // The sky alone, at one sample.
    let sky = Scene { object: None, ..Scene::default() };
    let p = plan_of(&sky, &cam, big, shader, all);
    assert!(p.ran(Step::SkyAlone) && p.sky_samples == 1, "{p:?}");
    assert!(!plan_of(&sky, &cam, big, shader, all.without(Step::SkyAlone)).ran(Step::SkyAlone));
    // Another object: one pass, depth-tested, each culled.
    let mut two = Scene::default();
    let mut cube = SceneObject::new(Shape::Cube);
    cube.transform.translation = Vec3::new(2.5, 0.0, 0.0);
    two.props.push(Prop { object: cube, material: Default::default(), moves: false });
    let p = plan_of(&two, &cam, big, shader, all);
    assert_eq!(p.kind, FrameKind::Single);
    assert!(p.depth && p.ran(Step::Cull) && !p.ran(Step::NoDepth) && !p.ran(Step::SphereHull), "{p:?}");
    // No layers without multisampling, or a grown hull without a caller's pass.
    assert!(!plan_of(&Scene::default(), &cam, big, caps(1, None), all).ran(Step::Layers));
    let undirected = Caps { direct: false, ..shader };
    assert!(!plan_of(&Scene::default(), &cam, big, undirected, all).ran(Step::GrownHull));
    // A layer the pass resolves is the rectangle alone, rounded, with its own map.
    let positions = sphere();
    let scene = Scene::default();
    let input = PlanInput {
        scene: &scene,
        camera: &cam,
        size: big,
        env_size: 512,
        model: ModelInfo::default(),
        sphere: &positions,
    };
    let (p, g) = plan(&input, &caps(4, Some(Resolve::Pass)), all);
    let layer = p.layer.expect("layered");
    assert_eq!(layer.size, (layer.rect[2], layer.rect[3]));
    assert!(g.onto_layer.is_some() && layer.rect[2] % screen::LAYER_STEP == 0);
}

#[test]
fn a_sphere_filling_the_picture_or_behind_the_eye_is_one_pass() {
    let all = Steps::all();
    let shader = caps(4, Some(Resolve::Shader));
    let close = OrbitCamera { distance: 1.3, ..OrbitCamera::default() };
    assert_eq!(plan_of(&Scene::default(), &close, (320, 200), shader, all).kind, FrameKind::Single);
    // Wholly off the picture, in front of the eye: the sky alone, at one sample.
    let cam = OrbitCamera::default();
    let (forward, _) = cam.basis();
    let right = forward.cross(Vec3::Y).normalize();
    let mut aside = Scene::default();
    if let Some(o) = aside.object.as_mut() {
        o.transform.translation = cam.eye() + forward * 5.0 + right * 60.0;
    }
    let p = plan_of(&aside, &cam, (320, 200), shader, all);
    assert!(p.object.is_none() && p.kind == FrameKind::SkyOnly, "{p:?}");
    // Behind the eye its bounds are unbounded on screen: one pass, the object drawn.
    let mut behind = Scene::default();
    if let Some(o) = behind.object.as_mut() {
        o.transform.translation = cam.eye() - forward * 5.0;
    }
    let p = plan_of(&behind, &cam, (320, 200), shader, all);
    assert!(p.object.is_some() && p.kind == FrameKind::Single, "{p:?}");
    // Other objects but no main one: drawn, so not the sky alone.
    let mut props = Scene { object: None, ..Scene::default() };
    props.props.push(Prop {
        object: SceneObject::new(Shape::Cube),
        material: Default::default(),
        moves: false,
    });
    assert_eq!(plan_of(&props, &cam, (320, 200), shader, all).kind, FrameKind::Single);
}
