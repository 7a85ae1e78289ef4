//! What a comparison with the traced truth sets beside it: the ways environment mapping
//! can read a scene, and the pixels the error is measured over.

use super::Objects;
use crate::camera::{OrbitCamera, RayGen};
use crate::material::Material;
use crate::model::Model;
use crate::probe::LocalProbe;
use crate::scene::{DynamicMethod, Scene};
use glam::{Vec2, Vec3};

use super::Surroundings;

/// The ways environment mapping can read `scene`'s surroundings, named, for setting beside
/// the traced truth: distant; box-projected from the scene's probe (turned on, its position
/// and box as they are) where the surroundings are the room; and, where there are other
/// objects, the main object's dynamic cube map (the sky read as the room's probe reads it)
/// and the objects' reflections traced exactly among them.
pub fn lookup_variants(scene: &Scene, world: Surroundings<'_>) -> Vec<(&'static str, Scene)> {
    let local = LocalProbe { local: true, ..scene.probe };
    let off = crate::scene::DynamicReflections { on: false, ..scene.dynamic };
    let room = world == Surroundings::Room;
    if !scene.probes.is_empty() {
        return probe_variants(scene);
    }
    let mut v = vec![(
        "distant",
        Scene { probe: LocalProbe { local: false, ..local }, dynamic: off, ..scene.clone() },
    )];
    if room {
        v.push(("box-projected", Scene { probe: local, dynamic: off, ..scene.clone() }));
    }
    if scene.object.is_some() && !scene.props.is_empty() {
        let probe = LocalProbe { local: room, ..scene.probe };
        let cube =
            crate::scene::DynamicReflections { on: true, method: DynamicMethod::Cube, ..scene.dynamic };
        v.push(("dynamic", Scene { probe, dynamic: cube, ..scene.clone() }));
        let exact =
            crate::scene::DynamicReflections { on: true, method: DynamicMethod::Exact, ..scene.dynamic };
        v.push(("exact", Scene { probe, dynamic: exact, ..scene.clone() }));
    }
    v
}

/// The pixels of a `width × height` picture that lie wholly on the main object: their
/// centre's primary ray and their eight neighbours' meet it first (before any other
/// object). (A silhouette pixel mixes in the
/// background by each renderer's own sample pattern, which is not what a comparison of
/// lookups measures.) Row-major from the top; all false without an object.
pub fn object_pixels(scene: &Scene, camera: &OrbitCamera, width: u32, height: u32) -> Vec<bool> {
    object_pixels_with(scene, camera, width, height, None)
}

/// [`object_pixels`] with the glTF model the main object may be.
pub fn object_pixels_with(
    scene: &Scene,
    camera: &OrbitCamera,
    width: u32,
    height: u32,
    model: Option<&Model>,
) -> Vec<bool> {
    let main = scene.object.is_some();
    pixels_on(scene, camera, (width, height), model, &|k, _| main && k == 0)
}

/// The pixels of a `width × height` picture that lie wholly on objects that reflect the
/// environment (whose material maps it), as [`object_pixels`] finds them: what a scene
/// whose main object is not reflective (a room's walls) is measured over.
pub fn reflective_pixels_with(
    scene: &Scene,
    camera: &OrbitCamera,
    width: u32,
    height: u32,
    model: Option<&Model>,
) -> Vec<bool> {
    pixels_on(scene, camera, (width, height), model, &|_, m| m.env_mapping)
}

/// The pixels whose centre's primary ray and their eight neighbours' first meet an object
/// that `which` (given its index in the scene's list and its material) picks.
fn pixels_on(
    scene: &Scene,
    camera: &OrbitCamera,
    (width, height): (u32, u32),
    model: Option<&Model>,
    which: &dyn Fn(usize, &Material) -> bool,
) -> Vec<bool> {
    let rays = RayGen::new(camera, width.max(1), height.max(1));
    let (w, h) = (width as i64, height as i64);
    let objects = Objects::of(scene, model);
    // Without the model loaded, the list starts at the first prop.
    let first = if scene.object.is_some() && objects.list.len() > scene.props.len() { 0 } else { 1 };
    let on: Vec<bool> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let d = rays.dir(rays.ndc(Vec2::new(x as f32 + 0.5, y as f32 + 0.5)));
            let (near, far) = rays.clip_range(d);
            objects.nearest(rays.eye, d, near, far).is_some_and(|h| which(h.0 + first, objects.list[h.0].1))
        })
        .collect();
    let at = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && on[(y * w + x) as usize];
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| (-1..=1).all(|dy| (-1..=1).all(|dx| at(x + dx, y + dy))))
        .collect()
}

/// With reflection probes: the distant environment alone, the probes blended, and each
/// probe alone lighting everything (its influence box made boundless).
fn probe_variants(scene: &Scene) -> Vec<(&'static str, Scene)> {
    const ALONE: [&str; crate::probes::MAX_PROBES] =
        ["probe 1 alone", "probe 2 alone", "probe 3 alone", "probe 4 alone"];
    let far = crate::geometry::MAX_COORD;
    let mut v = vec![("distant", Scene { probes: Vec::new(), ..scene.clone() }), ("probes", scene.clone())];
    for (i, p) in scene.probes.iter().enumerate() {
        let all = crate::ReflectionProbe {
            influence: [Vec3::splat(-far), Vec3::splat(far)],
            blend: Vec3::ZERO,
            ..p.clone()
        };
        v.push((ALONE[i], Scene { probes: vec![all], ..scene.clone() }));
    }
    v
}
