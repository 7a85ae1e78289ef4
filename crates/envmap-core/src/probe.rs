//! Local reflection probes: parallax-corrected ("box-projected") cube-map lookups.
//!
//! A distant environment map assumes that what it shows is infinitely far away, so a
//! reflection depends on the reflected direction alone. A cube map captured inside a
//! room breaks that: a mirror away from the capture point should see the wall where its
//! reflection ray actually meets it. A [`LocalProbe`] records where the cube map was
//! captured and an axis-aligned proxy box for the surroundings; a lookup from point `p`
//! along `d` intersects the ray with the box and reads the cube map in the direction
//! from the capture point to that hit (Lagarde and Zanuttini, "Local image-based
//! lighting with parallax-corrected cubemaps", SIGGRAPH 2012). Where the proxy box is the
//! room's real shape, as for `builtin:room` ([`crate::builtin::ROOM`]), the lookup is
//! exact up to the cube map's resolution.
//!
//! Both renderers call the same maths: [`LocalProbe::lookup_dir`] here,
//! `probe_dir` in `shaders/cube.wgsl`.

use crate::params::ParamError;
use glam::{Vec3, Vec4, Vec4Swizzles};
use serde::{Deserialize, Serialize};

/// Where a cube map was captured and the box that stands in for its surroundings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LocalProbe {
    /// Look up box-projected (true) or as a distant environment (false).
    pub local: bool,
    /// The capture point, inside the box.
    pub position: Vec3,
    /// The proxy box's lower corner.
    pub min: Vec3,
    /// The proxy box's upper corner.
    pub max: Vec3,
}

impl Default for LocalProbe {
    /// Off, with the built-in room's box and capture point, so that turning it on with
    /// `builtin:room` needs nothing more.
    fn default() -> Self {
        let room = crate::builtin::ROOM;
        LocalProbe { local: false, position: room.capture, min: room.min, max: room.max }
    }
}

impl LocalProbe {
    /// A local probe captured at `position` in the box `min..max`.
    pub fn new(position: Vec3, min: Vec3, max: Vec3) -> Self {
        LocalProbe { local: true, position, min, max }
    }

    /// The built-in room's probe, on.
    pub fn room() -> Self {
        LocalProbe { local: true, ..LocalProbe::default() }
    }

    /// Check that every coordinate is finite and within `geometry::MAX_COORD`, the box has
    /// volume and the capture point
    /// lies inside it (a cube map captured outside its box cannot be re-projected).
    pub fn validate(&self) -> Result<(), ParamError> {
        let all = [self.position, self.min, self.max];
        let far = crate::geometry::MAX_COORD;
        if all.iter().any(|v| !v.is_finite() || v.abs().max_element() > far) {
            return Err(ParamError::new(
                "probe",
                "finite coordinates within ±1e5",
                format!("position {} box {}..{}", self.position, self.min, self.max),
            ));
        }
        if !self.min.cmplt(self.max).all() {
            return Err(ParamError::new(
                "probe box",
                "a lower corner below the upper one on every axis",
                format!("{} .. {}", self.min, self.max),
            ));
        }
        if !(self.position.cmpge(self.min).all() && self.position.cmple(self.max).all()) {
            return Err(ParamError::new(
                "probe position",
                "a point inside the probe box",
                format!("{} (box {} .. {})", self.position, self.min, self.max),
            ));
        }
        Ok(())
    }

    /// Where the ray from `p` along `d` leaves the box: the distance along `d` (in units
    /// of `d`), or `None` when the box lies wholly behind `p`. From inside the box this is
    /// the wall the ray meets; from outside, the far wall (what a cut-away view shows).
    pub fn exit(&self, p: Vec3, d: Vec3) -> Option<f32> {
        let (_, t_far) = crate::geometry::slabs(p, d, self.min, self.max);
        (t_far > 0.0).then_some(t_far)
    }

    /// The direction to look the cube map up in for a ray from world point `p` along `d`:
    /// `d` itself when the probe is off (distant) or the box lies behind `p`, else from
    /// the capture point to where the ray meets the box (not normalised; lookups project
    /// onto a face anyway).
    #[inline]
    pub fn lookup_dir(&self, p: Vec3, d: Vec3) -> Vec3 {
        if !self.local {
            return d;
        }
        match self.exit(p, d) {
            Some(t) => p + t * d - self.position,
            None => d,
        }
    }
}

