//! glTF 2.0 models as the reflective object.
//!
//! A `.gltf` (with external `.bin` and image files, or embedded `data:` URIs) or a `.glb`
//! becomes a [`Model`]: the triangle primitives of the default scene (or the first), with
//! the node hierarchy's transforms baked into positions and normals, and each
//! primitive's base colour factor, base colour texture (with its UVs) and metallic
//! factor. Skins, morph targets and animations are ignored: the model shows its rest pose.
//!
//! **Untrusted input.** JSON structure and references are validated by the `gltf` crate;
//! everything that touches bytes is checked here, before anything is allocated or read:
//!
//! - a URI must be a `data:` URI or a relative path that stays inside the model's folder
//!   (no absolute paths, no `..`, no other scheme, and no symbolic link out of it);
//! - buffer lengths, accessor offsets, strides and counts are checked against the bytes
//!   actually present, and against caps on total size and vertex count;
//! - every index must name an existing vertex;
//! - node hierarchies are walked with a depth limit and a visited set, so a cycle cannot
//!   hang the loader; images decode under the image crate's limits.
//!
//! **Normals.** Where a primitive has none, smooth normals are computed: each vertex gets
//! the sum of the (area-weighted) normals of the triangles that use it, shared between
//! vertices at exactly the same position, so an unindexed mesh is smooth too.
//!
//! **F0.** A metal's F0 is its base colour, a dielectric's about 0.04; envmap's F0 is a
//! single number, so the metallic factor `m` suggests `F0 = 0.04 + 0.96·m` (glTF's
//! `mix(0.04, baseColor, m)` with a white base). The user's F0 replaces it when set.
//!
//! The rooms: `glb` (the container), `uri` (where bytes come from, security-critical),
//! `accessors` (typed reads, all bounds checked first), `normals` and `textures`;
//! this file holds the types and the walk of the scene graph.

mod accessors;
mod glb;
mod normals;
mod textures;
mod uri;

pub use normals::smooth_normals;
pub use uri::safe_relative;

use accessors::{read_primitive, read_uvs};
use glb::split_glb;
use textures::read_texture;
use uri::{Files, read_uri};

use crate::load::{Decoded, LoadOptions, decode_image_bytes};
use glam::{Mat3, Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use std::collections::{HashMap, HashSet};
use std::path::{Component, Path, PathBuf};

/// Why a model could not be loaded. Every message names the file.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct ModelError {
    /// The model file (or the referenced file at fault).
    pub path: PathBuf,
    /// What is wrong, in one line.
    pub message: String,
}

fn err(path: &Path, message: impl Into<String>) -> ModelError {
    ModelError { path: path.to_path_buf(), message: message.into() }
}

/// Caps that keep a hostile file from exhausting memory.
#[derive(Clone, Debug)]
pub struct ModelLimits {
    /// Largest model file, and largest buffer, in bytes.
    pub max_bytes: u64,
    /// Most vertices over all primitives.
    pub max_vertices: usize,
    /// Most triangles over all primitives.
    pub max_triangles: usize,
    /// Deepest node hierarchy.
    pub max_depth: usize,
    /// Limits for decoding textures.
    pub images: LoadOptions,
}

impl Default for ModelLimits {
    fn default() -> Self {
        ModelLimits {
            max_bytes: 512 << 20,
            max_vertices: 20_000_000,
            max_triangles: 20_000_000,
            max_depth: 128,
            images: LoadOptions { max_dimension: 8192, max_alloc: 256 << 20, ..LoadOptions::default() },
        }
    }
}

/// A primitive's material, as far as envmap uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelMaterial {
    /// Linear RGBA base colour factor.
    pub base_color: [f32; 4],
    /// Index into [`Model::textures`] of the base colour texture.
    pub texture: Option<usize>,
    /// Metallic factor in [0, 1].
    pub metallic: f32,
}

impl Default for ModelMaterial {
    fn default() -> Self {
        // glTF's default material: white, fully metallic (spec 3.9.2).
        ModelMaterial { base_color: [1.0; 4], texture: None, metallic: 1.0 }
    }
}

