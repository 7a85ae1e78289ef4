//! Where a scene's reflection probes should go, chosen by measured error
//! (`envmap probes suggest`).
//!
//! 1. **Where reflections are seen.** The camera's view at a coarse size: every pixel whose
//!    ray meets a reflective object gives a sample, its point and its mirror direction.
//!    Each sample's truth is the tracer's radiance along that direction (every object,
//!    reflections among them traced).
//! 2. **Candidates.** Capture points on a grid over the static geometry's bounds, each
//!    with the proxy box fitted to what it sees: the nearest static surface along ±x, ±y
//!    and ±z. Its influence box is the proxy grown by half a blend distance a side, which
//!    is a quarter of the box on that axis, at most 1. Each candidate's cube is traced
//!    small from its point ([`super::capture::capture_probe`]).
//! 3. **Greedy choice.** From no probes (the distant environment alone), add the candidate
//!    whose addition lowers the samples' mean error most, by the renderers' own blend
//!    ([`crate::probes::ProbeSet`], [`crate::probes::Blend::mixed`]) and lookups (searched
//!    by depth, or box-projected: [`SuggestSettings::parallax`]), until there are `count`. The mean
//!    error after each addition is the table: what each extra probe buys.
//!
//! The error is the mean absolute difference of 8-bit sRGB codes (tone-mapped as the
//! scene is), a sample's own, not ꟻLIP's, which judges a picture; `envmap compare` of the
//! baked result gives that. Mirror directions only: a rough surface's lobe is judged by
//! its centre.

use super::{Objects, Surroundings, Tracer};
use crate::camera::{OrbitCamera, RayGen};
use crate::color::linear_to_srgb8;
use crate::cubemap::CubeMap;
use crate::material::ParamError;
use crate::model::Model;
use crate::probes::{MAX_PROBES, Parallax, ProbeSet, ReflectionProbe};
use crate::scene::Scene;
use crate::tonemap::expose_and_map;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How a suggestion is searched.
#[derive(Clone, Copy, Debug)]
pub struct SuggestSettings {
    /// How many probes to place (1 to [`MAX_PROBES`]).
    pub count: usize,
    /// The view the samples come from: its size in pixels.
    pub view: (u32, u32),
    /// Candidate capture points a side of the grid (horizontally; two heights).
    pub grid: u32,
    /// Face size of each candidate's traced cube.
    pub face: u32,
    /// How the chosen probes' lookups correct for parallax, and so how candidates are
    /// judged: box-projected, or searched by the distances each bake keeps.
    pub parallax: Parallax,
}

impl Default for SuggestSettings {
    fn default() -> Self {
        SuggestSettings { count: 2, view: (160, 90), grid: 6, face: 24, parallax: Parallax::Depth }
    }
}

/// What [`suggest`] found.
#[derive(Clone, Debug)]
pub struct Suggestion {
    /// The probes chosen, in the order they were added (no cube: bake them).
    pub probes: Vec<ReflectionProbe>,
    /// The samples' mean error with the first `i` probes (`errors[0]`: none).
    pub errors: Vec<f32>,
    /// How many samples the error is over.
    pub samples: usize,
    /// How many candidates were weighed.
    pub candidates: usize,
}

/// One sample: a point on a reflective object, its mirror direction, and the truth.
struct Sample {
    at: Vec3,
    dir: Vec3,
    truth: [u8; 3],
}

