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
mod materials;
mod normals;
pub mod placed;
mod textures;
mod uri;

pub use normals::smooth_normals;
pub use uri::safe_relative;

use accessors::{read_primitive, read_uvs};
use glb::split_glb;
use materials::{finite_or, sanitize_factor, transmission_of, with_sampler};
use textures::{read_texture, wrap_of};
use uri::{Files, Take, read_uri};

use crate::load::{Cancel, Decoded, LoadOptions, format_bytes, open_regular, read_header_bytes};
use glam::{Mat3, Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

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
    /// Most bytes the load may hold at once: the file, its buffers, the vertex data made
    /// from them and the decoded textures, all counted before they are allocated.
    pub memory_budget: u64,
    /// Most vertices over all primitives.
    pub max_vertices: usize,
    /// Most triangles over all primitives.
    pub max_triangles: usize,
    /// Deepest node hierarchy.
    pub max_depth: usize,
    /// Largest texture width or height.
    pub max_texture_dimension: u32,
    /// Raised by a newer request to stop this load at its next checkpoint.
    pub cancel: Option<Cancel>,
}

impl Default for ModelLimits {
    fn default() -> Self {
        ModelLimits {
            memory_budget: crate::load::DEFAULT_MEMORY_BUDGET,
            max_vertices: 20_000_000,
            max_triangles: 20_000_000,
            max_depth: 128,
            max_texture_dimension: 8192,
            cancel: None,
        }
    }
}

/// What a load has taken of its memory budget so far.
pub(super) struct Spent<'l> {
    limits: &'l ModelLimits,
    bytes: u64,
}