/// Steps of a depth-corrected lookup's search along the ray, and of its refinement
/// ([`depth_corrected`]).
pub const DEPTH_SEARCH_STEPS: u32 = 16;
/// See [`DEPTH_SEARCH_STEPS`].
pub const DEPTH_REFINE_STEPS: u32 = 8;
/// Where the search starts and ends, in world units along the ray.
pub const DEPTH_SEARCH_NEAR: f32 = 0.02;
/// See [`DEPTH_SEARCH_NEAR`].
pub const DEPTH_SEARCH_FAR: f32 = 1000.0;

/// The direction to read a dynamic cube map in for a reflection from `o` (the shaded
/// point, relative to the capture point) along unit `r`, where `nearness(d)` is one over
/// the distance from the capture point to what the cube map shows along `d` (its alpha
/// channel; 0 for the sky), or `None` where the ray meets nothing the capture shows but
/// the sky: then the environment itself holds what it sees (the capture's sky is hidden
/// behind the neighbours in places, and a plain lookup would show them, small, where the
/// ray passes them by). The cube map is read as a distance impostor (Szirmay-Kalos, Aszódi, Lazányi and Premecz,
/// "Approximate ray-tracing on the GPU with distance impostors", 2005), searched as in
/// Umenhoffer, Patow and Szirmay-Kalos, "Robust multiple specular reflections and
/// refractions" (GPU Gems 3, 2007). Points along the ray, spaced geometrically from
/// 0.02 to 1000, are compared with the distance the map stores in their direction; the
/// first that lies behind it brackets the hit with the one before, and bisection with a
/// last secant step finds it. A plain lookup along `r` sees a neighbour from the capture
/// point (too small and in the wrong place when it is near); this meets it about where
/// the ray does. What the capture point cannot see (behind a neighbour) stays wrong.
///
/// The map stores nearness rather than distance because texels are filtered: across a
/// silhouette, bilinear nearness between a neighbour and the sky (0) crosses a ray's
/// about halfway over the texel, where filtered distances (a neighbour's against a far
/// sky's) would put every silhouette on a texel's far edge, in steps.
///
/// `near`: bounding spheres (centre relative to the capture point, radius in w) of
/// everything the capture shows besides the sky, or `None` when there are more than
/// [`MAX_NEAR_BOUNDS`]: a ray that meets none of them misses at once, without the
/// search (most of a mirror's pixels, at a fraction of the cost), and never takes a
/// neighbour for something it passes behind.
pub fn depth_corrected(
    o: Vec3,
    r: Vec3,
    near: Option<&[Vec4]>,
    nearness: impl Fn(Vec3) -> f32,
) -> Option<Vec3> {
    if let Some(spheres) = near
        && !spheres.iter().any(|s| ray_meets_sphere(o, r, s.xyz(), s.w))
    {
        return None;
    }
    depth_search(o, r, nearness).map(|h| h.at)
}

/// Where [`depth_search`] met what a cube shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthHit {
    /// The point, relative to the capture point.
    pub at: Vec3,
    /// Whether the search closed on a surface the capture point saw, rather than on the
    /// edge of something the ray passed behind (as the capture point sees it: the stored
    /// nearness changes across the final bracket faster than [`DEPTH_EDGE`] allows) or
    /// from a point the capture point cannot see: what the ray really meets is hidden
    /// from it.
    pub seen: bool,
}

/// How fast the stored nearness may change with the direction from the capture point, in
/// its own measure (relative change a radian), across the search's final bracket for the
/// hit to count as seen ([`DepthHit::seen`]). On a surface it is the tangent of the angle
/// the capture point sees it at (10: 84°); across a silhouette the map's filter spreads a
/// jump over one texel, so the two sides of an edge at distances in a ratio of 2 give
/// about 40 at 64² faces and 80 at 128².
pub const DEPTH_EDGE: f32 = 10.0;

/// Whether the final bracket `(x, f)` at both ends (points relative to the capture point,
/// and the search's function there: `|x|·nearness − 1`) lies on one surface: the nearness
/// changes between them at most [`DEPTH_EDGE`] times the angle between them.
fn on_surface((xa, fa): (Vec3, f32), (xb, fb): (Vec3, f32)) -> bool {
    let (la, lb) = (xa.length().max(1e-20), xb.length().max(1e-20));
    let (na, nb) = ((fa + 1.0) / la, (fb + 1.0) / lb);
    let angle = (xb / lb - xa / la).length();
    (nb - na).abs() <= DEPTH_EDGE * na.max(nb) * angle
}

