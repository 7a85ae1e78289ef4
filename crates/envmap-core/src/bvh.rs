//! A bounding-volume hierarchy over a glTF model's triangles, for the ray tracer.
//!
//! The model is placed in the world once (its transform applied to positions and normals),
//! its triangles sorted into a binary tree of axis-aligned boxes split at the middle of the
//! longest axis of their centroids, four triangles or fewer a leaf, and rays walk the tree
//! near child first. A hit gives what shading needs as the GPU has it: the normal
//! interpolated from the vertex normals, and the base colour (the factor times the texture
//! at the interpolated texture coordinates, bilinear) and F0 of the primitive's material.

use crate::geometry::Transform;
use crate::model::{Model, ModelMaterial, ModelTexture, Wrap};
use glam::{Vec2, Vec3};

/// Triangles a leaf holds at most.
const LEAF: usize = 4;

/// One triangle, in the world.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    p: [Vec3; 3],
    n: [Vec3; 3],
    uv: [Vec2; 3],
    material: u32,
    // Its material is not double-sided: a ray meets its front face only.
    front_only: bool,
}

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    // A leaf: triangles first..first + count; else children at first and first + 1.
    first: u32,
    count: u32,
}

/// A model's triangles in the world, ready for rays.
#[derive(Clone, Debug)]
pub struct MeshBvh {
    triangles: Vec<Triangle>,
    nodes: Vec<Node>,
    materials: Vec<ModelMaterial>,
    textures: Vec<ModelTexture>,
}

/// Where a ray meets the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshHit {
    /// Distance along the ray.
    pub t: f32,
    /// Unit normal, interpolated, turned to the side the ray comes from by the
    /// triangle's own facing (as a GPU's `front_facing` does: near a silhouette an
    /// interpolated normal can lean away from the eye on a face that looks at it).
    pub normal: Vec3,
    /// Linear base colour there: the material's factor times its texture.
    pub base_color: Vec3,
    /// The F0 the material's metallic factor suggests.
    pub f0: f32,
}

impl MeshBvh {
    /// Place `model` by `transform` and build the tree.
    pub fn build(model: &Model, transform: &Transform) -> MeshBvh {
        let m = transform.matrix();
        let nm = transform.normal_matrix();
        let mut triangles = Vec::with_capacity(model.triangle_count());
        for (k, prim) in model.primitives.iter().enumerate() {
            let at = |i: u32| {
                let i = i as usize;
                let p =
                    prim.positions.get(i).map_or(Vec3::ZERO, |v| m.transform_point3(Vec3::from_array(*v)));
                let n =
                    prim.normals.get(i).map_or(Vec3::Y, |v| (nm * Vec3::from_array(*v)).normalize_or_zero());
                let uv = prim.uvs.get(i).map_or(Vec2::ZERO, |v| Vec2::from_array(*v));
                (p, n, uv)
            };
            for tri in prim.indices.chunks_exact(3) {
                let v = [at(tri[0]), at(tri[1]), at(tri[2])];
                triangles.push(Triangle {
                    p: v.map(|x| x.0),
                    n: v.map(|x| x.1),
                    uv: v.map(|x| x.2),
                    material: k as u32,
                    front_only: !prim.material.double_sided,
                });
            }
        }
        let mut bvh = MeshBvh {
            triangles,
            nodes: Vec::new(),
            materials: model.primitives.iter().map(|p| p.material).collect(),
            textures: model.textures.clone(),
        };
        let n = bvh.triangles.len();
        bvh.nodes.push(Node { lo: Vec3::ZERO, hi: Vec3::ZERO, first: 0, count: n as u32 });
        bvh.split(0);
        bvh
    }

    /// Bound node `i`'s triangles, and split it if it holds more than a leaf's.
    fn split(&mut self, i: usize) {
        let Node { first, count, .. } = self.nodes[i];
        let range = first as usize..(first + count) as usize;
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let (mut clo, mut chi) = (lo, hi);
        for t in &self.triangles[range.clone()] {
            for p in t.p {
                (lo, hi) = (lo.min(p), hi.max(p));
            }
            let c = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
            (clo, chi) = (clo.min(c), chi.max(c));
        }
        (self.nodes[i].lo, self.nodes[i].hi) = (lo, hi);
        if (count as usize) <= LEAF {
            return;
        }
        let extent = chi - clo;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = 0.5 * (clo[axis] + chi[axis]);
        let slice = &mut self.triangles[range];
        let centre = |t: &Triangle| (t.p[0][axis] + t.p[1][axis] + t.p[2][axis]) / 3.0;
        // Partition about the middle; all on one side (equal centroids): halve by count.
        let mut left = 0;
        for k in 0..slice.len() {
            if centre(&slice[k]) < mid {
                slice.swap(k, left);
                left += 1;
            }
        }
        if left == 0 || left == slice.len() {
            left = slice.len() / 2;
        }
        let child = self.nodes.len() as u32;
        self.nodes.push(Node { lo, hi, first, count: left as u32 });
        self.nodes.push(Node { lo, hi, first: first + left as u32, count: count - left as u32 });
        (self.nodes[i].first, self.nodes[i].count) = (child, 0);
        self.split(child as usize);
        self.split(child as usize + 1);
    }

