//! Several reflection probes in one scene, blended per pixel.
//!
//! [`crate::probe`] box-projects one cube map; a scene of rooms and corridors needs one
//! per room. Each [`ReflectionProbe`] has a capture point, a proxy box its lookups are
//! box-projected with (Lagarde and Zanuttini 2012), an *influence* box with a blend
//! distance per axis, measured inward from each face, and an importance.
//!
//! The rule, which both renderers follow (`blend_probes` in `shaders/probes.wgsl`, and
//! [`ProbeSet::weights`] here), is Unity URP's Forward+ one:
//!
//! 1. the probes are ordered once per scene: higher importance first, then the smaller
//!    influence volume (the more specific probe), then the order in the file;
//! 2. a probe's blend factor at point `p` is, per axis, the distance from `p` to the
//!    nearer face of its influence box over that axis's blend distance, clamped to
//!    [0, 1], and the smallest of the three (1 on an axis whose blend distance is 0, and
//!    0 outside the box);
//! 3. walking the ordered probes, each probe with a non-zero factor takes
//!    `min(factor, 1 − taken)` of the weight, and the walk stops after two such probes
//!    ([`MAX_BLENDED`]) or when nothing is left;
//! 4. what is left goes to the distant environment (box-projected by the scene's own
//!    [`crate::LocalProbe`] where that is on);
//! 5. envmap's own step, for probes searched by depth ([`Parallax::Depth`]): where one of
//!    the two probes did not see what the reflected ray meets (its search closed on the
//!    edge of something the ray passed behind, or the shaded point is hidden from its
//!    capture point: [`crate::probe::DepthHit::seen`]) and the other did, the one that saw
//!    it takes both weights ([`Blend::mixed`]): across a doorway each probe sees what the
//!    other cannot.
//!
//! URP's forward path picks two probes per object and blends them by their overlap with
//! the object's bounds; its Forward+ path, and this, weigh every pixel on its own, so a
//! large object that spans a doorway blends across it. A probe's lookup is box-projected
//! from the shaded point by its proxy box, or with [`Parallax::Depth`] searched against
//! the distances its bake keeps in alpha, and a rough surface reads the probe's own
//! prefiltered chain. Only reflections read probes: diffuse light and refracted paths
//! read the environment, as they do with one local probe.

use crate::params::ParamError;
use crate::probe::LocalProbe;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The most probes a scene holds: the GPU binds each probe's cube and chain, and the
/// WebGL2 floor is 16 textures a shader stage.
pub const MAX_PROBES: usize = 4;

/// The distances a probe searched by depth reads ([`ReflectionProbe::lookup_dir`]): its
/// cube's alpha as a cube of its own; `None` for a box-projected probe. An error where a
/// depth probe's cube keeps no distances (alpha 1 everywhere: not baked by `envmap
/// bake-probes`).
pub fn nearness_of(
    probe: &ReflectionProbe,
    cube: &crate::CubeMap,
) -> Result<Option<crate::CubeMap>, ParamError> {
    match probe.parallax {
        Parallax::Box => Ok(None),
        Parallax::Depth if cube.has_alpha() => Ok(Some(cube.alpha_cube())),
        Parallax::Depth => Err(depth_missing(cube.label())),
    }
}

/// The error for a probe searched by depth whose cube `label` keeps no distances.
pub fn depth_missing(label: &str) -> ParamError {
    ParamError::new(
        "parallax",
        "a cube baked by envmap bake-probes, whose alpha holds the distances, for parallax = \"depth\"",
        format!("{label}, whose alpha is 1 everywhere"),
    )
}

/// The most probes one pixel blends (URP's two).
pub const MAX_BLENDED: usize = 2;

/// One reflection probe of a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReflectionProbe {
    /// The capture point, inside the proxy box.
    pub position: Vec3,
    /// The proxy box lookups are box-projected with: lower and upper corners.
    pub proxy: [Vec3; 2],
    /// The box where the probe lights surfaces: lower and upper corners.
    pub influence: [Vec3; 2],
    /// Per axis, how far inside the influence box its weight rises from 0 to 1.
    pub blend: Vec3,
    /// Higher first; among equals, the smaller influence box first.
    pub importance: i32,
    /// Its baked cube map (a KTX2 file, or any environment `envmap` reads); without one
    /// the renderer must be given the cube another way (`envmap bake-probes` writes them).
    pub cube: Option<PathBuf>,
    /// How a lookup finds what a reflected ray meets: by the proxy box, or by the
    /// distances the bake keeps in the cube's alpha.
    pub parallax: Parallax,
}

