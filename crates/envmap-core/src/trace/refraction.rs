//! Light through transmissive objects, traced: what the refraction approximations of the
//! environment-mapped renderers ([`crate::refract`]) are measured against.
//!
//! - **A solid** (a built-in sphere or cube, or a glTF model's closed mesh): the ray
//!   refracts in and is followed inside, hit by hit against the real surface (the
//!   model's triangles too, where the renderers take the thickness approximation); at each
//!   hit `1 − F` leaves, refracted, and is traced on through the scene, and `F` reflects
//!   inside (all of it under total internal reflection), until what is left is under
//!   [`INNER_CUTOFF`] of what entered.
//! - **A thin wall** (`thin_walled`): every crossing of the surface is a film, which the
//!   ray passes undeviated with the film's transmittance and from which it reflects with
//!   its reflectance (the series of bounces between the film's faces summed exactly). A
//!   closed shape has two walls: the light through the front one crosses the inside and
//!   meets the back one, bouncing between them. (The renderers cross the front wall only.)
//! - **Dispersion**: each colour channel is traced with its own index, as the renderers
//!   do, so that what differs is the paths, not the model of the glass.
//!
//! The Fresnel term is the material's own (exact or Schlick, [`Transmission::fresnel`]),
//! shared with the renderers so that the comparison measures the paths. A rough
//! transmissive surface is not traced (refused by [`super::check_scene`]).

use super::{Surface, Tracer};
use crate::material::Transmission;
use crate::optics::{reflect, refract};
use glam::{Vec2, Vec3};

/// A path inside an object ends once what it carries is under this share of what entered.
pub const INNER_CUTOFF: f32 = 1e-4;

/// Inner hits a path follows at most.
pub const MAX_INNER: usize = 512;

/// Rays start a hair off the surface they leave, on the side they go to.
const NUDGE: f32 = 1e-4;

/// A film's transmittance and reflectance at `cos_i` for index `ior`, absorbing `sigma`
/// per unit over a wall `thickness` thick: `(T, R)` per channel, the series of bounces
/// between its faces summed.
fn film(t: &Transmission, cos_i: f32, ior: f32, sigma: Vec3) -> (Vec3, Vec3) {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let f = t.fresnel(cos_i, 1.0, ior);
    let sin2_t = (1.0 - cos_i * cos_i) / (ior * ior);
    let cos_t = (1.0 - sin2_t).max(1e-4).sqrt();
    let a = (-sigma * t.thickness / cos_t).exp();
    let k = (Vec3::ONE - f * f * a * a).max(Vec3::splat(1e-6)).recip();
    ((1.0 - f) * (1.0 - f) * a * k, f + (1.0 - f) * (1.0 - f) * f * a * a * k)
}

