//! Shape geometry: the built-in shapes in their own unit space ([`Builtin`]: exact for
//! rays, a mesh for the GPU, from one definition), where they stand ([`Transform`],
//! [`SceneObject`]), and the slab test boxes are met with.
//!
//! Each built-in object is defined once, as a [`Builtin`] shape in its own unit space plus
//! a [`Transform`]. The CPU reference renderer intersects the exact analytic shape
//! ([`Builtin::intersect`]); the GPU renderer draws [`Builtin::mesh`], a triangle mesh of
//! the same surface with its exact normals, under the same transform. [`Shape`] names
//! what a scene shows: a built-in, or [`Shape::Model`], the loaded glTF model
//! ([`crate::model`]), whose triangles only the GPU renderer and the tracer draw.

use crate::params::ParamError;
use glam::{Mat3, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// A primitive in its own unit space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shape {
    /// The unit sphere, radius 1 about the origin.
    Sphere,
    /// The cube `[-1, 1]³`.
    Cube,
    /// The square `[-1, 1]` in x and z at y = 0, facing +Y (a ground plane, scaled).
    Plane,
    /// The glTF model loaded alongside the scene (its geometry lives outside the scene).
    Model,
}

impl Shape {
    /// Parse `sphere`, `cube` or `plane`.
    pub fn parse(text: &str) -> Option<Shape> {
        match text.trim().to_ascii_lowercase().as_str() {
            "sphere" => Some(Shape::Sphere),
            "cube" => Some(Shape::Cube),
            "plane" => Some(Shape::Plane),
            _ => None,
        }
    }

    /// A lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Sphere => "sphere",
            Shape::Cube => "cube",
            Shape::Plane => "plane",
            Shape::Model => "model",
        }
    }

    /// The analytic shape this is, or `None` for the model (whose triangles live outside
    /// the scene).
    pub fn builtin(self) -> Option<Builtin> {
        match self {
            Shape::Sphere => Some(Builtin::Sphere),
            Shape::Cube => Some(Builtin::Cube),
            Shape::Plane => Some(Builtin::Plane),
            Shape::Model => None,
        }
    }

    /// Whether the shape encloses a volume (light can pass through it and out again).
    pub fn is_closed(self) -> bool {
        !matches!(self, Shape::Plane)
    }
}

/// The shapes envmap defines itself: exact for rays (the CPU reference), and a mesh for
/// the GPU, from one definition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Builtin {
    /// The unit sphere.
    Sphere,
    /// The cube `[-1, 1]³`.
    Cube,
    /// The square `[-1, 1]²` in the plane y = 0.
    Plane,
}

impl Builtin {
    /// The shape it is.
    pub fn shape(self) -> Shape {
        match self {
            Builtin::Sphere => Shape::Sphere,
            Builtin::Cube => Shape::Cube,
            Builtin::Plane => Shape::Plane,
        }
    }

    /// Where the line `o + t·d` enters and leaves this shape (unit space): `(t_near,
    /// t_far)`, or `None` where it misses.
    fn span(self, o: Vec3, d: Vec3) -> Option<(f32, f32)> {
        match self {
            Builtin::Sphere => {
                // |o + t d|² = 1, solved with the numerically stable half-b form.
                let a = d.dot(d);
                let hb = o.dot(d);
                let c = o.dot(o) - 1.0;
                let disc = hb * hb - a * c;
                if disc < 0.0 || a == 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                Some(((-hb - sq) / a, (-hb + sq) / a))
            }
            Builtin::Cube => {
                let (t_near, t_far) = slabs(o, d, Vec3::NEG_ONE, Vec3::ONE);
                // NaN (a ray along a slab's plane) counts as a miss too.
                if t_near.is_nan() || t_far.is_nan() || t_near > t_far {
                    return None;
                }
                Some((t_near, t_far))
            }
            Builtin::Plane => {
                // One crossing of y = 0, inside the square (a flat surface enters and
                // leaves at the same point).
                if d.y == 0.0 {
                    return None;
                }
                let t = -o.y / d.y;
                let p = o + t * d;
                (p.x.abs() <= 1.0 && p.z.abs() <= 1.0).then_some((t, t))
            }
        }
    }

    /// The outward normal at `p` on the surface (not normalised for the sphere's scale).
    fn normal_at(self, p: Vec3) -> Vec3 {
        match self {
            Builtin::Sphere => p,
            Builtin::Cube => cube_normal(p),
            Builtin::Plane => Vec3::Y,
        }
    }