/// How a probe's lookups correct for the parallax between the shaded point and the
/// capture point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Parallax {
    /// Box-projected by the proxy box (Lagarde and Zanuttini 2012): exact where the
    /// surroundings are that box.
    #[default]
    Box,
    /// Searched against the distances the bake stores in the cube's alpha (one over the
    /// distance from the capture point; [`crate::probe::depth_corrected`], the dynamic
    /// cube's search): a ray meets the walls, door frames and objects the capture point
    /// saw about where they are. What the capture point could not see stays wrong.
    Depth,
}

impl Parallax {
    /// Every kind, in the order the scene file's docs list them.
    pub const ALL: [Parallax; 2] = [Parallax::Box, Parallax::Depth];

    /// The scene file's (and the command line's) name for it.
    pub fn name(self) -> &'static str {
        match self {
            Parallax::Box => "box",
            Parallax::Depth => "depth",
        }
    }

    /// The kind [`Parallax::name`] calls `name`.
    pub fn from_name(name: &str) -> Option<Parallax> {
        Parallax::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl ReflectionProbe {
    /// A probe at `position` whose proxy and influence boxes are both `min..max`, blending
    /// over `blend` on every axis, of importance 0 and without a cube.
    pub fn in_box(position: Vec3, min: Vec3, max: Vec3, blend: f32) -> Self {
        ReflectionProbe {
            position,
            proxy: [min, max],
            influence: [min, max],
            blend: Vec3::splat(blend),
            importance: 0,
            cube: None,
            parallax: Parallax::Box,
        }
    }

    /// The proxy box as the one-probe lookup reads it.
    pub fn local(&self) -> LocalProbe {
        LocalProbe::new(self.position, self.proxy[0], self.proxy[1])
    }

    /// Where to read this probe's cube (in world space, unturned, relative to the
    /// capture point) for a reflection from `p` along unit `d`: box-projected, or with
    /// [`Parallax::Depth`] searched against `nearness` (the bake's alpha, one over the
    /// distance: [`crate::CubeMap::alpha_cube`]); a ray that meets nothing the probe saw
    /// reads along itself. `shaders/probes.wgsl`'s `probe_cube` is the twin.
    pub fn lookup_dir(&self, p: Vec3, d: Vec3, nearness: Option<&crate::CubeMap>) -> Vec3 {
        self.lookup(p, d, nearness).0
    }

    /// [`ReflectionProbe::lookup_dir`], and whether the probe saw what the ray meets
    /// ([`crate::probe::DepthHit::seen`]; always, box-projected or where the ray meets
    /// only the sky).
    pub fn lookup(&self, p: Vec3, d: Vec3, nearness: Option<&crate::CubeMap>) -> (Vec3, bool) {
        match (self.parallax, nearness) {
            (Parallax::Depth, Some(near)) => {
                match crate::probe::depth_search(p - self.position, d, |x| near.sample(x).x) {
                    Some(hit) => (hit.at, hit.seen),
                    None => (d, true),
                }
            }
            _ => (self.local().lookup_dir(p, d), true),
        }
    }

    /// The influence box's volume.
    pub fn volume(&self) -> f32 {
        (self.influence[1] - self.influence[0]).max(Vec3::ZERO).element_product()
    }

    /// Check the boxes (finite, lower below upper on every axis), the capture point
    /// (inside the proxy box) and the blend distances (finite, not negative, at most half
    /// the influence box on their axis). The error names the key: `position`, `proxy`,
    /// `influence` or `blend`.
    pub fn validate(&self) -> Result<(), ParamError> {
        let far = crate::geometry::MAX_COORD;
        let finite = |v: Vec3| v.is_finite() && v.abs().max_element() <= far;
        let check_box = |name: &'static str, [lo, hi]: [Vec3; 2]| {
            if !(finite(lo) && finite(hi)) {
                return Err(ParamError::new(name, "finite corners within ±1e5", format!("{lo} .. {hi}")));
            }
            if !lo.cmplt(hi).all() {
                return Err(ParamError::new(
                    name,
                    "a lower corner below the upper one on every axis (not empty, not inverted)",
                    format!("{lo} .. {hi}"),
                ));
            }
            Ok(())
        };
        check_box("proxy", self.proxy)?;
        check_box("influence", self.influence)?;
        if !finite(self.position) {
            return Err(ParamError::new("position", "finite coordinates within ±1e5", self.position));
        }
        let [lo, hi] = self.proxy;
        if !(self.position.cmpge(lo).all() && self.position.cmple(hi).all()) {
            return Err(ParamError::new(
                "position",
                "a capture point inside the proxy box",
                format!("{} (proxy {lo} .. {hi})", self.position),
            ));
        }
        let half = (self.influence[1] - self.influence[0]) * 0.5;
        if !self.blend.is_finite() || self.blend.min_element() < 0.0 || self.blend.cmpgt(half).any() {
            return Err(ParamError::new(
                "blend",
                "per axis, from 0 to half the influence box's size",
                format!("{} (half the box: {half})", self.blend),
            ));
        }
        Ok(())
    }

    /// The blend factor at `p`: per axis the distance to the nearer influence face over
    /// the blend distance, clamped to [0, 1], the smallest of the three; 0 outside.
    pub fn factor(&self, p: Vec3) -> f32 {
        let [lo, hi] = self.influence;
        let inside = (p - lo).min(hi - p);
        if inside.min_element() < 0.0 {
            return 0.0;
        }
        let per_axis = |d: f32, b: f32| if b > 0.0 { (d / b).min(1.0) } else { 1.0 };
        per_axis(inside.x, self.blend.x)
            .min(per_axis(inside.y, self.blend.y))
            .min(per_axis(inside.z, self.blend.z))
    }
}