/// [`depth_corrected`]'s search without the bounds: where the ray `o + t·r` (relative to
/// the capture point) first lies behind what the cube shows by `nearness`, or `None`
/// where it meets nothing but the sky. `depth_search` in `shaders/dynamic.wgsl` is the twin.
pub fn depth_search(o: Vec3, r: Vec3, nearness: impl Fn(Vec3) -> f32) -> Option<DepthHit> {
    // Behind (> 0) or in front of (< 0) what the map shows, at t along the ray.
    let f = |t: f32| {
        let x = o + t * r;
        x.length() * nearness(x) - 1.0
    };
    let ratio = (DEPTH_SEARCH_FAR / DEPTH_SEARCH_NEAR).powf(1.0 / DEPTH_SEARCH_STEPS as f32);
    let (mut t0, mut f0) = (0.0f32, f(0.0));
    let mut t1 = DEPTH_SEARCH_NEAR;
    for _ in 0..DEPTH_SEARCH_STEPS {
        let f1 = f(t1);
        if f1 > 0.0 {
            // Bracketed: halve it (robust where the map's distance jumps, at a silhouette
            // against the sky), then one secant step.
            let (mut a, mut fa, mut b, mut fb) = (t0, f0, t1, f1);
            for _ in 0..DEPTH_REFINE_STEPS {
                let t = 0.5 * (a + b);
                let ft = f(t);
                if ft > 0.0 {
                    (b, fb) = (t, ft);
                } else {
                    (a, fa) = (t, ft);
                }
            }
            let t = (b - fb * (b - a) / (fb - fa)).clamp(a, b);
            let (xa, xb) = (o + a * r, o + b * r);
            return Some(DepthHit { at: o + t * r, seen: fa <= 0.0 && on_surface((xa, fa), (xb, fb)) });
        }
        (t0, f0) = (t1, f1);
        t1 *= ratio;
    }
    None
}

/// Bounding spheres a depth-corrected lookup takes at most ([`depth_corrected`]).
pub const MAX_NEAR_BOUNDS: usize = 8;

/// Whether the ray `o + t·r`, `t > 0`, meets the sphere about `c` of radius `radius`.
pub fn ray_meets_sphere(o: Vec3, r: Vec3, c: Vec3, radius: f32) -> bool {
    let q = o - c;
    let b = q.dot(r);
    let cc = q.dot(q) - radius * radius;
    // Inside, or ahead and close enough.
    cc <= 0.0 || (b < 0.0 && b * b >= cc)
}

#[cfg(test)]
mod tests {
    #[test]
    fn depth_corrected_lookups_meet_a_sphere_where_the_ray_does() {
        // A sphere of radius 1 at 3 along +X from the capture point; the shaded point
        // 0.9 to the side of the capture point.
        let (centre, radius) = (Vec3::new(3.0, 0.0, 0.0), 1.0f32);
        let depth = |d: Vec3| {
            let d = d.normalize();
            let hb = d.dot(centre);
            let disc = hb * hb - (centre.length_squared() - radius * radius);
            if disc < 0.0 { 0.0 } else { 1.0 / (hb - disc.sqrt()) }
        };
        let o = Vec3::new(0.0, 0.9, 0.0);
        for r in [Vec3::new(1.0, -0.3, 0.1), Vec3::new(1.0, -0.1, 0.0), Vec3::new(1.0, -0.45, 0.2)] {
            let r = r.normalize();
            // Where the ray itself meets the sphere, seen from the capture point.
            let q = o - centre;
            let (hb, cc) = (q.dot(r), q.length_squared() - radius * radius);
            let t = -hb - (hb * hb - cc).sqrt();
            let hit = (o + t * r).normalize();
            let got = depth_corrected(o, r, None, depth).unwrap().normalize();
            let bounded = depth_corrected(o, r, Some(&[centre.extend(radius)]), depth).unwrap().normalize();
            assert_eq!(got, bounded, "a ray meeting the bounds searches");
            let plain = r;
            assert!(got.angle_between(hit) < 0.25 * plain.angle_between(hit), "{r}: {got} vs {hit}");
            assert!(got.angle_between(hit) < 0.03, "{r}: {}", got.angle_between(hit));
        }
        // A ray that misses everything reads the sky along itself.
        let up = Vec3::new(0.0, 1.0, 0.2).normalize();
        assert_eq!(depth_corrected(o, up, None, depth), None);
        assert_eq!(depth_corrected(o, up, Some(&[centre.extend(radius)]), depth), None, "bounds missed");
        assert!(ray_meets_sphere(Vec3::ZERO, Vec3::X, centre, radius));
        assert!(!ray_meets_sphere(Vec3::ZERO, Vec3::NEG_X, centre, radius), "behind");
        assert!(ray_meets_sphere(centre, Vec3::Y, centre, radius), "from inside");
    }