    /// The nearest hit `t > t_min` of the ray `o + t·d` with this shape (unit space), and
    /// the outward unit-space normal there (not normalised for the sphere's scale).
    pub fn intersect(self, o: Vec3, d: Vec3, t_min: f32) -> Option<(f32, Vec3)> {
        let (t0, t1) = self.span(o, d)?;
        let t = if t0 > t_min {
            t0
        } else if t1 > t_min {
            t1
        } else {
            return None;
        };
        Some((t, self.normal_at(o + t * d)))
    }

    /// Where the ray `o + t·d` leaves this shape (unit space): the far hit, if `t > t_min`,
    /// and the outward normal there. For rays inside, such as light refracted in: the far
    /// root always, so that a start on the surface rounded to a hair outside cannot hit
    /// the surface it starts on.
    ///
    /// The cube's normal is the face of the slab the ray leaves through, not the one the
    /// exit point is nearest: at an edge those can differ, and a ray reflected about the
    /// wrong one heads out through the other face at once. A ray on the cube's surface
    /// already heading out through a face (an edge's second face) leaves there, at 0.
    pub fn exit(self, o: Vec3, d: Vec3, t_min: f32) -> Option<(f32, Vec3)> {
        if self == Builtin::Cube {
            return cube_exit(o, d, t_min);
        }
        let (_, t) = self.span(o, d)?;
        (t > t_min).then(|| (t, self.normal_at(o + t * d)))
    }

    /// A triangle mesh of this shape in unit space, counter-clockwise seen from outside.
    pub fn mesh(self) -> Mesh {
        match self {
            Builtin::Sphere => Mesh::uv_sphere(64, 32),
            Builtin::Cube => Mesh::cube(),
            Builtin::Plane => Mesh::plane(),
        }
    }
}

/// The slab test of the line `o + t·d` against the axis-aligned box `lo..hi`: where it
/// enters and leaves the three slabs, `(t_near, t_far)` (a miss when `t_near > t_far`; NaN
/// where the line runs along a slab's plane).
pub fn slabs(o: Vec3, d: Vec3, lo: Vec3, hi: Vec3) -> (f32, f32) {
    let inv = d.recip();
    let (ta, tb) = ((lo - o) * inv, (hi - o) * inv);
    (ta.min(tb).max_element(), ta.max(tb).min_element())
}

/// Where a ray inside `[-1, 1]³` (or on its surface) leaves it: the nearest far plane of
/// the three slabs, and that slab's outward normal (see [`Builtin::exit`]).
fn cube_exit(o: Vec3, d: Vec3, t_min: f32) -> Option<(f32, Vec3)> {
    let inv = d.recip();
    let (ta, tb) = ((Vec3::NEG_ONE - o) * inv, (Vec3::ONE - o) * inv);
    let (near, far) = (ta.min(tb), ta.max(tb));
    // The far plane of each slab; a slab the ray runs along (NaN, or infinite) never ends it.
    let far = Vec3::from_array(far.to_array().map(|t| if t.is_nan() { f32::INFINITY } else { t }));
    let axis = if far.x <= far.y && far.x <= far.z {
        0
    } else if far.y <= far.z {
        1
    } else {
        2
    };
    let t = far[axis];
    // Behind the start by more than rounding, or missing the box: not inside.
    let slack = 16.0 * t_min;
    if !(t.is_finite() && t > -slack && near.max_element() <= t + slack) {
        return None;
    }
    let mut n = Vec3::ZERO;
    n[axis] = d[axis].signum();
    // Far enough to leave the start's face, or right here through the next one.
    Some((if t > t_min { t } else { 0.0 }, n))
}

/// The outward normal of the face of `[-1, 1]³` that `p` lies on (its dominant axis).
fn cube_normal(p: Vec3) -> Vec3 {
    let a = p.abs();
    if a.x >= a.y && a.x >= a.z {
        Vec3::new(p.x.signum(), 0.0, 0.0)
    } else if a.y >= a.z {
        Vec3::new(0.0, p.y.signum(), 0.0)
    } else {
        Vec3::new(0.0, 0.0, p.z.signum())
    }
}