impl ModelMaterial {
    /// The F0 this material's metallic factor suggests: `0.04 + 0.96·metallic`.
    pub fn suggested_f0(&self) -> f32 {
        0.04 + 0.96 * self.metallic.clamp(0.0, 1.0)
    }
}

/// How a texture repeats outside [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// Repeat.
    Repeat,
    /// Mirror every other repeat.
    MirroredRepeat,
    /// Clamp to the edge.
    ClampToEdge,
}

/// A decoded base colour texture (8-bit sRGB) and its wrap modes.
#[derive(Clone, Debug)]
pub struct ModelTexture {
    /// The image.
    pub image: image::RgbaImage,
    /// Wrap in u and v.
    pub wrap: [Wrap; 2],
}

/// One triangle primitive, in model (scene) space.
#[derive(Clone, Debug, Default)]
pub struct ModelPrimitive {
    /// Positions, node transforms applied.
    pub positions: Vec<[f32; 3]>,
    /// Unit normals, node transforms applied.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates of the base colour texture (zero where there are none).
    pub uvs: Vec<[f32; 2]>,
    /// Triangle list.
    pub indices: Vec<u32>,
    /// Material.
    pub material: ModelMaterial,
}

/// A loaded glTF model.
#[derive(Clone, Debug)]
pub struct Model {
    /// Where it came from.
    pub label: String,
    /// Its triangle primitives.
    pub primitives: Vec<ModelPrimitive>,
    /// Base colour textures.
    pub textures: Vec<ModelTexture>,
    /// Axis-aligned bounds, min and max.
    pub bounds: (Vec3, Vec3),
    /// Things skipped (non-triangle primitives, unsupported features), one line each.
    pub warnings: Vec<String>,
}

impl Model {
    /// Vertices over all primitives.
    pub fn vertex_count(&self) -> usize {
        self.primitives.iter().map(|p| p.positions.len()).sum()
    }

    /// Triangles over all primitives.
    pub fn triangle_count(&self) -> usize {
        self.primitives.iter().map(|p| p.indices.len() / 3).sum()
    }

    /// Centre of the bounds.
    pub fn center(&self) -> Vec3 {
        (self.bounds.0 + self.bounds.1) * 0.5
    }

    /// Radius of the sphere around the bounds (at least a tiny positive number).
    pub fn radius(&self) -> f32 {
        ((self.bounds.1 - self.bounds.0).length() * 0.5).max(1e-6)
    }

    /// The F0 the materials suggest: the suggestion of the material covering the most
    /// triangles.
    pub fn suggested_f0(&self) -> f32 {
        self.primitives
            .iter()
            .max_by_key(|p| p.indices.len())
            .map_or(ModelMaterial::default().suggested_f0(), |p| p.material.suggested_f0())
    }
}

/// Load a `.gltf` or `.glb` file.
pub fn load_model(path: &Path, limits: &ModelLimits) -> Result<Model, ModelError> {
    let meta = std::fs::metadata(path).map_err(|e| err(path, e.to_string()))?;
    if meta.len() > limits.max_bytes {
        return Err(err(
            path,
            format!("file is {} bytes, over the limit of {}", meta.len(), limits.max_bytes),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| err(path, e.to_string()))?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    load(path, &bytes, Files::Dir(dir), limits)
}

/// Load a model held in memory (a file picked or dropped in the browser). Only embedded
/// data can be used: a `.glb`, or a `.gltf` whose buffers and images are `data:` URIs.
pub fn load_model_bytes(name: &str, bytes: &[u8], limits: &ModelLimits) -> Result<Model, ModelError> {
    let path = Path::new(name);
    if bytes.len() as u64 > limits.max_bytes {
        return Err(err(
            path,
            format!("file is {} bytes, over the limit of {}", bytes.len(), limits.max_bytes),
        ));
    }
    load(path, bytes, Files::None, limits)
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Parse and validate the JSON. Indices that the `gltf` crate's own validation would
/// dereference unchecked are checked first.
fn parse_document(path: &Path, json: &[u8]) -> Result<gltf::Document, ModelError> {
    let bad = |m: String| err(path, format!("not valid glTF: {}", one_line(&m)));
    let root: gltf::json::Root = gltf::json::deserialize::from_slice(json).map_err(|e| bad(e.to_string()))?;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    return Err(bad(format!(
                        "mesh {m} primitive {p}: attribute {semantic:?} names accessor {} of {}",
                        index.value(),
                        root.accessors.len()
                    )));
                }
            }
        }
    }
    gltf::Document::from_json(root).map_err(|e| bad(e.to_string()))
}

