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

/// Where a model's external files come from.
enum Files<'a> {
    /// Next to the model on disk.
    Dir(&'a Path),
    /// None: only embedded data (a model handed over as bytes).
    None,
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

/// Split a GLB container into its JSON and BIN chunks, every length checked. (The gltf
/// crate's own reader overflows on some malformed headers.)
fn split_glb<'b>(path: &Path, bytes: &'b [u8]) -> Result<(&'b [u8], Option<&'b [u8]>), ModelError> {
    let word = |at: usize| -> Option<u32> {
        bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let bad = |m: &str| err(path, format!("not valid glTF: GLB {m}"));
    let (Some(version), Some(length)) = (word(4), word(8)) else { return Err(bad("header is truncated")) };
    if version != 2 {
        return Err(bad(&format!("version {version}, expected 2")));
    }
    let length = length as usize;
    if length > bytes.len() || length < 12 {
        return Err(bad(&format!("declares {length} bytes but the file has {}", bytes.len())));
    }
    let mut chunks = Vec::new();
    let mut at = 12usize;
    while at < length {
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(bad("chunk header is truncated"));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= length)
            .ok_or_else(|| bad("chunk runs past the end"))?;
        chunks.push((kind, &bytes[start..end]));
        // Chunks are padded to 4 bytes.
        at = end.div_ceil(4) * 4;
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    match chunks.as_slice() {
        [(JSON, json), rest @ ..] => Ok((json, rest.iter().find(|(k, _)| *k == BIN).map(|(_, b)| *b))),
        _ => Err(bad("does not start with a JSON chunk")),
    }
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

/// Resolve a URI: `data:` in memory, or a relative file inside the model's folder.
fn read_uri(path: &Path, files: &Files<'_>, uri: &str, max: u64) -> Result<Vec<u8>, ModelError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (media, payload) = rest.split_once(',').ok_or_else(|| err(path, "malformed data: URI"))?;
        if !media.ends_with(";base64") {
            // Plain data, percent-encoded (RFC 2397).
            if payload.len() as u64 > max {
                return Err(err(path, "embedded data is over the size limit"));
            }
            return Ok(percent_encoding::percent_decode_str(payload).collect());
        }
        // Base64 grows by 4/3: the decoded size is known before decoding.
        if (payload.len() as u64) / 4 * 3 > max {
            return Err(err(path, "embedded data is over the size limit"));
        }
        use base64::Engine;
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| err(path, format!("bad base64 in a data: URI: {e}")));
    }
    let rel = safe_relative(uri).map_err(|m| err(path, format!("URI {uri:?} refused: {m}")))?;
    let Files::Dir(dir) = files else {
        return Err(err(
            path,
            format!("refers to the external file {uri:?}; load a .glb, or the .gltf from its folder"),
        ));
    };
    let file = dir.join(&rel);
    // A symbolic link must not lead out of the folder either.
    let (real_dir, real_file) = (dir.canonicalize(), file.canonicalize());
    match (real_dir, real_file) {
        (Ok(d), Ok(f)) if f.starts_with(&d) => {}
        (_, Err(e)) => {
            return Err(err(&file, format!("cannot open (referenced by {}): {e}", path.display())));
        }
        _ => return Err(err(path, format!("URI {uri:?} refused: it leads outside the model's folder"))),
    }
    let meta = std::fs::metadata(&file).map_err(|e| err(&file, e.to_string()))?;
    if meta.len() > max {
        return Err(err(&file, format!("{} bytes, over the limit of {max}", meta.len())));
    }
    std::fs::read(&file).map_err(|e| err(&file, e.to_string()))
}

/// A URI's path if it is relative and stays inside the folder; why not otherwise.
pub fn safe_relative(uri: &str) -> Result<PathBuf, &'static str> {
    // A scheme is letters, digits, + - . before a colon (RFC 3986).
    if let Some((scheme, _)) = uri.split_once(':')
        && !scheme.is_empty()
        && scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
    {
        return Err("only relative paths and data: URIs are allowed");
    }
    if uri.starts_with('/') || uri.starts_with('\\') {
        return Err("absolute paths are not allowed");
    }
    let decoded = percent_encoding::percent_decode_str(uri).decode_utf8().map_err(|_| "not valid UTF-8")?;
    let p = PathBuf::from(decoded.replace('\\', "/"));
    for c in p.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return Err("\"..\" may not leave the model's folder"),
            Component::RootDir | Component::Prefix(_) => return Err("absolute paths are not allowed"),
        }
    }
    if p.as_os_str().is_empty() {
        return Err("empty path");
    }
    Ok(p)
}

