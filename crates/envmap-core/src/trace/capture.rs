//! A reflection probe's cube map, ray traced: the slow reference bake
//! (`envmap bake-probes --backend cpu`).
//!
//! Each texel averages `k × k` rays from the capture point through its area, each the
//! tracer's radiance along it: what the scene's static objects and surroundings send
//! there, reflections traced. Objects that move ([`crate::Prop::moves`]) are left out, as
//! engines bake probes of static geometry only. Linear HDR, no exposure or tone mapping:
//! what the renderers read as radiance. Alpha holds one over the distance to what each
//! ray meets (0 for the sky), averaged as the colour is: what a probe with
//! `parallax = "depth"` searches ([`crate::probe::depth_corrected`]), as the GPU's
//! capture writes it.

use super::{Objects, Surroundings, Tracer};
use crate::cubemap::CubeMap;
use crate::material::ParamError;
use crate::model::Model;
use crate::probe::LocalProbe;
use crate::scene::Scene;
use glam::{Vec2, Vec3};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The largest face a traced probe has (a bake of 512² × 6 at 2 × 2 is 6 M rays).
pub const MAX_PROBE_FACE: u32 = 1024;

/// Check that a probe can be captured at `at`: finite, within ±[`crate::geometry::MAX_COORD`]
/// (both bakes, the tracer's and the GPU's).
pub fn check_capture_point(at: Vec3) -> Result<(), ParamError> {
    if !at.is_finite() || at.abs().max_element() > crate::geometry::MAX_COORD {
        return Err(ParamError::new("capture point", "finite coordinates within ±1e5", at));
    }
    Ok(())
}

