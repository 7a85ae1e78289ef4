//! Exact reflections of the scene's other objects (`--reflections exact`): a reflected ray
//! is intersected with every built-in shape of the scene (spheres, cubes, planes; a scene
//! holds at most [`crate::scene::MAX_PROPS`] + 1), and the nearest hit is shaded with that
//! object's own material: its Phong term, and its own reflection followed one surface
//! further, up to [`DEPTH`] surfaces, after which the ray reads the environment. The GPU
//! twin is `shaders/interreflect.wgsl`, fed by envmap-render's `ExactObject`s.
//!
//! What a surface met on the way shows is `(1 − F)·L_d + F·(what its reflection meets)`,
//! `F` Schlick's with its F0 (0 with environment mapping off): so the whole chain is an
//! environment lookup along the last direction, weighted, plus the Phong terms it
//! gathered ([`Chain`]), and its footprint comes from the neighbouring pixels' chains, as
//! every other lookup's does. The surfaces met are mirrors of their F0 (their roughness
//! and transmission are left out), lit by the scene's light without shadows, as the
//! object itself is. A glTF model is not met: it is no analytic shape (the dynamic cube
//! map shows it).
//!
//! Against the dynamic cube map this is exact where the cube is not: a capture sees a
//! neighbour from the capture point, not from the reflecting point, and a mirror
//! neighbour's own reflection from there too (about 3 codes of the path-traced truth of
//! two mirror spheres, `tests/data/truth`).

use crate::geometry::{PreparedObject, SceneObject, Shape};
use crate::material::{DirectionalLight, Material, SurfacePoint, phong_with_ambient};
use crate::optics::{reflect, schlick};
use glam::Vec3;

/// Surfaces a reflected ray meets at most before it reads the environment.
pub const DEPTH: usize = 2;

/// Objects a scene holds at most (the main one and its props): the GPU's list's length.
pub const CAPACITY: usize = crate::scene::MAX_PROPS + 1;

/// One object a reflected ray can meet.
#[derive(Clone, Copy, Debug)]
pub struct Mirror<'a> {
    /// Its shape, placed.
    pub object: PreparedObject,
    /// What it is made of.
    pub material: &'a Material,
}

/// What a reflected ray brings back: `add + weight · environment(dir)`, the environment
/// looked up along `dir` from `from` (a local probe projects from there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    /// The direction the environment is read along, last.
    pub dir: Vec3,
    /// Where that last ray leaves from.
    pub from: Vec3,
    /// The share of the environment lookup: the product of the F of every surface met.
    pub weight: Vec3,
    /// The Phong light the surfaces met add, weighted.
    pub add: Vec3,
    /// How many surfaces were met.
    pub hits: usize,
}

/// The objects of `scene`-like lists that rays can meet: the built-in ones, in order,
/// with their index in the list given (a model is left out).
pub fn mirrors<'a>(objects: impl Iterator<Item = (SceneObject, &'a Material)>) -> Vec<(usize, Mirror<'a>)> {
    objects
        .enumerate()
        .filter(|(_, (o, _))| o.shape != Shape::Model)
        .filter_map(|(k, (o, m))| o.prepare().map(|object| (k, Mirror { object, material: m })))
        .collect()
}