    /// Triangles in the tree.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The nearest hit with `t_min < t <= t_max` of the ray `o + t·d`.
    pub fn intersect(&self, o: Vec3, d: Vec3, t_min: f32, t_max: f32) -> Option<MeshHit> {
        if self.triangles.is_empty() {
            return None;
        }
        let inv = d.recip();
        let mut best: Option<(f32, usize, f32, f32)> = None;
        // A fixed stack: no allocation a ray (the tree's depth stays far below 64 for any
        // model the loader accepts; deeper nodes would be skipped, not overrun).
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let i = stack[top] as usize;
            let node = self.nodes[i];
            let limit = best.map_or(t_max, |b| b.0);
            let (ta, tb) = ((node.lo - o) * inv, (node.hi - o) * inv);
            let (near, far) = (ta.min(tb).max_element(), ta.max(tb).min_element());
            // NaN (a ray along a box's face) is not a miss here: test what is inside.
            if near > far || far < t_min || near > limit {
                continue;
            }
            if node.count == 0 {
                // The nearer child last, so that it is walked first.
                let (a, b) = (node.first as usize, node.first as usize + 1);
                let entry = |k: usize| {
                    let n = self.nodes[k];
                    ((n.lo + n.hi) * 0.5 - o).dot(d)
                };
                let (first, second) = if entry(a) <= entry(b) { (b, a) } else { (a, b) };
                if top + 2 <= stack.len() {
                    stack[top] = first as u32;
                    stack[top + 1] = second as u32;
                    top += 2;
                }
                continue;
            }
            for k in node.first as usize..(node.first + node.count) as usize {
                let tri = &self.triangles[k];
                if let Some((t, u, v)) = moller_trumbore(&tri.p, o, d, tri.front_only)
                    && t > t_min
                    && t <= best.map_or(t_max, |b| b.0)
                {
                    best = Some((t, k, u, v));
                }
            }
        }
        let (t, k, u, v) = best?;
        let tri = &self.triangles[k];
        let w = 1.0 - u - v;
        let geometric = (tri.p[1] - tri.p[0]).cross(tri.p[2] - tri.p[0]).normalize_or_zero();
        let normal = (tri.n[0] * w + tri.n[1] * u + tri.n[2] * v).normalize_or_zero();
        let normal = if normal == Vec3::ZERO { geometric } else { normal };
        // A GPU flips by the winding it sees; a model's normals agree with its winding.
        let normal = if geometric.dot(d) > 0.0 { -normal } else { normal };
        let uv = tri.uv[0] * w + tri.uv[1] * u + tri.uv[2] * v;
        let material = &self.materials[tri.material as usize];
        let factor = Vec3::new(material.base_color[0], material.base_color[1], material.base_color[2]);
        let texel = material.texture.and_then(|i| self.textures.get(i)).map_or(Vec3::ONE, |t| sample(t, uv));
        Some(MeshHit { t, normal, base_color: factor * texel, f0: material.suggested_f0() })
    }
}

/// The ray's distance and barycentrics (u for p1, v for p2) where it meets the triangle;
/// with `front_only`, only where it meets the counter-clockwise face.
fn moller_trumbore(p: &[Vec3; 3], o: Vec3, d: Vec3, front_only: bool) -> Option<(f32, f32, f32)> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let q = d.cross(e2);
    // det = -d·(e1 × e2): positive where the ray meets the front face.
    let det = e1.dot(q);
    if det.abs() < 1e-12 || (front_only && det < 0.0) {
        return None;
    }
    let s = o - p[0];
    let u = s.dot(q) / det;
    let r = s.cross(e1);
    let v = d.dot(r) / det;
    if u < 0.0 || v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(r) / det, u, v))
}