/// Trace the cube map seen from `at` in `scene` (the main object, which may be `model`,
/// and the props that do not move) and `world`, with faces of `size²` texels and
/// `k × k` rays a texel. `done` counts the rays traced, of `6·size²·k²`.
pub fn capture_probe(
    scene: &Scene,
    (world, model): (Surroundings<'_>, Option<&Model>),
    at: Vec3,
    (size, k): (u32, u32),
    done: Option<&AtomicUsize>,
) -> Result<CubeMap, ParamError> {
    if !(1..=MAX_PROBE_FACE).contains(&size) {
        return Err(ParamError::new("probe face size", "1 to 1024 texels", size));
    }
    crate::cpu::check_samples_a_side(k)?;
    check_capture_point(at)?;
    let still = scene.still();
    super::check_scene_with(&still, world, model)?;
    let tracer = Tracer { scene: &still, objects: Objects::of(&still, model), world };
    let label = format!("probe at {at}");
    Ok(CubeMap::from_fn_rgba_supersampled(size, k, label, |d| {
        // Each ray's glossy sample set turns by its direction, so that neighbours differ.
        let seed = Vec2::new(d.x * 97.31 + d.y * 13.17, d.z * 59.93 - d.x * 7.7).fract_gl();
        let hit = tracer.objects.nearest(at, d, 1e-4, f32::INFINITY).map(|h| h.1);
        let c =
            if still.skybox || hit.is_some() { tracer.radiance(at, d, 0, seed) } else { still.background };
        // What the ray meets first: an object, builtin:room's walls, or the sky (0).
        let room = || matches!(world, Surroundings::Room).then(|| LocalProbe::room().exit(at, d)).flatten();
        let nearness = hit.or_else(room).map_or(0.0, |t| 1.0 / t.max(1e-6));
        if let Some(n) = done {
            n.fetch_add(1, Ordering::Relaxed);
        }
        c.extend(nearness)
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_empty_room_traced_from_its_capture_point_is_the_rooms_own_cube_map() {
        // builtin:room is the room's radiance seen from its capture point: a traced bake
        // there, of a scene with nothing in it, must be the same picture.
        let scene = Scene { object: None, ..Scene::default() };
        let at = crate::builtin::ROOM.capture;
        let done = AtomicUsize::new(0);
        let traced = capture_probe(&scene, (Surroundings::Room, None), at, (32, 3), Some(&done)).unwrap();
        assert_eq!(done.load(Ordering::Relaxed), 6 * 32 * 32 * 9);
        let room = crate::builtin::room(32);
        let (mut sum, mut n) = (0.0, 0);
        for face in crate::Face::ALL {
            for y in 0..32 {
                for x in 0..32 {
                    sum += (traced.texel(face, x, y) - room.texel(face, x, y)).abs().max_element();
                    n += 1;
                }
            }
        }
        // The room's map is 8-bit sRGB: its quantisation alone is ~0.002 linear.
        assert!(sum / (n as f32) < 0.01, "mean texel difference {}", sum / n as f32);
        // Away from the capture point the picture changes (parallax): the bake is of `at`.
        let off =
            capture_probe(&scene, (Surroundings::Room, None), at + Vec3::X * 2.0, (32, 1), None).unwrap();
        let d = Vec3::new(1.0, 0.1, 0.2);
        let (a, b) = (traced.sample(d), off.sample(d));
        assert!((a - b).abs().max_element() > 0.01, "{a} {b}");
    }

    #[test]
    fn moving_objects_are_left_out_and_bad_sizes_refused() {
        let mut scene = Scene::default();
        scene.material.f0 = crate::F0::METAL;
        let mut ball = crate::SceneObject::new(crate::Shape::Sphere);
        ball.transform.translation = Vec3::new(2.0, 0.0, 0.0);
        scene.props.push(crate::Prop { object: ball, material: scene.material, moves: true });
        let at = Vec3::new(0.0, 2.0, 0.0);
        let still = capture_probe(&scene, (Surroundings::Room, None), at, (16, 1), None).unwrap();
        let mut fixed = scene.clone();
        fixed.props[0].moves = false;
        let with = capture_probe(&fixed, (Surroundings::Room, None), at, (16, 1), None).unwrap();
        assert_ne!(still, with, "a static prop shows in the bake, a moving one does not");
        let e = capture_probe(&scene, (Surroundings::Room, None), at, (0, 1), None).unwrap_err();
        assert!(e.to_string().contains("face size"), "{e}");
        let e = capture_probe(&scene, (Surroundings::Room, None), Vec3::NAN, (8, 1), None).unwrap_err();
        assert!(e.to_string().contains("capture point"), "{e}");
    }

    #[test]
    fn a_bake_keeps_the_distances_a_depth_probe_meets_a_box_with() {
        use crate::probes::{Parallax, ReflectionProbe};
        // A cube in builtin:room, between the capture point and the far wall.
        let mut scene = Scene::default();
        let mut block = crate::SceneObject::new(crate::Shape::Cube);
        block.transform.translation = Vec3::new(2.0, 0.5, 0.0);
        block.transform.scale = Vec3::splat(0.6);
        scene.object = Some(block);
        let at = crate::builtin::ROOM.capture;
        let baked = capture_probe(&scene, (Surroundings::Room, None), at, (64, 1), None).unwrap();
        // Alpha is one over the distance: to the cube's near face along +x, to the room's
        // wall straight up.
        let tracer = Objects::of(&scene, None);
        let to_cube = (Vec3::new(2.0, 0.5, 0.0) - at).normalize();
        let t = tracer.nearest(at, to_cube, 1e-4, f32::INFINITY).unwrap().1;
        let near = baked.alpha_cube();
        assert!((near.sample(to_cube).x * t - 1.0).abs() < 0.02, "{} against 1/{t}", near.sample(to_cube).x);
        let up = LocalProbe::room().exit(at, Vec3::Y).unwrap();
        assert!(
            (near.sample(Vec3::Y).x * up - 1.0).abs() < 0.02,
            "{} against 1/{up}",
            near.sample(Vec3::Y).x
        );
        // From a point away from the capture point, rays that meet the cube: the depth
        // probe reads where each meets it; the box-projected one reads the wall behind.
        let room = crate::builtin::ROOM;
        let mut probe = ReflectionProbe::in_box(at, room.min, room.max, 0.0);
        let p = Vec3::new(0.5, 0.2, 1.5);
        let (mut depth_err, mut box_err, mut n) = (0.0, 0.0, 0);
        for (dy, dz) in [(0.0, 0.0), (0.15, 0.1), (-0.1, -0.15), (0.2, -0.2)] {
            let d = (Vec3::new(2.0, 0.5 + dy, dz) - p).normalize();
            let Some(hit) = tracer.nearest(p, d, 1e-4, f32::INFINITY) else { continue };
            let truth = (p + hit.1 * d - at).normalize();
            probe.parallax = Parallax::Depth;
            depth_err += probe.lookup_dir(p, d, Some(&near)).normalize().angle_between(truth);
            probe.parallax = Parallax::Box;
            box_err += probe.lookup_dir(p, d, Some(&near)).normalize().angle_between(truth);
            n += 1;
        }
        assert_eq!(n, 4, "every ray meets the cube");
        let (depth_err, box_err) = (depth_err / n as f32, box_err / n as f32);
        assert!(depth_err < 0.02, "depth-searched lookups {depth_err} rad from the hits");
        assert!(box_err > 10.0 * depth_err, "box-projected {box_err} rad, depth {depth_err}");
        // A ray that passes beside the cube to the far wall, where the capture point sees
        // the cube in front of it: the search closes on the cube's edge and says it did
        // not see what the ray meets.
        let centre = Vec3::new(2.0, 0.5, 0.0);
        let q = at + (centre - at) * ((4.5 - at.x) / (centre.x - at.x));
        let d = (q - p).normalize();
        assert!(tracer.nearest(p, d, 1e-4, f32::INFINITY).is_none(), "the ray misses the cube");
        probe.parallax = Parallax::Depth;
        assert!(!probe.lookup(p, d, Some(&near)).1, "hidden from the capture point");
        // The cube's face towards the capture point, seen; its face towards +z, which the
        // capture point (between its z faces) cannot see, not.
        let to_face = (Vec3::new(1.4, 0.5, 0.2) - p).normalize();
        assert!(probe.lookup(p, to_face, Some(&near)).1, "the face the capture point sees");
        let to_side = (Vec3::new(2.3, 0.5, 0.6) - p).normalize();
        assert!(!probe.lookup(p, to_side, Some(&near)).1, "the face it does not see");
        // A cube whose alpha is all 1 keeps no distances: a depth probe refuses it by key.
        let e = crate::probes::nearness_of(&probe, &crate::builtin::room(8)).unwrap_err();
        assert!(e.to_string().contains("parallax"), "{e}");
        assert!(crate::probes::nearness_of(&probe, &baked).unwrap().is_some());
    }
}