/// Translation, rotation and per-axis scale.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Transform {
    /// Where the unit shape's origin goes.
    pub translation: Vec3,
    /// Orientation.
    pub rotation: Quat,
    /// Per-axis scale, each > 0.
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform { translation: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3::ONE }
    }
}

/// The largest coordinate a position (or a probe's box) may have: f32 holds a millimetre
/// there, and ray–box and ray–sphere arithmetic squares distances.
pub const MAX_COORD: f32 = 1e5;
/// The smallest and largest scale on an axis, and the largest ratio between two axes:
/// past them the normal matrix and the inner paths lost precision (scales of 1e4 against
/// 1e-4 speckled on the CPU and in the ray tracer; from 1e15 the GPU drew garbage).
pub const SCALE_RANGE: (f32, f32) = (1e-3, 1e4);
/// See [`SCALE_RANGE`].
pub const MAX_SCALE_RATIO: f32 = 1e4;

impl Transform {
    /// Check that the translation is within [`MAX_COORD`], the rotation a finite non-zero
    /// quaternion and each scale within [`SCALE_RANGE`], no axis over [`MAX_SCALE_RATIO`]
    /// times another.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !self.translation.is_finite() || self.translation.abs().max_element() > MAX_COORD {
            return Err(ParamError::new("position", "finite, each coordinate within ±1e5", self.translation));
        }
        let q = self.rotation;
        if !q.is_finite() || q.length() < 1e-6 {
            return Err(ParamError::new("rotation", "a finite rotation", q));
        }
        let (lo, hi) = SCALE_RANGE;
        let s = self.scale;
        if !s.is_finite() || s.min_element() < lo || s.max_element() > hi {
            return Err(ParamError::new("scale", "from 1e-3 to 1e4 on each axis", s));
        }
        if s.max_element() > MAX_SCALE_RATIO * s.min_element() {
            return Err(ParamError::new("scale", "no axis over 1e4 times another", s));
        }
        Ok(())
    }

    /// Object-to-world.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }

    /// The matrix that takes object-space normals to world space: the inverse transpose
    /// of the upper 3×3.
    pub fn normal_matrix(&self) -> Mat3 {
        Mat3::from_mat4(self.matrix()).inverse().transpose()
    }
}

/// A shape placed in the world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneObject {
    /// What it is.
    pub shape: Shape,
    /// Where it is.
    pub transform: Transform,
}

impl SceneObject {
    /// The default placement of `shape`: a unit sphere, or a cube of half-size 0.75
    /// turned so that three faces show.
    pub fn new(shape: Shape) -> Self {
        let transform = match shape {
            Shape::Sphere | Shape::Model => Transform::default(),
            // A floor under the default unit sphere.
            Shape::Plane => Transform {
                translation: Vec3::new(0.0, -1.0, 0.0),
                scale: Vec3::splat(4.0),
                ..Transform::default()
            },
            Shape::Cube => Transform {
                scale: Vec3::splat(0.75),
                rotation: Quat::from_rotation_y(-0.35),
                ..Transform::default()
            },
        };
        SceneObject { shape, transform }
    }

    /// The nearest world-space hit of the ray `o + t·d` (`d` unit): the distance and the
    /// unit world normal. For many rays, [`SceneObject::prepare`] once instead. A model
    /// has no analytic surface: no hit.
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        self.prepare()?.intersect(o, d)
    }

    /// Precompute the matrices that intersection needs (`None` for the model).
    pub fn prepare(&self) -> Option<PreparedObject> {
        Some(PreparedObject {
            shape: self.shape.builtin()?,
            world_to_local: self.transform.matrix().inverse(),
            normal_matrix: self.transform.normal_matrix(),
        })
    }
}

/// A [`SceneObject`] with its inverse transform computed, ready for many rays.
#[derive(Clone, Copy, Debug)]
pub struct PreparedObject {
    shape: Builtin,
    world_to_local: Mat4,
    normal_matrix: Mat3,
}

impl PreparedObject {
    /// Where a ray inside leaves the object ([`Builtin::exit`]), in world space: the
    /// distance and the outward unit normal.
    #[inline]
    pub fn exit(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        let lo = self.world_to_local.transform_point3(o);
        let ld = self.world_to_local.transform_vector3(d);
        let (t, n_local) = self.shape.exit(lo, ld, 1e-4)?;
        Some((t, (self.normal_matrix * n_local).normalize()))
    }