/// The probes a point blends: up to [`MAX_BLENDED`] (index into the ordered set, weight),
/// the weights summing to at most 1, what is left going to the distant environment.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Blend {
    /// The probes that light the point, by their index in [`ProbeSet::ordered`].
    pub probes: [Option<(usize, f32)>; MAX_BLENDED],
}

impl Blend {
    /// The distant environment's share: 1 minus the probes' weights.
    pub fn sky(&self) -> f32 {
        1.0 - self.probes.iter().flatten().map(|(_, w)| w).sum::<f32>()
    }

    /// The probes' part of the reflection (the sky's is [`Blend::sky`]): each blended
    /// probe's lookup (`look(i)`: its radiance, and whether it saw what the ray meets)
    /// times its weight, except that where one of two did not see it and the other did,
    /// the one that did takes both weights (rule step 5). `blend_probes` in
    /// `shaders/probes.wgsl` is the twin.
    pub fn mixed(&self, mut look: impl FnMut(usize) -> (Vec3, bool)) -> Vec3 {
        let part = |p: Option<(usize, f32)>, look: &mut dyn FnMut(usize) -> (Vec3, bool)| {
            p.map(|(i, w)| {
                let (l, seen) = look(i);
                (l, w, seen)
            })
        };
        let a = part(self.probes[0], &mut look);
        let b = part(self.probes[1], &mut look);
        match (a, b) {
            (Some((la, wa, sa)), Some((lb, wb, sb))) if sa != sb => (if sa { la } else { lb }) * (wa + wb),
            _ => [a, b].into_iter().flatten().map(|(l, w, _)| l * w).sum(),
        }
    }
}

/// A scene's probes in the order the rule walks them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProbeSet {
    /// The probes, ordered (importance down, then influence volume up, then file order).
    pub ordered: Vec<ReflectionProbe>,
    /// For each ordered probe, its index in the scene's list.
    pub source: Vec<usize>,
}

impl ProbeSet {
    /// `probes` ordered by the rule.
    pub fn new(probes: &[ReflectionProbe]) -> Self {
        let mut source: Vec<usize> = (0..probes.len()).collect();
        // A stable sort keeps the file's order among equals.
        source.sort_by(|&a, &b| {
            let (pa, pb) = (&probes[a], &probes[b]);
            pb.importance.cmp(&pa.importance).then(pa.volume().total_cmp(&pb.volume()))
        });
        ProbeSet { ordered: source.iter().map(|&i| probes[i].clone()).collect(), source }
    }

    /// The rule's weights at `p`.
    pub fn weights(&self, p: Vec3) -> Blend {
        let mut blend = Blend::default();
        let mut taken = 0.0f32;
        let mut n = 0;
        for (i, probe) in self.ordered.iter().enumerate() {
            if n == MAX_BLENDED || taken >= 1.0 {
                break;
            }
            let f = probe.factor(p);
            if f > 0.0 {
                let w = f.min(1.0 - taken);
                blend.probes[n] = Some((i, w));
                taken += w;
                n += 1;
            }
        }
        blend
    }
}