impl Tracer<'_> {
    /// Where a ray inside object `k` from `o` along `d` meets its surface: the distance and
    /// the outward unit normal there.
    fn inner_hit(&self, k: usize, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        match &self.objects.list[k].0 {
            Surface::Analytic(obj) => obj.exit(o, d),
            Surface::Mesh(bvh) => bvh.intersect(o, d, NUDGE, f32::INFINITY).map(|h| {
                // The mesh's normal faces the ray: from inside, the outward one is opposite.
                let n = if h.normal.dot(d) < 0.0 { -h.normal } else { h.normal };
                (h.t, n)
            }),
        }
    }

    /// What the light entering object `k` at `at` (unit normal `n` facing the viewer,
    /// unit `v` towards it) brings back out for index `ior`, per unit of light past the
    /// first interface: `L_t` in all three channels (a dispersive caller keeps one).
    /// `depth` surfaces have been met so far.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn through(
        &self,
        k: usize,
        t: &Transmission,
        (at, n, v): (Vec3, Vec3, Vec3),
        ior: f32,
        depth: u32,
        seed: Vec2,
    ) -> Vec3 {
        let sigma = t.sigma();
        if t.thin_walled {
            // The front wall: out the back (on into the inside), and bounced between the
            // film's faces back out the front along R. Per unit past the first face, as
            // the renderers split it: the first face's 1 − F is the caller's.
            let cos_v = n.dot(v).clamp(0.0, 1.0);
            let f = t.fresnel(cos_v, 1.0, ior);
            let sin2_t = (1.0 - cos_v * cos_v) / (ior * ior);
            let a = (-sigma * t.thickness / (1.0 - sin2_t).max(1e-4).sqrt()).exp();
            let k_series = (Vec3::ONE - f * f * a * a).max(Vec3::splat(1e-6)).recip();
            let back = (1.0 - f) * a * k_series;
            let front = (1.0 - f) * f * a * a * k_series;
            let inside = self.inside_film(k, t, at - n * NUDGE, -v, ior, back, depth, seed);
            return back * inside + front * self.radiance(at + n * NUDGE, reflect(n, v), depth, seed);
        }
        // A solid: refracted in (entering a denser medium never reflects totally).
        let Some(mut dir) = refract(-v, n, 1.0 / ior) else { return Vec3::ZERO };
        let (mut pos, mut thr, mut out) = (at - n * NUDGE, Vec3::ONE, Vec3::ZERO);
        for _ in 0..MAX_INNER {
            let Some((dist, n_out)) = self.inner_hit(k, pos, dir) else { break };
            thr *= (-sigma * dist).exp();
            pos += dist * dir;
            let f = t.fresnel(dir.dot(n_out), ior, 1.0);
            if let Some(leaving) = refract(dir, -n_out, ior) {
                out += thr * (1.0 - f) * self.radiance(pos + n_out * NUDGE, leaving, depth, seed);
            }
            thr *= f;
            if thr.max_element() < INNER_CUTOFF {
                break;
            }
            dir = reflect(n_out, -dir);
            pos -= n_out * NUDGE;
        }
        out
    }

    /// The light arriving at `o` from along `d` inside thin-walled object `k`: through its
    /// wall ahead (a film), and reflected back inside by it, wall after wall, while what
    /// is carried (`weight` of the light that entered) stays over the cutoff.
    #[allow(clippy::too_many_arguments)]
    fn inside_film(
        &self,
        k: usize,
        t: &Transmission,
        o: Vec3,
        d: Vec3,
        ior: f32,
        weight: Vec3,
        depth: u32,
        seed: Vec2,
    ) -> Vec3 {
        let sigma = t.sigma();
        let (mut pos, mut dir, mut thr, mut out) = (o, d, Vec3::ONE, Vec3::ZERO);
        for _ in 0..MAX_INNER {
            let Some((dist, n_out)) = self.inner_hit(k, pos, dir) else { break };
            pos += dist * dir;
            let (tr, re) = film(t, dir.dot(n_out), ior, sigma);
            out += thr * tr * self.radiance(pos + n_out * NUDGE, dir, depth, seed);
            thr *= re;
            if (thr * weight).max_element() < INNER_CUTOFF {
                break;
            }
            dir = reflect(n_out, -dir);
            pos -= n_out * NUDGE;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_film_conserves_what_it_does_not_absorb() {
        let t = Transmission { weight: 1.0, thin_walled: true, thickness: 0.05, ..Transmission::default() };
        for cos in [1.0f32, 0.6, 0.2, 0.01] {
            let (tr, re) = film(&t, cos, 1.5, Vec3::ZERO);
            assert!((tr + re - Vec3::ONE).abs().max_element() < 1e-5, "cos {cos}: {tr} + {re}");
            assert!(tr.x > 0.0 && re.x >= 0.04 - 1e-6);
        }
        // Head-on glass: two faces of 4 % each, summed: R = 2F / (1 + F).
        let (_, re) = film(&t, 1.0, 1.5, Vec3::ZERO);
        assert!((re.x - 0.08 / 1.04).abs() < 1e-5, "{re}");
        // Absorbing: less comes through, and nothing is made.
        let (tr, re) = film(&t, 1.0, 1.5, Vec3::new(2.0, 0.0, 0.0));
        assert!(tr.x < tr.y && (tr + re).max_element() <= 1.0 + 1e-6);
    }
}
