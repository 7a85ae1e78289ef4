//! Refraction: Snell's law, the dielectric Fresnel equations, and the paths light takes
//! through a transmissive object.
//!
//! A transmissive material splits what it does not reflect: a fraction `t` (the
//! transmission weight, glTF's `transmissionFactor`) enters the object, the rest is shaded
//! by Phong as before, so that
//!
//! ```text
//! L_o = F · L_m + (1 − F) · (t · L_t + (1 − t) · L_d)
//! ```
//!
//! with `F` from the index of refraction (Schlick with `F0 = ((n − 1)/(n + 1))²`, or the
//! exact equations). `L_t` is what the light that entered brings back out, traced here
//! as a short list of environment lookups (a direction and a weight each, [`Path`]):
//!
//! - **solid sphere or cube**: exact. The ray refracts in, meets the far side (the
//!   analytic second interface), and there splits: `1 − F` leaves, refracted, and `F`
//!   reflects inside and goes on (all of it under total internal reflection). The path
//!   is followed until what is still inside is under [`RESIDUAL`] of the light the pixel
//!   shows ([`settled`]), at most [`MAX_BOUNCES`] inner hits, and only that last rest is
//!   looked up along its last direction, so no energy is lost (in a white environment a
//!   clear object is white) and almost none is guessed. A glass cube seen at a grazing
//!   angle traps light by total internal reflection for dozens of hits: the six hits
//!   this once stopped at left 11–15 % of it to the guess, measured against a path
//!   tracer (`tests/data/truth`).
//! - **solid mesh** (a glTF model): the thickness approximation of
//!   `KHR_materials_volume`: the ray refracts in and is looked up along that direction
//!   after crossing [`Transmission::thickness`] of absorbing material; the second
//!   refraction is not traced.
//! - **thin-walled** (a bubble, a window): a slab with parallel faces. Light leaves along
//!   the view ray undeviated, and the light bounced between the faces leaves along the
//!   mirror direction; the geometric series of those bounces is summed exactly.
//!
//! Absorption is Beer–Lambert: after a distance `d` inside, light is scaled by
//! `attenuation_colour^(d / attenuation_distance)`. Dispersion gives each colour channel
//! its own index ([`Transmission::channel_iors`]) and traces each channel's path.
//!
//! The WGSL twin is `shaders/refract.wgsl`; the CPU reference ([`crate::cpu`]) samples the
//! paths with the same level of detail a GPU picks.

use crate::geometry::PreparedObject;
use crate::material::Transmission;
use crate::optics::{reflect, refract};
use glam::Vec3;

/// Inner hits always traced in a solid sphere or cube, each looked up with its own
/// footprint (on the GPU: in uniform control flow, where derivatives are taken). The
/// later hits, while the path has not [`settled`], reuse the last of these footprints.
pub const BOUNCES: usize = 6;

/// The most inner hits a path follows.
pub const MAX_BOUNCES: usize = 64;

/// The most of the light a pixel shows that may be left inside, to be looked up along
/// the path's last direction: 1 %.
pub const RESIDUAL: f32 = 0.01;

/// Environment lookups a path may make: one a bounce, and the rest.
pub const PATH_LOOKUPS: usize = MAX_BOUNCES + 1;

/// Whether a path may stop: after [`BOUNCES`] inner hits, once what is still inside
/// (`throughput` of the light that entered, which is `1 − f_in` of the light the pixel
/// shows) is under [`RESIDUAL`], or after [`MAX_BOUNCES`].
pub fn settled(bounces: usize, f_in: f32, throughput: Vec3) -> bool {
    bounces >= MAX_BOUNCES || (bounces >= BOUNCES && (1.0 - f_in) * throughput.max_element() < RESIDUAL)
}

/// What the light that entered the object brings back out along one index's path: the
/// environment along each direction, times its weight (per colour channel, which
/// absorption tints), summed. Unused entries weigh 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Path {
    /// Unit directions to look the environment up along (the first `len`).
    pub dirs: [Vec3; PATH_LOOKUPS],
    /// Their weights: what fraction of the light that entered leaves along each, per
    /// channel.
    pub weights: [Vec3; PATH_LOOKUPS],
    /// How many lookups the path makes; the last of a solid's is its rest, guessed.
    pub len: usize,
}