/// The bytes of `accessor` element by element: checked offset arithmetic, nothing read
/// out of bounds. Returns the element size and a closure giving element `i`'s bytes.
fn accessor_bytes<'b>(
    path: &Path,
    buffers: &'b [Option<Vec<u8>>],
    accessor: &gltf::Accessor,
) -> Result<(usize, usize, Vec<&'b [u8]>), ModelError> {
    let what = || format!("accessor {}", accessor.index());
    if accessor.sparse().is_some() {
        return Err(err(path, format!("{}: sparse accessors are not supported", what())));
    }
    let view = accessor.view().ok_or_else(|| err(path, format!("{} has no buffer view", what())))?;
    let buffer = buffers
        .get(view.buffer().index())
        .and_then(Option::as_ref)
        .ok_or_else(|| err(path, format!("{}: its buffer was not loaded", what())))?;
    let elem = accessor.size();
    let count = accessor.count();
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        return Err(err(
            path,
            format!("{}: stride {stride} is smaller than the element size {elem}", what()),
        ));
    }
    let view_end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
    let Some(view_end) = view_end else {
        return Err(err(path, format!("buffer view {} runs past the end of its buffer", view.index())));
    };
    let view_bytes = &buffer[view.offset()..view_end];
    if count > 0 {
        let last = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(accessor.offset()))
            .and_then(|x| x.checked_add(elem));
        if last.is_none_or(|l| l > view_bytes.len()) {
            return Err(err(
                path,
                format!("{}: {count} elements do not fit in buffer view {}", what(), view.index()),
            ));
        }
    }
    let items = (0..count).map(|i| &view_bytes[accessor.offset() + i * stride..][..elem]).collect();
    Ok((elem, count, items))
}

fn component(bytes: &[u8], data_type: DataType, normalized: bool) -> f32 {
    match data_type {
        DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        DataType::U8 => {
            let v = bytes[0] as f32;
            if normalized { v / 255.0 } else { v }
        }
        DataType::I8 => {
            let v = bytes[0] as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized { (v / 32767.0).max(-1.0) } else { v }
        }
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
    }
}

/// Read a float vector accessor of `n` components (as allowed types for it).
fn read_floats<const N: usize>(
    path: &Path,
    buffers: &[Option<Vec<u8>>],
    accessor: &gltf::Accessor,
    allowed: &[DataType],
) -> Result<Vec<[f32; N]>, ModelError> {
    let dims = match N {
        2 => Dimensions::Vec2,
        3 => Dimensions::Vec3,
        _ => Dimensions::Vec4,
    };
    if accessor.dimensions() != dims || !allowed.contains(&accessor.data_type()) {
        return Err(err(
            path,
            format!(
                "accessor {} is {:?} of {:?}, expected {dims:?} of {allowed:?}",
                accessor.index(),
                accessor.dimensions(),
                accessor.data_type()
            ),
        ));
    }
    let (_, _, items) = accessor_bytes(path, buffers, accessor)?;
    let size = accessor.data_type().size();
    let norm = accessor.normalized();
    Ok(items
        .into_iter()
        .map(|b| std::array::from_fn(|k| component(&b[k * size..], accessor.data_type(), norm)))
        .collect())
}