/// Follow the ray from `origin` along unit `dir`, leaving the surface of object `own` (an
/// index into `mirrors`'s list, or none), through the objects it meets. `ambient` is the
/// ambient light of a surface of normal `n` (the constant, or the SH irradiance).
pub fn follow(
    mirrors: &[(usize, Mirror<'_>)],
    own: Option<usize>,
    origin: Vec3,
    dir: Vec3,
    light: &DirectionalLight,
    ambient: &dyn Fn(&Material, Vec3) -> Vec3,
) -> Chain {
    let mut chain = Chain { dir, from: origin, weight: Vec3::ONE, add: Vec3::ZERO, hits: 0 };
    let mut skip = own;
    for _ in 0..DEPTH {
        let nearest = mirrors
            .iter()
            .filter(|(k, _)| Some(*k) != skip)
            .filter_map(|(k, m)| m.object.intersect(chain.from, chain.dir).map(|(t, n)| (t, n, *k, m)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((t, n, k, m)) = nearest else { break };
        let at = chain.from + t * chain.dir;
        let v = -chain.dir;
        // The side the ray comes from (a plane is seen from both).
        let n = if n.dot(v) < 0.0 { -n } else { n };
        let p = SurfacePoint { n, v };
        let material = m.material;
        let f = if material.env_mapping { schlick(material.f0.get(), p.n_dot_v()) } else { 0.0 };
        let l_d = phong_with_ambient(material, light, &p, ambient(material, n));
        chain.add += chain.weight * (1.0 - f) * l_d;
        chain.weight *= f;
        chain.from = at;
        chain.dir = reflect(n, v);
        chain.hits += 1;
        skip = Some(k);
    }
    chain
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::F0;
    use crate::geometry::Transform;

    fn at(x: f32, shape: Shape) -> SceneObject {
        SceneObject {
            shape,
            transform: Transform { translation: Vec3::new(x, 0.0, 0.0), ..Default::default() },
        }
    }

    #[test]
    fn a_ray_between_two_mirrors_meets_both_then_reads_the_sky() {
        let mirror = Material { f0: F0::new(1.0).unwrap(), ..Material::default() };
        let list = [(at(-1.5, Shape::Sphere), &mirror), (at(1.5, Shape::Sphere), &mirror)];
        let mirrors = mirrors(list.into_iter());
        let light = DirectionalLight::default();
        let ambient = |m: &Material, _n: Vec3| Vec3::splat(m.ambient);
        // From the left sphere's right pole straight at the right sphere: back and forth
        // along the axis, DEPTH surfaces, then on along the last reflection.
        let c = follow(&mirrors, Some(0), Vec3::new(-0.5, 0.0, 0.0), Vec3::X, &light, &ambient);
        assert_eq!(c.hits, DEPTH);
        assert!((c.from - Vec3::new(-0.5, 0.0, 0.0)).length() < 1e-4, "{c:?}");
        assert!((c.dir - Vec3::X).length() < 1e-4);
        assert_eq!((c.weight, c.add), (Vec3::ONE, Vec3::ZERO), "a perfect mirror adds no Phong");
        // Away from both: nothing met.
        let c = follow(&mirrors, Some(0), Vec3::new(-1.5, 1.0, 0.0), Vec3::Y, &light, &ambient);
        assert_eq!((c.hits, c.dir, c.weight), (0, Vec3::Y, Vec3::ONE));
    }

    #[test]
    fn a_plastic_surface_met_adds_its_phong_and_passes_on_its_fresnel() {
        let plastic = Material {
            f0: F0::new(0.04).unwrap(),
            base_color: Vec3::new(1.0, 0.0, 0.0),
            ..Material::default()
        };
        let list = [(at(3.0, Shape::Cube), &plastic)];
        let mirrors = mirrors(list.into_iter());
        let light = DirectionalLight { direction: Vec3::NEG_X, color: Vec3::ONE };
        let ambient = |m: &Material, _n: Vec3| Vec3::splat(m.ambient);
        let c = follow(&mirrors, None, Vec3::ZERO, Vec3::X, &light, &ambient);
        // Head-on at the cube's −X face: F = 0.04, the light straight on.
        assert_eq!(c.hits, 1);
        assert!((c.weight - Vec3::splat(0.04)).abs().max_element() < 1e-6);
        let p = SurfacePoint { n: Vec3::NEG_X, v: Vec3::NEG_X };
        let want = 0.96 * phong_with_ambient(&plastic, &light, &p, Vec3::splat(plastic.ambient));
        assert!((c.add - want).abs().max_element() < 1e-5 && want.x > 0.5, "{c:?}");
        assert!((c.dir - Vec3::NEG_X).length() < 1e-5 && (c.from - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5);
        // A model is left out of the list, the others keep their indices.
        let model = SceneObject::new(Shape::Model);
        let list = [(model, &plastic), (at(3.0, Shape::Cube), &plastic)];
        let m = super::mirrors(list.into_iter());
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].0, 1);
    }
}