impl Path {
    fn new(fallback: Vec3) -> Self {
        Path { dirs: [fallback; PATH_LOOKUPS], weights: [Vec3::ZERO; PATH_LOOKUPS], len: 1 }
    }

    /// The sum of the weights: 1 in every channel without absorption, by construction.
    pub fn total(&self) -> Vec3 {
        self.weights[..self.len].iter().sum()
    }
}

/// The geometry a path runs through: the exact sphere or cube, or (a mesh) none, for
/// the thickness approximation with this world-space path length.
#[derive(Clone, Copy, Debug)]
pub enum Volume<'a> {
    /// A built-in shape, traced exactly.
    Exact(&'a PreparedObject),
    /// A mesh: this many world units of material along the refracted ray.
    Thickness(f32),
}

/// The path of light entering at world point `p` with unit normal `n` (facing the
/// viewer), seen along unit `v` (surface to eye), for index `ior` (one channel's, with
/// dispersion) and absorption `sigma` per world unit (each channel's). Returns the path
/// and the Fresnel reflectance at the entry.
pub fn trace(
    t: &Transmission,
    volume: Volume<'_>,
    p: Vec3,
    n: Vec3,
    v: Vec3,
    ior: f32,
    sigma: Vec3,
) -> (Path, f32) {
    let cos_v = n.dot(v).clamp(0.0, 1.0);
    let f_in = t.fresnel(cos_v, 1.0, ior);
    let mut path = Path::new(-v);
    if t.thin_walled {
        // Parallel faces: every crossing has the same angle, so the same F and the same
        // absorption a. Out the back: (1−F)·a·(1 + F²a² + ...); out the front, along R:
        // (1−F)·F·a²·(1 + F²a² + ...).
        let sin2_t = (1.0 - cos_v * cos_v) / (ior * ior);
        let cos_t = (1.0 - sin2_t).max(1e-4).sqrt();
        let a = (-sigma * t.thickness / cos_t).exp();
        let f = f_in;
        let k = (Vec3::ONE - f * f * a * a).max(Vec3::splat(1e-6)).recip();
        path.dirs[0] = -v;
        path.weights[0] = (1.0 - f) * a * k;
        path.dirs[1] = reflect(n, v);
        path.weights[1] = (1.0 - f) * f * a * a * k;
        path.len = 2;
        return (path, f_in);
    }
    // Entering a denser medium never reflects totally.
    let t1 = refract(-v, n, 1.0 / ior).unwrap_or(-v);
    match volume {
        Volume::Thickness(d) => {
            path.dirs[0] = t1;
            path.weights[0] = (-sigma * d).exp();
        }
        Volume::Exact(object) => {
            let (mut pos, mut dir, mut thr) = (p, t1, Vec3::ONE);
            let mut k = 0;
            while !settled(k, f_in, thr) {
                let Some((dist, n_out)) = object.exit(pos, dir) else { break };
                thr *= (-sigma * dist).exp();
                pos += dist * dir;
                // n_out points out, along the ray.
                let cos_i = dir.dot(n_out).clamp(0.0, 1.0);
                let f = t.fresnel(cos_i, ior, 1.0);
                let inner = reflect(n_out, -dir);
                // Under total internal reflection nothing leaves: weight 0 (F is 1).
                path.dirs[k] = refract(dir, -n_out, ior).unwrap_or(inner);
                path.weights[k] = thr * (1.0 - f);
                thr *= f;
                dir = inner;
                k += 1;
            }
            // What is still inside, looked up along where it is going.
            path.dirs[k] = dir;
            path.weights[k] = thr;
            path.len = k + 1;
        }
    }
    (path, f_in)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{SceneObject, Shape, Transform};
    use crate::material::MaterialPreset;
    use crate::optics::*;

    fn close(a: f32, b: f32, eps: f32) -> bool {
        (a - b).abs() <= eps
    }

    #[test]
    fn snell_and_total_internal_reflection() {
        // Head-on passes straight through.
        let t = refract(Vec3::NEG_Z, Vec3::Z, 1.0 / 1.5).unwrap();
        assert!((t - Vec3::NEG_Z).length() < 1e-6);
        // 45° into glass: sin t = sin 45° / 1.5.
        let d = Vec3::new(1.0, 0.0, -1.0).normalize();
        let t = refract(d, Vec3::Z, 1.0 / 1.5).unwrap();
        assert!(close(t.length(), 1.0, 1e-6));
        assert!(close(t.x, (45f32.to_radians().sin()) / 1.5, 1e-6), "{t}");
        // n1 sin i = n2 sin t, both ways.
        let back = refract(t, Vec3::Z, 1.5).unwrap();
        assert!((back - d).length() < 1e-5);
        // Beyond the critical angle (41.8° for glass) inside: none.
        let crit = (1.0f32 / 1.5).asin();
        let inside = |a: f32| Vec3::new(a.sin(), 0.0, -a.cos());
        assert!(refract(inside(crit - 0.01), Vec3::Z, 1.5).is_some());
        assert!(refract(inside(crit + 0.01), Vec3::Z, 1.5).is_none());
    }

    #[test]
    fn fresnel_known_values() {
        // Glass head-on: 0.04 both ways, both formulas.
        for (a, b) in [(1.0, 1.5), (1.5, 1.0)] {
            assert!(close(fresnel_exact(1.0, a, b), 0.04, 1e-6));
            assert!(close(fresnel_schlick(1.0, a, b), 0.04, 1e-6));
        }
        // Grazing reflects everything; beyond the critical angle too.
        assert!(close(fresnel_exact(0.0, 1.0, 1.5), 1.0, 1e-6));
        assert_eq!(fresnel_exact(0.5, 1.5, 1.0), 1.0, "60° inside glass is past 41.8°");
        assert_eq!(fresnel_schlick(0.5, 1.5, 1.0), 1.0);
        // Brewster's angle: p vanishes, so F = rs²/2.
        let b = 1.5f32.atan();
        let (ci, ct) = (b.cos(), (b.sin() / 1.5).asin().cos());
        let rs = (ci - 1.5 * ct) / (ci + 1.5 * ct);
        assert!(close(fresnel_exact(ci, 1.0, 1.5), 0.5 * rs * rs, 1e-6));
        // Exact and Schlick agree within 0.05 everywhere outside for glass (worst near
        // grazing), and
        // reciprocity holds: entering at i equals leaving at the refracted angle.
        for i in 0..=90 {
            let a = (i as f32).to_radians();
            let fe = fresnel_exact(a.cos(), 1.0, 1.5);
            let fs = fresnel_schlick(a.cos(), 1.0, 1.5);
            assert!((fe - fs).abs() < 0.05, "{i}°: exact {fe} Schlick {fs}");
            let t = (a.sin() / 1.5).asin();
            assert!(close(fe, fresnel_exact(t.cos(), 1.5, 1.0), 1e-5), "{i}°");
        }
        assert!(close(f0_from_ior(1.0, 2.42), 0.1724, 1e-4));
    }

    #[test]
    fn dispersion_spreads_by_the_abbe_number() {
        let t = Transmission { ior: 1.5, dispersion: 20.0 / 50.0, ..Transmission::default() };
        let [r, g, b] = t.channel_iors();
        assert_eq!(g, 1.5);
        // V = (n_d − 1) / (n_F − n_C) = 50.
        assert!(close((g - 1.0) / (b - r), 50.0, 1e-3));
        assert_eq!(Transmission::default().channel_iors(), [1.5; 3]);
    }

    fn glass(thin: bool) -> Transmission {
        Transmission { weight: 1.0, thin_walled: thin, ..Transmission::default() }
    }

    #[test]
    fn paths_conserve_energy_without_absorption() {
        let sphere = SceneObject::new(Shape::Sphere).prepare().unwrap();
        let cube = SceneObject::new(Shape::Cube).prepare().unwrap();
        let eye = Vec3::new(0.3, 0.4, 5.0);
        for exact in [false, true] {
            for (name, obj) in [("sphere", &sphere), ("cube", &cube)] {
                for i in 0..50 {
                    let target = Vec3::new((i as f32 * 0.37).sin() * 0.6, (i as f32 * 0.53).cos() * 0.6, 0.0);
                    let d = (target - eye).normalize();
                    let Some((dist, n)) = obj.intersect(eye, d) else { continue };
                    let t = Transmission { exact_fresnel: exact, ..glass(false) };
                    let (path, _) = trace(&t, Volume::Exact(obj), eye + dist * d, n, -d, 1.5, Vec3::ZERO);
                    assert!(
                        (path.total() - Vec3::ONE).abs().max_element() < 1e-5,
                        "{name} {i}: {}",
                        path.total()
                    );
                    assert!(path.dirs[..path.len].iter().all(|d| close(d.length(), 1.0, 1e-4)));
                }
            }
        }
        for cos in [1.0f32, 0.7, 0.2] {
            let v = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
            let (path, _) =
                trace(&glass(true), Volume::Thickness(0.0), Vec3::ZERO, Vec3::Z, v, 1.5, Vec3::ZERO);
            assert!((path.total() - Vec3::ONE).abs().max_element() < 1e-5, "thin at cos {cos}");
        }
    }

    #[test]
    fn a_ball_lens_turns_the_view_around() {
        // Through the centre, straight on: no bending.
        let sphere = SceneObject::new(Shape::Sphere).prepare().unwrap();
        let (path, f) =
            trace(&glass(false), Volume::Exact(&sphere), Vec3::Z, Vec3::Z, Vec3::Z, 1.5, Vec3::ZERO);
        assert!((path.dirs[0] - Vec3::NEG_Z).length() < 1e-5);
        assert!(close(path.weights[0].x, 0.96, 1e-5) && close(f, 0.04, 1e-6));
        // Off centre, above: a glass ball focuses behind itself, so a ray entering high
        // leaves heading down (the picture through it is upside down).
        let h = 0.5f32;
        let p = Vec3::new(0.0, h, (1.0 - h * h).sqrt());
        let (path, _) = trace(&glass(false), Volume::Exact(&sphere), p, p, Vec3::Z, 1.5, Vec3::ZERO);
        assert!(path.dirs[0].y < -0.1 && path.dirs[0].z < 0.0, "{}", path.dirs[0]);
        // At n = 1 nothing bends or reflects: the view ray goes straight on. (Schlick's
        // approximation keeps a rim at grazing angles even there; the exact equations
        // give 0.)
        let exact = Transmission { exact_fresnel: true, ..glass(false) };
        let (path, f) = trace(&exact, Volume::Exact(&sphere), p, p, Vec3::Z, 1.0, Vec3::ZERO);
        assert!(
            (path.dirs[0] - Vec3::NEG_Z).length() < 1e-5
                && path.weights[0].min_element() > 0.99999
                && f == 0.0
        );
    }

    #[test]
    fn a_cube_reflects_totally_beyond_the_critical_angle() {
        // Into the top face at a steep angle: the ray meets a side face at more than
        // 41.8° and nothing leaves there.
        let cube = SceneObject { shape: Shape::Cube, transform: Default::default() }.prepare().unwrap();
        let d = Vec3::new(0.0, -1.0, -1.0).normalize();
        let p = Vec3::new(0.0, 1.0, -0.5);
        let (path, _) = trace(&glass(false), Volume::Exact(&cube), p, Vec3::Y, -d, 1.5, Vec3::ZERO);
        // Refracted: sin t = sin 45° / 1.5 = 0.471, so the ray meets the −Z face at 62°.
        assert_eq!(path.weights[0], Vec3::ZERO, "total internal reflection at the first inner hit");
        assert!((path.total() - Vec3::ONE).abs().max_element() < 1e-5);
    }

    #[test]
    fn no_path_leaves_more_than_a_hundredth_of_the_light_to_a_guess() {
        // Glass, water and diamond spheres and cubes (one turned), every entry point of a
        // fine grid over the visible half, grazing ones included, both Fresnel formulas.
        let turned = Transform {
            rotation: glam::Quat::from_euler(glam::EulerRot::XYZ, 0.3, 0.7, 0.2),
            ..Default::default()
        };
        let shapes = [
            SceneObject::new(Shape::Sphere).prepare().unwrap(),
            SceneObject::new(Shape::Cube).prepare().unwrap(),
            SceneObject { shape: Shape::Cube, transform: turned }.prepare().unwrap(),
        ];
        let eye = Vec3::new(0.0, 0.0, 6.0);
        let mut worst = 0.0f32;
        let mut long = 0;
        for (k, obj) in shapes.iter().enumerate() {
            for ior in [1.33, 1.5, 2.42] {
                for exact in [false, true] {
                    let t = Transmission { ior, exact_fresnel: exact, ..glass(false) };
                    for i in 0..=120 {
                        for j in 0..=120 {
                            let at = Vec3::new(-1.8 + 0.03 * i as f32, -1.8 + 0.03 * j as f32, 0.0);
                            let d = (at - eye).normalize();
                            let Some((dist, n)) = obj.intersect(eye, d) else { continue };
                            let (path, f_in) =
                                trace(&t, Volume::Exact(obj), eye + dist * d, n, -d, ior, Vec3::ZERO);
                            let guessed = (1.0 - f_in) * path.weights[path.len - 1].max_element();
                            worst = worst.max(guessed);
                            assert!(
                                guessed <= RESIDUAL,
                                "shape {k}, n {ior}, exact {exact}, {at}: {guessed} after {} lookups, f_in {f_in}",
                                path.len
                            );
                            assert!((path.total() - Vec3::ONE).abs().max_element() < 1e-4);
                            long += (path.len > BOUNCES + 1) as usize;
                        }
                    }
                }
            }
        }
        // The longer paths are there: six hits would not do.
        assert!(long > 100, "{long} paths past six hits; worst guess {worst}");
    }

    #[test]
    fn absorption_follows_beer_lambert() {
        let t = Transmission {
            attenuation_color: Vec3::new(0.5, 0.25, 1.0),
            attenuation_distance: Some(2.0),
            ..glass(false)
        };
        let s = t.sigma();
        assert!(close((-s.x * 2.0).exp(), 0.5, 1e-6) && close((-s.y * 2.0).exp(), 0.25, 1e-6) && s.z == 0.0);
        // Through the unit sphere's centre: 2 units of glass.
        let sphere = SceneObject::new(Shape::Sphere).prepare().unwrap();
        let (path, _) = trace(&t, Volume::Exact(&sphere), Vec3::Z, Vec3::Z, Vec3::Z, 1.5, s);
        // Each channel its own: red halves, green quarters, blue passes.
        let want = 0.96 * Vec3::new(0.5, 0.25, 1.0);
        assert!((path.weights[0] - want).abs().max_element() < 1e-5, "{}", path.weights[0]);
        assert!(t.validate().is_ok());
        assert!(Transmission { ior: 0.5, ..t }.validate().is_err());
        assert!(Transmission { weight: f32::NAN, ..t }.validate().is_err());
        assert!(Transmission { attenuation_color: Vec3::ZERO, ..t }.validate().is_err());
        assert!(Transmission { attenuation_distance: Some(0.0), ..t }.validate().is_err());
    }

    #[test]
    fn presets() {
        let mut m = crate::material::Material::default();
        MaterialPreset::Glass.apply(&mut m);
        assert!(m.transmission.is_on() && m.transmission.ior == 1.5);
        assert!(close(m.f0.get(), 0.04, 1e-6));
        MaterialPreset::Metal.apply(&mut m);
        assert!(!m.transmission.is_on() && m.f0.get() == 1.0);
        for p in MaterialPreset::ALL {
            assert_eq!(MaterialPreset::parse(&p.name().to_uppercase()), Some(p));
        }
    }
}
