//! Accessors: typed views into buffers. Offsets, strides and counts are checked against
//! the bytes actually present before anything is read; then positions, normals, UVs and
//! indices become plain arrays, and every index must name a vertex.

use super::*;

/// The bytes of `accessor` element by element: checked offset arithmetic, nothing read
/// out of bounds. Returns the element size and a closure giving element `i`'s bytes.
pub(super) fn accessor_bytes<'b>(
    path: &Path,
    buffers: &'b [Option<Cow<'b, [u8]>>],
    accessor: &gltf::Accessor,
) -> Result<(usize, usize, impl ExactSizeIterator<Item = &'b [u8]> + use<'b>), ModelError> {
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
    // Element by element, never a list of them all: that would cost 16 bytes an element.
    let offset = accessor.offset();
    let items = (0..count).map(move |i| &view_bytes[offset + i * stride..][..elem]);
    Ok((elem, count, items))
}

/// Refuse `accessor` unless it has one element for each of `n` vertices: checked before
/// anything of it is read.
fn check_count(path: &Path, accessor: &gltf::Accessor, n: usize, what: &str) -> Result<(), ModelError> {
    if accessor.count() != n {
        return Err(err(
            path,
            format!("accessor {} has {} {what} for {n} positions", accessor.index(), accessor.count()),
        ));
    }
    Ok(())
}

pub(super) fn component(bytes: &[u8], data_type: DataType, normalized: bool) -> f32 {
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
pub(super) fn read_floats<const N: usize>(
    path: &Path,
    buffers: &[Option<Cow<[u8]>>],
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
        .map(|b| std::array::from_fn(|k| component(&b[k * size..], accessor.data_type(), norm)))
        .collect())
}

/// A primitive as read, and how many of its triangles were dropped for non-finite
/// positions.
pub(super) struct Read {
    pub primitive: ModelPrimitive,
    pub dropped: usize,
}

/// What one vertex and one index take once read: position, normal and UV; a `u32`.
const VERTEX_BYTES: u64 = 12 + 12 + 8;
const INDEX_BYTES: u64 = 4;

pub(super) fn read_primitive(
    path: &Path,
    buffers: &[Option<Cow<[u8]>>],
    prim: &gltf::Primitive,
    world: Mat4,
    limits: &ModelLimits,
    counts: &mut (usize, usize),
    spent: &mut Spent<'_>,
) -> Result<Option<Read>, ModelError> {
    let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else { return Ok(None) };
    // Check the size before reading anything.
    counts.0 += pos_acc.count();
    if counts.0 > limits.max_vertices {
        return Err(err(path, format!("more than {} vertices", limits.max_vertices)));
    }
    let index_count = prim.indices().map_or(pos_acc.count(), |a| a.count());
    let need = pos_acc.count() as u64 * VERTEX_BYTES + index_count as u64 * INDEX_BYTES;
    spent.reserve(path, need, &format!("primitive {}", prim.index()))?;
    if let Some(acc) = prim.get(&gltf::Semantic::Normals) {
        check_count(path, &acc, pos_acc.count(), "normals")?;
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
    // Triangles touching a non-finite position are dropped: they have no place to be.
    let finite: Vec<bool> = positions.iter().map(|p| p.iter().all(|c| c.is_finite())).collect();
    let before = indices.len() / 3;
    if finite.iter().any(|f| !f) {
        let mut kept = Vec::with_capacity(indices.len());
        for t in indices.chunks_exact(3) {
            if t.iter().all(|&i| finite[i as usize]) {
                kept.extend_from_slice(t);
            }
        }
        indices = kept;
    }
    let dropped = before - indices.len() / 3;
    let normals = match prim.get(&gltf::Semantic::Normals) {
        Some(acc) => read_floats::<3>(path, buffers, &acc, &[DataType::F32])?,
        None => smooth_normals(&positions, &indices),
    };
    // Bake the node's transform; normals by the inverse transpose.
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let positions: Vec<[f32; 3]> = positions
        .iter()
        .zip(&finite)
        .map(|(p, ok)| if *ok { world.transform_point3(Vec3::from_array(*p)).to_array() } else { [0.0; 3] })
        .collect();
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
    let primitive = ModelPrimitive {
        positions,
        normals,
        uvs: vec![[0.0; 2]; n],
        indices,
        material: ModelMaterial::default(),
    };
    Ok(Some(Read { primitive, dropped }))
}

pub(super) fn read_uvs(
    path: &Path,
    buffers: &[Option<Cow<[u8]>>],
    prim: &gltf::Primitive,
    set: u32,
    n: usize,
) -> Result<Vec<[f32; 2]>, ModelError> {
    let Some(acc) = prim.get(&gltf::Semantic::TexCoords(set)) else { return Ok(vec![[0.0; 2]; n]) };
    check_count(path, &acc, n, "UVs")?;
    let mut uvs = read_floats::<2>(path, buffers, &acc, &[DataType::F32, DataType::U8, DataType::U16])?;
    for uv in &mut uvs {
        *uv = uv.map(|c| if c.is_finite() { c } else { 0.0 });
    }
    Ok(uvs)
}