    use super::*;

    #[test]
    fn a_box_past_what_f32_holds_is_refused() {
        let huge =
            LocalProbe { local: true, position: Vec3::ZERO, min: Vec3::splat(-3e38), max: Vec3::splat(3e38) };
        let e = huge.validate().unwrap_err().to_string();
        assert!(e.contains("within ±1e5"), "{e}");
        let wide = LocalProbe { min: Vec3::splat(-1e5), max: Vec3::splat(1e5), ..huge };
        assert!(wide.validate().is_ok());
    }

    #[test]
    fn from_the_capture_point_nothing_changes() {
        let probe = LocalProbe::room();
        for d in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.3, -0.4, 0.8).normalize()] {
            let got = probe.lookup_dir(probe.position, d).normalize();
            assert!((got - d).length() < 1e-5, "{d}: {got}");
        }
        let off = LocalProbe::default();
        assert_eq!(off.lookup_dir(Vec3::new(1.0, 0.0, 2.0), Vec3::X), Vec3::X);
    }

    #[test]
    fn the_lookup_points_at_the_wall_the_ray_meets() {
        let probe = LocalProbe::new(Vec3::ZERO, Vec3::splat(-2.0), Vec3::splat(2.0));
        // From (1, 0, 0) straight along +X the wall is at x = 2, seen from the centre
        // along +X too; along +Z the wall is at z = 2 from (1, 0, 2): 27° off +Z.
        let d = probe.lookup_dir(Vec3::X, Vec3::X);
        assert!((d - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-6, "{d}");
        let d = probe.lookup_dir(Vec3::X, Vec3::Z);
        assert!((d - Vec3::new(1.0, 0.0, 2.0)).length() < 1e-6, "{d}");
        // A ray along an axis with zero components elsewhere (inf slabs) still works.
        let d = probe.lookup_dir(Vec3::new(0.5, 0.5, 0.0), Vec3::NEG_Y);
        assert!((d - Vec3::new(0.5, -2.0, 0.0)).length() < 1e-6, "{d}");
        // Any hit lies on the box's surface, and the ray goes forward to it.
        for k in 0..200 {
            let a = k as f32 * 0.731;
            let p = Vec3::new(a.sin(), (a * 1.3).cos(), (a * 0.7).sin()) * 1.5;
            let d = Vec3::new((a * 2.1).cos(), (a * 0.9).sin(), (a * 1.7).cos()).normalize();
            let t = probe.exit(p, d).expect("inside, every ray leaves");
            let hit = p + t * d;
            assert!(t > 0.0);
            assert!((hit.abs().max_element() - 2.0).abs() < 1e-4, "{hit}");
        }
        // From outside, a box behind the point is no hit: the direction is kept.
        let p = Vec3::new(5.0, 0.0, 0.0);
        assert_eq!(probe.exit(p, Vec3::X), None);
        assert_eq!(probe.lookup_dir(p, Vec3::X), Vec3::X);
        // Towards the box from outside: its far wall.
        assert!((probe.exit(p, Vec3::NEG_X).unwrap() - 7.0).abs() < 1e-6);
    }

    #[test]
    fn bad_probes_are_refused_by_name() {
        let e = LocalProbe::new(Vec3::new(0.0, 9.0, 0.0), Vec3::NEG_ONE, Vec3::ONE).validate().unwrap_err();
        assert!(e.to_string().contains("probe position"), "{e}");
        let e = LocalProbe::new(Vec3::ZERO, Vec3::ONE, Vec3::NEG_ONE).validate().unwrap_err();
        assert!(e.to_string().contains("probe box"), "{e}");
        let e = LocalProbe::new(Vec3::NAN, Vec3::NEG_ONE, Vec3::ONE).validate().unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        LocalProbe::room().validate().unwrap();
    }
}