fn read_primitive(
    path: &Path,
    buffers: &[Option<Vec<u8>>],
    prim: &gltf::Primitive,
    world: Mat4,
    limits: &ModelLimits,
    counts: &mut (usize, usize),
) -> Result<Option<ModelPrimitive>, ModelError> {
    let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else { return Ok(None) };
    // Check the size before reading anything.
    counts.0 += pos_acc.count();
    if counts.0 > limits.max_vertices {
        return Err(err(path, format!("more than {} vertices", limits.max_vertices)));
    }
    let positions = read_floats::<3>(path, buffers, &pos_acc, &[DataType::F32])?;
    let n = positions.len();
    let indices: Vec<u32> = match prim.indices() {
        Some(acc) => {
            if acc.dimensions() != Dimensions::Scalar
                || !matches!(acc.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
            {
                return Err(err(path, format!("index accessor {} must be unsigned scalars", acc.index())));
            }
            if acc.count() / 3 + counts.1 > limits.max_triangles {
                return Err(err(path, format!("more than {} triangles", limits.max_triangles)));
            }
            let (_, _, items) = accessor_bytes(path, buffers, &acc)?;
            let mut out = Vec::with_capacity(items.len());
            for b in items {
                let i = match acc.data_type() {
                    DataType::U8 => b[0] as u32,
                    DataType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
                    _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                };
                if i as usize >= n {
                    return Err(err(
                        path,
                        format!("index {i} in accessor {} names no vertex (there are {n})", acc.index()),
                    ));
                }
                out.push(i);
            }
            out
        }
        None => (0..n as u32).collect(),
    };
    // A trailing partial triangle is not drawn.
    let mut indices = indices;
    indices.truncate(indices.len() / 3 * 3);
    counts.1 += indices.len() / 3;
    if counts.1 > limits.max_triangles {
        return Err(err(path, format!("more than {} triangles", limits.max_triangles)));
    }
    let normals = match prim.get(&gltf::Semantic::Normals) {
        Some(acc) => {
            let v = read_floats::<3>(path, buffers, &acc, &[DataType::F32])?;
            if v.len() != n {
                return Err(err(
                    path,
                    format!("accessor {} has {} normals for {n} positions", acc.index(), v.len()),
                ));
            }
            v
        }
        None => smooth_normals(&positions, &indices),
    };
    // Bake the node's transform; normals by the inverse transpose.
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let positions: Vec<[f32; 3]> =
        positions.iter().map(|p| world.transform_point3(Vec3::from_array(*p)).to_array()).collect();
    let normals = normals
        .iter()
        .map(|v| (normal_matrix * Vec3::from_array(*v)).normalize_or(Vec3::Y).to_array())
        .collect();
    // A mirroring transform turns the winding over; keep triangles counter-clockwise.
    if world.determinant() < 0.0 {
        for t in indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    Ok(Some(ModelPrimitive {
        positions,
        normals,
        uvs: vec![[0.0; 2]; n],
        indices,
        material: ModelMaterial::default(),
    }))
}

fn read_uvs(
    path: &Path,
    buffers: &[Option<Vec<u8>>],
    prim: &gltf::Primitive,
    set: u32,
    n: usize,
) -> Result<Vec<[f32; 2]>, ModelError> {
    let Some(acc) = prim.get(&gltf::Semantic::TexCoords(set)) else { return Ok(vec![[0.0; 2]; n]) };
    let uvs = read_floats::<2>(path, buffers, &acc, &[DataType::F32, DataType::U8, DataType::U16])?;
    if uvs.len() != n {
        return Err(err(path, format!("accessor {} has {} UVs for {n} positions", acc.index(), uvs.len())));
    }
    Ok(uvs)
}

/// Area-weighted vertex normals, shared by vertices at the same position.
pub fn smooth_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let key = |p: &[f32; 3]| p.map(f32::to_bits);
    let mut sums: HashMap<[u32; 3], Vec3> = HashMap::new();
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from_array(positions[i as usize]));
        // The cross product's length is twice the area: larger triangles weigh more.
        let n = (b - a).cross(c - a);
        for &i in t {
            *sums.entry(key(&positions[i as usize])).or_default() += n;
        }
    }
    positions
        .iter()
        .map(|p| sums.get(&key(p)).copied().unwrap_or(Vec3::Y).normalize_or(Vec3::Y).to_array())
        .collect()
}

fn read_texture(
    path: &Path,
    buffers: &[Option<Vec<u8>>],
    files: &Files<'_>,
    tex: &gltf::Texture,
    limits: &ModelLimits,
) -> Result<ModelTexture, ModelError> {
    let image = tex.source();
    let (bytes, name): (std::borrow::Cow<[u8]>, String) = match image.source() {
        gltf::image::Source::View { view, .. } => {
            let buffer = buffers
                .get(view.buffer().index())
                .and_then(Option::as_ref)
                .ok_or_else(|| err(path, "image view names no loaded buffer"))?;
            let end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
            let end = end.ok_or_else(|| {
                err(path, format!("image {} runs past the end of its buffer", image.index()))
            })?;
            (
                std::borrow::Cow::Borrowed(&buffer[view.offset()..end]),
                format!("{} (image {})", path.display(), image.index()),
            )
        }
        gltf::image::Source::Uri { uri, .. } => {
            let bytes = read_uri(path, files, uri, limits.max_bytes)?;
            (std::borrow::Cow::Owned(bytes), uri.to_string())
        }
    };
    let decoded = decode_image_bytes(&name, &bytes, &limits.images).map_err(|e| err(path, e.to_string()))?;
    let image = match decoded {
        Decoded::Ldr(i) => i,
        Decoded::Hdr(i) => image::DynamicImage::ImageRgba32F(i).into_rgba8(),
    };
    let wrap = |w: gltf::texture::WrappingMode| match w {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    let sampler = tex.sampler();
    Ok(ModelTexture { image, wrap: [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())] })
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