impl Spent<'_> {
    /// Count `bytes` more for `what`, or say that they do not fit.
    pub fn reserve(&mut self, path: &Path, bytes: u64, what: &str) -> Result<(), ModelError> {
        let total = self.bytes.saturating_add(bytes);
        if total > self.limits.memory_budget {
            return Err(err(
                path,
                format!(
                    "{what} needs {}, which with the {} already loaded is over the memory budget of {}; \
                     raise it with --memory-budget",
                    format_bytes(bytes),
                    format_bytes(self.bytes),
                    format_bytes(self.limits.memory_budget)
                ),
            ));
        }
        self.bytes = total;
        Ok(())
    }

    /// A checkpoint: an error once a newer request has cancelled the load.
    pub fn checkpoint(&self, path: &Path) -> Result<(), ModelError> {
        match &self.limits.cancel {
            Some(c) if c.is_cancelled() => Err(err(path, "cancelled by a newer request")),
            _ => Ok(()),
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
    /// Light through the material, from `KHR_materials_transmission` (with
    /// `KHR_materials_ior`, `KHR_materials_volume` and `KHR_materials_dispersion`);
    /// `None`: opaque.
    pub transmission: Option<crate::material::Transmission>,
    /// glTF's `doubleSided`. When false, only front faces show (counter-clockwise in the
    /// world, which the loader keeps through mirroring transforms): back faces are left
    /// out by the GPU, the ray tracer and the inspector alike.
    pub double_sided: bool,
}

impl Default for ModelMaterial {
    fn default() -> Self {
        // glTF's default material: white, fully metallic, single-sided (spec 3.9.2, 3.9.5).
        ModelMaterial {
            base_color: [1.0; 4],
            texture: None,
            metallic: 1.0,
            transmission: None,
            double_sided: false,
        }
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
    /// The image, shared by the textures that name it.
    pub image: Arc<image::RgbaImage>,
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

    /// The nearest triangle a ray meets (Möller–Trumbore over every triangle, in the
    /// model's own space): the distance along `d` and the unit normal there,
    /// interpolated from the vertex normals as the GPU does; the back faces of a material
    /// that is not double-sided are passed through, as the GPU leaves them out. For one ray
    /// on a click (the viewer's inspector), not for rendering: it tests every triangle.
    pub fn intersect(&self, o: Vec3, d: Vec3) -> Option<(f32, Vec3)> {
        let mut best: Option<(f32, Vec3)> = None;
        for prim in &self.primitives {
            for tri in prim.indices.chunks_exact(3) {
                let idx = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
                let Some(p) = idx
                    .map(|i| prim.positions.get(i).map(|v| Vec3::from_array(*v)))
                    .into_iter()
                    .collect::<Option<Vec<_>>>()
                else {
                    continue;
                };
                let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
                let q = d.cross(e2);
                let det = e1.dot(q);
                // det = -d·(e1 × e2): positive where the ray meets the front face.
                if det.abs() < 1e-12 || (!prim.material.double_sided && det < 0.0) {
                    continue;
                }
                let s = o - p[0];
                let u = s.dot(q) / det;
                let r = s.cross(e1);
                let v = d.dot(r) / det;
                let t = e2.dot(r) / det;
                if u < 0.0 || v < 0.0 || u + v > 1.0 || t <= 1e-6 || best.is_some_and(|(b, _)| t >= b) {
                    continue;
                }
                let face_n = e1.cross(e2).normalize_or_zero();
                let n = match idx.map(|i| prim.normals.get(i).map(|v| Vec3::from_array(*v))) {
                    [Some(a), Some(b), Some(c)] => ((1.0 - u - v) * a + u * b + v * c).normalize_or(face_n),
                    _ => face_n,
                };
                best = Some((t, n));
            }
        }
        best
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
    let file = open_regular(path).map_err(|e| err(path, e.to_string()))?;
    let bytes = read_capped(path, file, limits.memory_budget, "the file")?;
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
    if bytes.len() as u64 > limits.memory_budget {
        return Err(err(
            path,
            format!(
                "the file is {}, over the memory budget of {}",
                format_bytes(bytes.len() as u64),
                format_bytes(limits.memory_budget)
            ),
        ));
    }
    load(path, bytes, Files::None, limits)
}

/// Read a regular file opened by [`open_regular`], all of it if it fits in `max` bytes:
/// the size comes from the open handle, and the read stops at that size whatever the
/// file does meanwhile.
pub(super) fn read_capped(
    path: &Path,
    file: std::fs::File,
    max: u64,
    what: &str,
) -> Result<Vec<u8>, ModelError> {
    use std::io::Read;
    let len = file.metadata().map_err(|e| err(path, e.to_string()))?.len();
    if len > max {
        return Err(err(
            path,
            format!("{what} is {}, over the memory budget of {}", format_bytes(len), format_bytes(max)),
        ));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(len).read_to_end(&mut bytes).map_err(|e| err(path, e.to_string()))?;
    Ok(bytes)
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
    // The gltf crate's Image::source unwraps these (found by fuzzing: an image with a
    // bufferView and no mimeType panicked). The spec requires them (5.17).
    for (i, image) in root.images.iter().enumerate() {
        match (&image.buffer_view, &image.uri) {
            (Some(view), _) if view.value() >= root.buffer_views.len() => {
                return Err(bad(format!(
                    "image {i} names bufferView {} of {}",
                    view.value(),
                    root.buffer_views.len()
                )));
            }
            (Some(_), _) if image.mime_type.is_none() => {
                return Err(bad(format!("image {i} has a bufferView but no mimeType")));
            }
            (None, None) => return Err(bad(format!("image {i} has neither a uri nor a bufferView"))),
            _ => {}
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
    // Each checked against its declared length and the budget before it is read. The
    // GLB's binary chunk is borrowed, never copied; only buffer 0 may use it (spec 4.4.3.3).
    let mut spent = Spent { limits, bytes: bytes.len() as u64 };
    let mut buffers: Vec<Option<Cow<[u8]>>> = vec![None; gltf.buffers().len()];
    for buffer in gltf.buffers().filter(|b| needed.contains(&b.index())) {
        spent.checkpoint(path)?;
        let want = buffer.length() as u64;
        let data = match buffer.source() {
            gltf::buffer::Source::Bin if buffer.index() != 0 => {
                return Err(err(
                    path,
                    format!(
                        "buffer {} has no URI; only buffer 0 may refer to the GLB binary chunk",
                        buffer.index()
                    ),
                ));
            }
            gltf::buffer::Source::Bin => {
                Cow::Borrowed(blob.ok_or_else(|| err(path, "buffer 0 refers to a missing GLB binary chunk"))?)
            }
            gltf::buffer::Source::Uri(uri) => {
                spent.reserve(path, want, &format!("buffer {}", buffer.index()))?;
                Cow::Owned(read_uri(path, &files, uri, Take::Prefix(want))?)
            }
        };
        if (data.len() as u64) < want {
            return Err(err(
                path,
                format!("buffer {} declares {want} bytes but holds {}", buffer.index(), data.len()),
            ));
        }
        buffers[buffer.index()] = Some(data);
    }

    // Pass 2: read them. Textures are decoded once per image, failures included.
    let mut textures: Vec<ModelTexture> = Vec::new();
    let mut images: HashMap<usize, Result<usize, String>> = HashMap::new();
    let mut primitives = Vec::new();
    let mut counts = (0usize, 0usize);
    for (world, prim) in &draws {
        spent.checkpoint(path)?;
        let mesh = prim.index();
        let Some(p) = read_primitive(path, &buffers, prim, *world, limits, &mut counts, &mut spent)? else {
            warnings.push(format!("primitive {mesh} has no positions; skipped"));
            continue;
        };
        if p.dropped > 0 {
            warnings.push(format!(
                "primitive {mesh}: {} triangle{} with non-finite vertex positions dropped",
                p.dropped,
                if p.dropped == 1 { "" } else { "s" }
            ));
        }
        if p.primitive.indices.is_empty() {
            // No whole triangle: nothing to draw (and an empty index buffer, which a GPU
            // cannot bind).
            warnings.push(format!("primitive {mesh} has no whole triangle; skipped"));
            continue;
        }
        let mut p = p.primitive;
        let pbr = prim.material().pbr_metallic_roughness();
        p.material.base_color = sanitize_factor(pbr.base_color_factor());
        p.material.metallic = finite_or(pbr.metallic_factor(), 1.0).clamp(0.0, 1.0);
        p.material.transmission = transmission_of(&prim.material());
        p.material.double_sided = prim.material().double_sided();
        if let Some(info) = pbr.base_color_texture() {
            let tex = info.texture();
            let image = tex.source().index();
            let slot = match images.get(&image) {
                Some(r) => r.clone(),
                None => {
                    let r = read_texture(path, &buffers, &files, &tex, limits, &mut spent).map(|t| {
                        textures.push(t);
                        textures.len() - 1
                    });
                    let r = r.map_err(|e| e.message);
                    images.insert(image, r.clone());
                    r
                }
            };
            match slot {
                Ok(slot) => {
                    // Every texture of one image shares its pixels; its sampler is its own.
                    let slot = with_sampler(&mut textures, slot, &tex);
                    p.uvs = read_uvs(path, &buffers, prim, info.tex_coord(), p.positions.len())?;
                    p.material.texture = Some(slot);
                }
                Err(message) => warnings.push(format!(
                    "base colour texture {} (image {image}): {message}; drawn without it",
                    tex.index()
                )),
            }
        }
        primitives.push(p);
    }
    if primitives.is_empty() {
        return Err(err(path, "the scene has no triangles with positions to draw"));
    }
    // Positions are finite here (read_primitive drops what is not), so the bounds are.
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