    /// See [`SceneObject::intersect`].
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        self.intersect_within(o, d, 1e-4, f32::INFINITY)
    }

    /// The nearest hit with `t_min < t <= t_max`, as [`PreparedObject::intersect`]: for a
    /// primary ray, the clip range (where the near plane cuts the surface off, the
    /// surface behind it shows, as on a GPU).
    #[inline]
    pub fn intersect_within(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<(f32, Vec3)> {
        // The parameter t is the same in both spaces, since d is transformed linearly.
        let lo = self.world_to_local.transform_point3(o);
        let ld = self.world_to_local.transform_vector3(d);
        let (t, n_local) = self.shape.intersect(lo, ld, t_min.max(1e-4))?;
        (t <= t_max).then(|| (t, (self.normal_matrix * n_local).normalize()))
    }
}

/// An indexed triangle mesh with per-vertex normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates, one per position.
    pub uvs: Vec<[f32; 2]>,
    /// Triangle list, counter-clockwise from outside.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// A latitude-longitude sphere of radius 1 with `segments` around and `rings` from
    /// pole to pole. Normals are the exact sphere normals.
    pub fn uv_sphere(segments: u32, rings: u32) -> Mesh {
        let (segments, rings) = (segments.max(3), rings.max(2));
        let mut m = Mesh::default();
        for r in 0..=rings {
            let theta = std::f32::consts::PI * r as f32 / rings as f32;
            for s in 0..=segments {
                let phi = std::f32::consts::TAU * s as f32 / segments as f32;
                let p = [theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos()];
                m.positions.push(p);
                m.normals.push(p);
                m.uvs.push([s as f32 / segments as f32, r as f32 / rings as f32]);
            }
        }
        let row = segments + 1;
        for r in 0..rings {
            for s in 0..segments {
                let (a, b) = (r * row + s, (r + 1) * row + s);
                // Ring r is above ring r + 1; phi grows counter-clockwise seen from +Y.
                if r != 0 {
                    m.indices.extend([a, b, a + 1]);
                }
                if r != rings - 1 {
                    m.indices.extend([a + 1, b, b + 1]);
                }
            }
        }
        m
    }

    /// The cube `[-1, 1]³`, four vertices a face so that each face has its flat normal.
    pub fn cube() -> Mesh {
        let mut m = Mesh::default();
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                let mut n = [0.0f32; 3];
                n[axis] = sign;
                let n = Vec3::from_array(n);
                // Two tangents with t1 × t2 = n, so the corners run counter-clockwise.
                let t1 =
                    Vec3::from_array(std::array::from_fn(|k| if k == (axis + 1) % 3 { 1.0 } else { 0.0 }));
                let t2 = n.cross(t1);
                let base = m.positions.len() as u32;
                for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    m.positions.push((n + a * t1 + b * t2).to_array());
                    m.normals.push(n.to_array());
                    m.uvs.push([(a + 1.0) * 0.5, (1.0 - b) * 0.5]);
                }
                m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        m
    }

    /// The square `[-1, 1]²` at y = 0 facing +Y, two triangles (texture coordinates
    /// across it once).
    pub fn plane() -> Mesh {
        Mesh {
            positions: vec![[-1.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 0.0, -1.0]],
            normals: vec![[0.0, 1.0, 0.0]; 4],
            uvs: vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
            indices: vec![0, 1, 2, 0, 2, 3],
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_f32_cannot_hold_are_refused_with_the_range() {
        let with = |scale: Vec3, translation: Vec3| Transform { scale, translation, ..Transform::default() };
        assert!(with(Vec3::new(100.0, 1.0, 100.0), Vec3::new(0.0, -1.0, 0.0)).validate().is_ok());
        assert!(with(Vec3::splat(SCALE_RANGE.0), Vec3::splat(MAX_COORD)).validate().is_ok());
        for (scale, translation, said) in [
            (Vec3::new(1e4, 1e-4, 1.0), Vec3::ZERO, "from 1e-3 to 1e4"),
            (Vec3::new(1e15, 1.0, 1.0), Vec3::ZERO, "from 1e-3 to 1e4"),
            (Vec3::new(1e4, 1e-1, 1.0), Vec3::ZERO, "no axis over 1e4 times another"),
            (Vec3::ONE, Vec3::new(3e38, 0.0, 0.0), "within ±1e5"),
        ] {
            let e = with(scale, translation).validate().unwrap_err().to_string();
            assert!(e.contains(said), "{e}");
        }
        assert_eq!(MAX_COORD, 1e5);
        assert_eq!((SCALE_RANGE, MAX_SCALE_RATIO), ((1e-3, 1e4), 1e4), "the messages say these");
    }

    fn check_mesh_matches_shape(shape: Builtin) {
        let mesh = shape.mesh();
        assert_eq!(mesh.positions.len(), mesh.normals.len());
        assert_eq!(mesh.positions.len(), mesh.uvs.len());
        assert!(mesh.uvs.iter().flatten().all(|t| (0.0..=1.0).contains(t)));
        assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()));
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            let (p, n) = (Vec3::from_array(*p), Vec3::from_array(*n));
            assert!((n.length() - 1.0).abs() < 1e-5);
            // Cube vertices sit on edges, where a ray along the face plane is ambiguous:
            // nudge them into their face (keeping p·n = 1).
            let p = if shape == Builtin::Cube { p * 0.999 + n * 0.001 } else { p };
            // A ray from just outside the vertex, straight in, hits the analytic surface
            // at the vertex with the same normal.
            let (t, na) = shape.intersect(p + n * 0.5, -n, 0.0).expect("hit");
            assert!((t - 0.5).abs() < 1e-4, "{shape:?} {p} t={t}");
            if shape == Builtin::Sphere {
                assert!((na - n).length() < 1e-5);
            } else {
                // At the cube's edges the dominant-axis rule may pick the other face.
                assert!(na.dot(n) >= 0.0);
            }
        }
        // Every triangle winds counter-clockwise seen from outside.
        for tri in mesh.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from_array(mesh.positions[tri[k] as usize]));
            let area = (b - a).cross(c - a);
            let centroid = (a + b + c) / 3.0;
            assert!(area.dot(centroid) > 0.0, "{shape:?} triangle {tri:?} winds clockwise");
        }
    }

    #[test]
    fn meshes_match_analytic_shapes() {
        check_mesh_matches_shape(Builtin::Sphere);
        check_mesh_matches_shape(Builtin::Cube);
        assert_eq!(Builtin::Cube.mesh().triangle_count(), 12);
        assert_eq!(Mesh::uv_sphere(8, 4).triangle_count(), 8 * 4 * 2 - 2 * 8);
    }

    #[test]
    fn transformed_intersection() {
        let obj = SceneObject {
            shape: Shape::Sphere,
            transform: Transform {
                translation: Vec3::new(0.0, 0.0, -5.0),
                scale: Vec3::splat(2.0),
                ..Transform::default()
            },
        };
        let (t, n) = obj.intersect(Vec3::ZERO, Vec3::NEG_Z).unwrap();
        assert!((t - 3.0).abs() < 1e-5);
        assert!((n - Vec3::Z).length() < 1e-5);
        assert!(obj.intersect(Vec3::ZERO, Vec3::Z).is_none());
        assert!(obj.intersect(Vec3::new(0.0, 2.5, 0.0), Vec3::NEG_Z).is_none());

        // A rotated, non-uniformly scaled cube: the normal stays perpendicular to the face.
        let cube = SceneObject {
            shape: Shape::Cube,
            transform: Transform {
                rotation: Quat::from_rotation_y(0.5),
                scale: Vec3::new(1.0, 2.0, 0.5),
                ..Transform::default()
            },
        };
        let (_, n) = cube.intersect(Vec3::new(0.0, 5.0, 0.0), Vec3::NEG_Y).unwrap();
        assert!((n - Vec3::Y).length() < 1e-5);
        let (t, n) = cube.intersect(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z).unwrap();
        let expect = Quat::from_rotation_y(0.5) * Vec3::Z;
        assert!((n - expect).length() < 1e-4, "{n}");
        assert!(t > 4.0 && t < 5.0);
    }

    #[test]
    fn rays_from_inside_hit_the_far_side() {
        let (t, _) = Builtin::Sphere.intersect(Vec3::ZERO, Vec3::X, 1e-4).unwrap();
        assert!((t - 1.0).abs() < 1e-6);
        let (t, n) = Builtin::Cube.intersect(Vec3::ZERO, Vec3::NEG_Y, 1e-4).unwrap();
        assert!((t - 1.0).abs() < 1e-6 && n == Vec3::NEG_Y);
    }
}