/// Choose `settings.count` probes for `scene` seen from `camera` (see the module docs).
/// `done` counts the candidates traced and weighed, of [`candidate_count`] + count ×
/// candidates.
pub fn suggest(
    scene: &Scene,
    (world, model): (Surroundings<'_>, Option<&Model>),
    env: &CubeMap,
    camera: &OrbitCamera,
    settings: &SuggestSettings,
    done: Option<&AtomicUsize>,
) -> Result<Suggestion, ParamError> {
    if !(1..=MAX_PROBES).contains(&settings.count) {
        return Err(ParamError::new("count", "1 to 4 probes", settings.count));
    }
    if !(1..=16).contains(&settings.grid) {
        return Err(ParamError::new("grid", "1 to 16 points a side", settings.grid));
    }
    let truth_scene = Scene { probes: Vec::new(), ..scene.clone() };
    super::check_scene_with(&truth_scene, world, model)?;
    camera.validate()?;
    let tracer = Tracer { scene: &truth_scene, objects: Objects::of(&truth_scene, model), world };
    let samples = view_samples(&tracer, camera, settings.view);
    if samples.is_empty() {
        return Err(ParamError::new("view", "a view that shows a reflective object", "none"));
    }
    // The static geometry, for the candidates' boxes.
    let still =
        Scene { props: scene.props.iter().filter(|p| !p.moves).copied().collect(), ..truth_scene.clone() };
    let statics = Objects::of(&still, model);
    let (mut lo, mut hi) = bounds(&still, model);
    if world == Surroundings::Room {
        let room = crate::probe::LocalProbe::room();
        (lo, hi) = (lo.min(room.min), hi.max(room.max));
    }
    // Each candidate with its traced cube and, searched by depth, the distances it keeps.
    let candidates: Vec<(ReflectionProbe, CubeMap, Option<CubeMap>)> = grid_points(lo, hi, settings.grid)
        .into_par_iter()
        .filter_map(|p| {
            let probe =
                ReflectionProbe { parallax: settings.parallax, ..fitted(&statics, world, p, (lo, hi))? };
            let cube =
                super::capture::capture_probe(scene, (world, model), p, (settings.face, 1), None).ok()?;
            let near = crate::probes::nearness_of(&probe, &cube).ok()?;
            if let Some(n) = done {
                n.fetch_add(1, Ordering::Relaxed);
            }
            Some((probe, cube, near))
        })
        .collect();
    let error_of = |chosen: &[usize]| -> f32 {
        let probes: Vec<ReflectionProbe> = chosen.iter().map(|&i| candidates[i].0.clone()).collect();
        let set = ProbeSet::new(&probes);
        let total: u64 = samples
            .par_iter()
            .map(|s| {
                let w = set.weights(s.at);
                let c = env.sample(scene.env_dir(s.dir)) * w.sky()
                    + w.mixed(|k| {
                        let (_, cube, near) = &candidates[chosen[set.source[k]]];
                        let (d, seen) = set.ordered[k].lookup(s.at, s.dir, near.as_ref());
                        (cube.sample(d), seen)
                    });
                let got = linear_to_srgb8(expose_and_map(c, scene.exposure, scene.tonemap));
                (0..3).map(|i| got[i].abs_diff(s.truth[i]) as u64).sum::<u64>()
            })
            .sum();
        total as f32 / (3 * samples.len()) as f32
    };
    let mut chosen: Vec<usize> = Vec::new();
    let mut errors = vec![error_of(&[])];
    for _ in 0..settings.count.min(candidates.len()) {
        let best = (0..candidates.len())
            .filter(|i| !chosen.contains(i))
            .map(|i| {
                let mut with = chosen.clone();
                with.push(i);
                if let Some(n) = done {
                    n.fetch_add(1, Ordering::Relaxed);
                }
                (i, error_of(&with))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let Some((i, e)) = best else { break };
        chosen.push(i);
        errors.push(e);
    }
    Ok(Suggestion {
        probes: chosen.iter().map(|&i| candidates[i].0.clone()).collect(),
        errors,
        samples: samples.len(),
        candidates: candidates.len(),
    })
}

/// How many candidate points a grid of `grid` a side has.
pub fn candidate_count(grid: u32) -> usize {
    (grid * grid * 2) as usize
}

/// The samples of the camera's view at `size`: pixels whose ray first meets a reflective
/// object, with the tracer's radiance along its mirror direction.
fn view_samples(tracer: &Tracer<'_>, camera: &OrbitCamera, (w, h): (u32, u32)) -> Vec<Sample> {
    let rays = RayGen::new(camera, w, h);
    let scene = tracer.scene;
    (0..w * h)
        .into_par_iter()
        .filter_map(|i| {
            let pos = Vec2::new((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
            let d = rays.dir(rays.ndc(pos));
            let (near, far) = rays.clip_range(d);
            let (k, t, n, _) = tracer.objects.nearest(rays.eye, d, near, far)?;
            if !tracer.objects.list[k].1.env_mapping {
                return None;
            }
            let n = if n.dot(d) > 0.0 { -n } else { n };
            let at = rays.eye + t * d;
            let dir = d - 2.0 * d.dot(n) * n;
            let seed = Vec2::new(pos.x * 0.013, pos.y * 0.017).fract_gl();
            let c = tracer.radiance(at + n * 1e-4, dir, 1, seed);
            Some(Sample { at, dir, truth: linear_to_srgb8(expose_and_map(c, scene.exposure, scene.tonemap)) })
        })
        .collect()
}

/// The bounds of the scene's static objects: the model's box, the built-in shapes' boxes.
fn bounds(scene: &Scene, model: Option<&Model>) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    let mut take = |a: Vec3, b: Vec3, m: glam::Mat4| {
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { a.x } else { b.x },
                if i & 2 == 0 { a.y } else { b.y },
                if i & 4 == 0 { a.z } else { b.z },
            );
            let p = m.transform_point3(c);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    };
    for (o, _) in scene.objects() {
        match (o.shape, model) {
            (crate::Shape::Model, Some(m)) => take(m.bounds.0, m.bounds.1, o.transform.matrix()),
            (crate::Shape::Model, None) => {}
            _ => take(Vec3::splat(-1.0), Vec3::splat(1.0), o.transform.matrix()),
        }
    }
    if !lo.is_finite() {
        return (Vec3::splat(-5.0), Vec3::splat(5.0));
    }
    (lo, hi)
}

/// Candidate points: `n × n` over the bounds' floor plan, at a third and two thirds of
/// its height, each inset from the walls by half a cell.
fn grid_points(lo: Vec3, hi: Vec3, n: u32) -> Vec<Vec3> {
    let mut v = Vec::new();
    let at = |a: f32, b: f32, i: u32, n: u32| a + (b - a) * (i as f32 + 0.5) / n as f32;
    for iy in [1.0 / 3.0, 2.0 / 3.0] {
        for ix in 0..n {
            for iz in 0..n {
                v.push(Vec3::new(at(lo.x, hi.x, ix, n), lo.y + (hi.y - lo.y) * iy, at(lo.z, hi.z, iz, n)));
            }
        }
    }
    v
}

/// The probe at `p` with its proxy box where the static geometry (and a traced room's
/// walls) is, along each axis (the bounds where nothing is met), and its influence box half a blend distance past it.
fn fitted(
    statics: &Objects<'_>,
    world: Surroundings<'_>,
    p: Vec3,
    (lo, hi): (Vec3, Vec3),
) -> Option<ReflectionProbe> {
    let walls = |d: Vec3| match world {
        Surroundings::Room => crate::probe::LocalProbe::room().exit(p, d),
        Surroundings::Distant { .. } => None,
    };
    let reach = |d: Vec3, limit: f32| {
        let t = statics.nearest(p, d, 1e-3, f32::INFINITY).map_or(limit, |h| h.1.min(limit));
        walls(d).map_or(t, |w| w.min(t))
    };
    let min = Vec3::new(
        p.x - reach(Vec3::NEG_X, p.x - lo.x),
        p.y - reach(Vec3::NEG_Y, p.y - lo.y),
        p.z - reach(Vec3::NEG_Z, p.z - lo.z),
    );
    let max = Vec3::new(
        p.x + reach(Vec3::X, hi.x - p.x),
        p.y + reach(Vec3::Y, hi.y - p.y),
        p.z + reach(Vec3::Z, hi.z - p.z),
    );
    if !(min + 0.05).cmplt(max).all() {
        return None;
    }
    let blend = ((max - min) * 0.25).min(Vec3::ONE);
    let probe = ReflectionProbe {
        influence: [min - blend * 0.5, max + blend * 0.5],
        blend,
        ..ReflectionProbe::in_box(p, min, max, 0.0)
    };
    probe.validate().ok().map(|_| probe)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mirror_in_the_room_is_best_lit_by_a_probe_fitted_to_the_room() {
        // builtin:room traced as geometry: the fitted box of any point inside is the room,
        // so one probe takes the error far below the distant sky's.
        let mut scene = Scene::default();
        scene.material.f0 = crate::F0::METAL;
        let env = crate::builtin::room(32);
        let settings =
            SuggestSettings { count: 1, view: (48, 27), grid: 2, face: 16, parallax: Parallax::Box };
        let s = suggest(&scene, (Surroundings::Room, None), &env, &OrbitCamera::default(), &settings, None)
            .unwrap();
        assert_eq!(s.probes.len(), 1);
        assert!(s.samples > 50, "{} samples", s.samples);
        assert!(s.errors[1] < 0.5 * s.errors[0], "{:?}", s.errors);
        let room = crate::builtin::ROOM;
        let p = &s.probes[0];
        assert!((p.proxy[0] - room.min).abs().max_element() < 0.05, "{:?}", p.proxy);
        assert!((p.proxy[1] - room.max).abs().max_element() < 0.05, "{:?}", p.proxy);
        let bad = SuggestSettings { count: 5, ..settings };
        let e = suggest(&scene, (Surroundings::Room, None), &env, &OrbitCamera::default(), &bad, None)
            .unwrap_err();
        assert!(e.to_string().contains("count"), "{e}");
    }
}