/// Bilinear lookup of an sRGB texture at `uv`, as linear RGB.
fn sample(t: &ModelTexture, uv: Vec2) -> Vec3 {
    let (w, h) = t.image.dimensions();
    let wrap = |x: f32, mode: Wrap| match mode {
        Wrap::Repeat => x.rem_euclid(1.0),
        Wrap::MirroredRepeat => {
            let m = x.rem_euclid(2.0);
            if m > 1.0 { 2.0 - m } else { m }
        }
        Wrap::ClampToEdge => x.clamp(0.0, 1.0),
    };
    let (x, y) = (wrap(uv.x, t.wrap[0]) * w as f32 - 0.5, wrap(uv.y, t.wrap[1]) * h as f32 - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |xi: f32, yi: f32| {
        let xi = (xi as i64).clamp(0, w as i64 - 1) as u32;
        let yi = (yi as i64).clamp(0, h as i64 - 1) as u32;
        let p = t.image.get_pixel(xi, yi).0;
        Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32).map(|c| crate::color::srgb_to_linear(c / 255.0))
    };
    let top = texel(x0, y0) * (1.0 - fx) + texel(x0 + 1.0, y0) * fx;
    let bottom = texel(x0, y0 + 1.0) * (1.0 - fx) + texel(x0 + 1.0, y0 + 1.0) * fx;
    top * (1.0 - fy) + bottom * fy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tree_finds_what_every_triangle_finds() {
        // A real model, placed off the origin: the tree's nearest hit is the brute-force
        // one, for rays from all around.
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf/Fox/Fox.glb");
        let model = crate::model::load_model(&path, &Default::default()).unwrap();
        let transform = Transform {
            translation: Vec3::new(1.0, 0.5, -2.0),
            scale: Vec3::splat(0.02),
            ..Default::default()
        };
        let bvh = MeshBvh::build(&model, &transform);
        assert_eq!(bvh.triangle_count(), model.triangle_count());
        let world_to_model = transform.matrix().inverse();
        let centre = transform.matrix().transform_point3(model.center());
        let mut hits = 0;
        for k in 0..400 {
            let y = 1.0 - 2.0 * (k as f32 + 0.5) / 400.0;
            let phi = k as f32 * 2.399_963;
            let r = (1.0 - y * y).sqrt();
            let from = centre + Vec3::new(r * phi.cos(), y, r * phi.sin()) * 5.0;
            let d = (centre + Vec3::new(0.3 * phi.sin(), 0.2 * y, 0.0) - from).normalize();
            let got = bvh.intersect(from, d, 0.0, f32::INFINITY).map(|h| h.t);
            // The brute force works in model space: the same t along the transformed ray.
            let lo = world_to_model.transform_point3(from);
            let ld = world_to_model.transform_vector3(d);
            let want = model.intersect(lo, ld).map(|(t, _)| t);
            match (got, want) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() < 1e-3 * b.max(1.0), "ray {k}: {a} vs {b}");
                    hits += 1;
                }
                (None, None) => {}
                other => panic!("ray {k}: {other:?}"),
            }
        }
        assert!(hits > 100, "{hits} rays hit the fox");
    }

    /// A unit quad in the z = 0 plane, counter-clockwise seen from +z.
    pub(crate) fn quad(double_sided: bool) -> Model {
        let material = crate::model::ModelMaterial { double_sided, ..Default::default() };
        let primitive = crate::model::ModelPrimitive {
            positions: vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 4],
            uvs: vec![[0.0; 2]; 4],
            indices: vec![0, 1, 2, 0, 2, 3],
            material,
        };
        Model {
            label: "quad".into(),
            primitives: vec![primitive],
            textures: Vec::new(),
            bounds: (Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)),
            warnings: Vec::new(),
        }
    }

    #[test]
    fn a_single_sided_material_shows_its_front_face_only() {
        let front = (Vec3::new(0.2, 0.1, 3.0), Vec3::NEG_Z);
        let back = (Vec3::new(0.2, 0.1, -3.0), Vec3::Z);
        for double_sided in [false, true] {
            let model = quad(double_sided);
            let bvh = MeshBvh::build(&model, &Transform::default());
            let hit = |(o, d): (Vec3, Vec3)| bvh.intersect(o, d, 0.0, f32::INFINITY);
            let from_front = hit(front).expect("the front face is always met");
            assert!((from_front.t - 3.0).abs() < 1e-5 && from_front.normal.z > 0.99, "{from_front:?}");
            // The inspector's brute force agrees.
            assert!(model.intersect(front.0, front.1).is_some());
            match hit(back) {
                Some(h) => {
                    assert!(double_sided, "a single-sided quad met from behind: {h:?}");
                    // Turned towards the ray, as a GPU's front_facing turns it.
                    assert!((h.t - 3.0).abs() < 1e-5 && h.normal.z < -0.99, "{h:?}");
                }
                None => assert!(!double_sided, "a double-sided quad missed from behind"),
            }
            assert_eq!(model.intersect(back.0, back.1).is_some(), double_sided);
        }
    }
}