/// For each probe of `variant` (a scene made from one with `probes`, such as
/// [`crate::trace::lookup_variants`]' "probe 2 alone"), the index in `probes` of the probe
/// it was made from: the same capture point, proxy box and cube, so that it reads the same
/// cube map (the influence may differ). `None` where one has no source.
pub fn sources(probes: &[ReflectionProbe], variant: &[ReflectionProbe]) -> Option<Vec<usize>> {
    variant
        .iter()
        .map(|v| {
            probes.iter().position(|p| p.position == v.position && p.proxy == v.proxy && p.cube == v.cube)
        })
        .collect()
}

/// Check a scene's probes: at most [`MAX_PROBES`], each valid, the error naming the
/// probe by its place in the file ("probe 2 proxy: ...").
pub fn validate_all(probes: &[ReflectionProbe]) -> Result<(), ParamError> {
    if probes.len() > MAX_PROBES {
        return Err(ParamError::new("probes", "at most 4 in a scene", probes.len()));
    }
    for (i, p) in probes.iter().enumerate() {
        p.validate().map_err(|e| e.within(&format!("probe {}", i + 1)))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room(x0: f32, x1: f32, blend: f32) -> ReflectionProbe {
        let (lo, hi) = (Vec3::new(x0, 0.0, -2.0), Vec3::new(x1, 3.0, 2.0));
        ReflectionProbe::in_box((lo + hi) * 0.5, lo, hi, blend)
    }

    #[test]
    fn the_factor_rises_linearly_over_the_blend_distance_on_the_nearest_axis() {
        let p = room(0.0, 4.0, 1.0);
        assert_eq!(p.factor(Vec3::new(2.0, 1.5, 0.0)), 1.0);
        // 0.25 inside the x = 0 face, well inside on y and z.
        assert!((p.factor(Vec3::new(0.25, 1.5, 0.0)) - 0.25).abs() < 1e-6);
        // The smallest axis wins: 0.5 from x = 4, 0.1 from y = 0.
        assert!((p.factor(Vec3::new(3.5, 0.1, 0.0)) - 0.1).abs() < 1e-6);
        assert_eq!(p.factor(Vec3::new(-0.01, 1.5, 0.0)), 0.0);
        assert_eq!(p.factor(Vec3::new(2.0, 3.5, 0.0)), 0.0);
        // No blend distance: a hard edge.
        let hard = room(0.0, 4.0, 0.0);
        assert_eq!(hard.factor(Vec3::new(0.001, 1.5, 0.0)), 1.0);
    }

    #[test]
    fn two_rooms_cross_fade_through_the_doorway_and_the_rest_goes_to_the_sky() {
        // Two rooms whose influence boxes overlap over x in [-0.5, 0.5], each blending
        // over 1 unit: left first (it is listed first; the volumes are equal).
        let set = ProbeSet::new(&[room(-4.5, 0.5, 1.0), room(-0.5, 4.5, 1.0)]);
        let at = |x: f32| set.weights(Vec3::new(x, 1.5, 0.0));
        // Deep in the left room: the left probe alone.
        assert_eq!(at(-2.0).probes, [Some((0, 1.0)), None]);
        // At x = 0: the left's factor 0.5, the right's 0.5, together the whole weight.
        let mid = at(0.0);
        let (l, r) = (mid.probes[0].unwrap(), mid.probes[1].unwrap());
        assert!((l.1 - 0.5).abs() < 1e-6 && (r.1 - 0.5).abs() < 1e-6 && r.0 == 1, "{mid:?}");
        assert!(mid.sky().abs() < 1e-6);
        // At x = -0.25: left 0.75, right 0.25; the sky nothing.
        let b = at(-0.25);
        assert!((b.probes[0].unwrap().1 - 0.75).abs() < 1e-6 && (b.probes[1].unwrap().1 - 0.25).abs() < 1e-6);
        // Past both: the sky alone.
        assert_eq!(at(9.0).probes, [None, None]);
        assert_eq!(at(9.0).sky(), 1.0);
        // Near the left room's outer wall its factor falls and the sky takes the rest.
        let edge = at(-4.25);
        assert!((edge.probes[0].unwrap().1 - 0.25).abs() < 1e-6 && (edge.sky() - 0.75).abs() < 1e-6);
    }

    #[test]
    fn a_probe_that_saw_what_the_ray_meets_takes_the_weight_of_one_that_did_not() {
        let blend = Blend { probes: [Some((0, 0.25)), Some((1, 0.5))] };
        let (red, green) = (Vec3::X, Vec3::Y);
        // Both saw it (or both did not): each by its weight, the sky the rest.
        assert_eq!(blend.mixed(|i| ([red, green][i], true)), 0.25 * red + 0.5 * green);
        assert_eq!(blend.mixed(|i| ([red, green][i], false)), 0.25 * red + 0.5 * green);
        // One did not: the other takes both weights, the sky's share unchanged.
        assert_eq!(blend.mixed(|i| ([red, green][i], i == 0)), 0.75 * red);
        assert_eq!(blend.mixed(|i| ([red, green][i], i == 1)), 0.75 * green);
        assert_eq!(blend.sky(), 0.25);
        // One probe alone keeps its weight whatever it saw.
        let one = Blend { probes: [Some((1, 0.5)), None] };
        assert_eq!(one.mixed(|_| (green, false)), 0.5 * green);
    }

    #[test]
    fn importance_then_the_smaller_box_orders_the_probes_and_only_two_blend() {
        let big = room(-10.0, 10.0, 0.0);
        let small = room(-1.0, 1.0, 0.0);
        let mut important = room(-10.0, 10.0, 0.0);
        important.importance = 1;
        let set = ProbeSet::new(&[big.clone(), small.clone(), important.clone()]);
        assert_eq!(set.source, vec![2, 1, 0]);
        // The important probe takes the whole weight where its factor is 1.
        assert_eq!(set.weights(Vec3::new(0.0, 1.5, 0.0)).probes, [Some((0, 1.0)), None]);
        // Without it, the small box wins over the big one inside it.
        let set = ProbeSet::new(&[big, small]);
        assert_eq!(set.source, vec![1, 0]);
        assert_eq!(set.weights(Vec3::new(0.0, 1.5, 0.0)).probes, [Some((0, 1.0)), None]);
        // Three soft probes over one point: two blend, the third gets nothing even with
        // weight left over.
        let soft = |x0: f32| room(x0, x0 + 8.0, 4.0);
        let set = ProbeSet::new(&[soft(-4.0), soft(-4.5), soft(-3.5)]);
        let b = set.weights(Vec3::new(-2.5, 1.5, 0.0));
        assert!(b.probes.iter().all(Option::is_some) && b.sky() > 0.0, "{b:?}");
    }

    #[test]
    fn bad_probes_are_named_by_key() {
        let ok = room(0.0, 4.0, 0.5);
        assert!(ok.validate().is_ok());
        let name = |p: ReflectionProbe| p.validate().unwrap_err().name.to_string();
        let mut p = ok.clone();
        p.proxy = [Vec3::splat(1.0), Vec3::new(1.0, 2.0, 2.0)];
        assert_eq!(name(p), "proxy");
        let mut p = ok.clone();
        p.influence = [Vec3::splat(2.0), Vec3::ZERO];
        assert_eq!(name(p), "influence");
        let mut p = ok.clone();
        p.position = Vec3::new(9.0, 1.0, 0.0);
        assert_eq!(name(p), "position");
        let mut p = ok.clone();
        p.blend = Vec3::new(0.5, f32::NAN, 0.5);
        assert_eq!(name(p), "blend");
        let mut p = ok.clone();
        p.blend = Vec3::splat(3.0);
        assert_eq!(name(p), "blend");
        let e = validate_all(&[ok.clone(), { ok.clone() }.with_position(Vec3::splat(-1.0))]).unwrap_err();
        assert_eq!(e.name, "probe 2: position");
        assert!(validate_all(&vec![ok; MAX_PROBES + 1]).unwrap_err().name == "probes");
    }

    #[test]
    fn a_variants_probes_are_traced_to_the_ones_they_came_from() {
        // Two probes without cubes (baked in memory): told apart by where they capture.
        let (a, b) = (room(-4.0, 0.0, 0.5), room(0.0, 4.0, 0.5));
        let alone = ReflectionProbe { influence: [Vec3::splat(-9.0), Vec3::splat(9.0)], ..b.clone() };
        assert_eq!(sources(&[a.clone(), b.clone()], &[alone]), Some(vec![1]));
        assert_eq!(sources(&[a.clone(), b.clone()], &[b.clone(), a.clone()]), Some(vec![1, 0]));
        assert_eq!(sources(&[a], &[b]), None);
    }

    impl ReflectionProbe {
        fn with_position(mut self, p: Vec3) -> Self {
            self.position = p;
            self
        }
    }
}