fn load(path: &Path, bytes: &[u8], files: Files<'_>, limits: &ModelLimits) -> Result<Model, ModelError> {
    let (json, blob) = if bytes.starts_with(b"glTF") { split_glb(path, bytes)? } else { (bytes, None) };
    let gltf = parse_document(path, json)?;
    let mut warnings = Vec::new();
    for ext in gltf.extensions_required() {
        warnings.push(format!("required extension {ext} is not supported; the model may look wrong"));
    }

    let scene = gltf.default_scene().or_else(|| gltf.scenes().next());
    let roots: Vec<gltf::Node> = match &scene {
        Some(s) => s.nodes().collect(),
        // No scene: every node that is nobody's child is a root.
        None => {
            let children: HashSet<usize> =
                gltf.nodes().flat_map(|n| n.children().map(|c| c.index())).collect();
            gltf.nodes().filter(|n| !children.contains(&n.index())).collect()
        }
    };

    // Pass 1: walk the hierarchy, collecting the triangle primitives to draw.
    let mut draws: Vec<(Mat4, gltf::Primitive)> = Vec::new();
    let mut visited = HashSet::new();
    let mut stack: Vec<(gltf::Node, Mat4, usize)> =
        roots.into_iter().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > limits.max_depth {
            return Err(err(path, format!("node hierarchy deeper than {}", limits.max_depth)));
        }
        if !visited.insert(node.index()) {
            // A node reached twice is a cycle or a shared child, both invalid in glTF.
            return Err(err(path, format!("node {} appears more than once in the hierarchy", node.index())));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        if !local.is_finite() {
            return Err(err(path, format!("node {} has a non-finite transform", node.index())));
        }
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                if prim.mode() == gltf::mesh::Mode::Triangles {
                    draws.push((world, prim));
                } else {
                    warnings.push(format!(
                        "mesh {} primitive {}: {:?} primitives are skipped, only triangles are drawn",
                        mesh.index(),
                        prim.index(),
                        prim.mode()
                    ));
                }
            }
        }
        for child in node.children() {
            stack.push((child, world, depth + 1));
        }
    }
    if draws.is_empty() {
        return Err(err(path, "the scene has no triangles to draw"));
    }

    // The buffers those primitives use (and only those: unused placeholders are fine).
    let mut needed = HashSet::new();
    for (_, prim) in &draws {
        let pbr = prim.material().pbr_metallic_roughness();
        let texcoord = pbr.base_color_texture().map(|t| gltf::Semantic::TexCoords(t.tex_coord()));
        let accessors = [Some(gltf::Semantic::Positions), Some(gltf::Semantic::Normals), texcoord]
            .into_iter()
            .flatten()
            .filter_map(|s| prim.get(&s))
            .chain(prim.indices());
        for a in accessors {
            if let Some(v) = a.view() {
                needed.insert(v.buffer().index());
            }
        }
        if let Some(t) = pbr.base_color_texture()
            && let gltf::image::Source::View { view, .. } = t.texture().source().source()
        {
            needed.insert(view.buffer().index());
        }
    }
    // Each checked against its declared length and the caps before it is read.
    let mut total = 0u64;
    let mut buffers: Vec<Option<Vec<u8>>> = vec![None; gltf.buffers().len()];
    for buffer in gltf.buffers().filter(|b| needed.contains(&b.index())) {
        let want = buffer.length() as u64;
        total += want;
        if want > limits.max_bytes || total > limits.max_bytes {
            return Err(err(
                path,
                format!("buffer {} declares {want} bytes, over the limit", buffer.index()),
            ));
        }
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => {
                let blob = blob.ok_or_else(|| err(path, "a buffer refers to a missing GLB binary chunk"))?;
                blob.to_vec()
            }
            gltf::buffer::Source::Uri(uri) => read_uri(path, &files, uri, limits.max_bytes)?,
        };
        if (data.len() as u64) < want {
            return Err(err(
                path,
                format!("buffer {} declares {want} bytes but holds {}", buffer.index(), data.len()),
            ));
        }
        buffers[buffer.index()] = Some(data);
    }

    // Pass 2: read them.
    let mut textures: Vec<ModelTexture> = Vec::new();
    let mut texture_slots: HashMap<usize, usize> = HashMap::new();
    let mut primitives = Vec::new();
    let mut counts = (0usize, 0usize);
    for (world, prim) in &draws {
        let mesh = prim.index();
        let Some(mut p) = read_primitive(path, &buffers, prim, *world, limits, &mut counts)? else {
            warnings.push(format!("primitive {mesh} has no positions; skipped"));
            continue;
        };
        if p.indices.is_empty() {
            // Fewer than three indices: nothing to draw (and an empty index buffer, which
            // a GPU cannot bind).
            warnings.push(format!("primitive {mesh} has no whole triangle; skipped"));
            continue;
        }
        let pbr = prim.material().pbr_metallic_roughness();
        p.material.base_color = pbr.base_color_factor();
        p.material.metallic = pbr.metallic_factor();
        if let Some(info) = pbr.base_color_texture() {
            let tex = info.texture();
            let slot = match texture_slots.get(&tex.index()) {
                Some(s) => Some(*s),
                None => match read_texture(path, &buffers, &files, &tex, limits) {
                    Ok(t) => {
                        textures.push(t);
                        texture_slots.insert(tex.index(), textures.len() - 1);
                        Some(textures.len() - 1)
                    }
                    Err(e) => {
                        warnings.push(format!(
                            "base colour texture {}: {}; drawn without it",
                            tex.index(),
                            e.message
                        ));
                        None
                    }
                },
            };
            if slot.is_some() {
                p.uvs = read_uvs(path, &buffers, prim, info.tex_coord(), p.positions.len())?;
            }
            p.material.texture = slot;
        }
        primitives.push(p);
    }
    if primitives.is_empty() {
        return Err(err(path, "the scene has no triangles with positions to draw"));
    }
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for p in &primitives {
        for v in &p.positions {
            lo = lo.min(Vec3::from_array(*v));
            hi = hi.max(Vec3::from_array(*v));
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(err(path, "vertex positions are not finite"));
    }
    Ok(Model { label: path.display().to_string(), primitives, textures, bounds: (lo, hi), warnings })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uri_rules() {
        assert!(safe_relative("mesh.bin").is_ok());
        assert!(safe_relative("sub/dir/mesh%20data.bin").is_ok());
        assert_eq!(safe_relative("a%20b.bin").unwrap(), PathBuf::from("a b.bin"));
        for bad in [
            "../secret.bin",
            "sub/../../x.bin",
            "%2e%2e/x.bin",
            "/etc/passwd",
            "\\\\server\\share\\x.bin",
            "file:///etc/passwd",
            "http://example.com/x.bin",
            "C:/Windows/x.bin",
            "",
        ] {
            assert!(safe_relative(bad).is_err(), "{bad} must be refused");
        }
    }

    #[test]
    fn smooth_normals_are_shared_across_unindexed_triangles() {
        // Two triangles of a roof, unindexed: the ridge vertices get the average.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
            [1.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 1.0, 1.0],
        ];
        let n = smooth_normals(&p, &[0, 1, 2, 3, 4, 5]);
        assert_eq!(n[1], n[3]);
        assert_eq!(n[2], n[5]);
        // The two face normals are (1, −1, 1) and (−1, −1, −1), of equal area.
        assert!((Vec3::from_array(n[1]) - Vec3::NEG_Y).length() < 1e-6, "{:?}", n[1]);
        assert!((Vec3::from_array(n[0]).length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn metallic_suggests_f0() {
        let m = ModelMaterial { metallic: 0.0, ..Default::default() };
        assert_eq!(m.suggested_f0(), 0.04);
        let m = ModelMaterial { metallic: 1.0, ..Default::default() };
        assert_eq!(m.suggested_f0(), 1.0);
    }
}
