//! Accessors: typed views into buffers. Offsets, strides and counts are checked against
//! the bytes actually present before anything is read; then positions, normals, UVs and
//! indices become plain arrays, and every index must name a vertex.

use super::*;

/// The bytes of `accessor` element by element: checked offset arithmetic, nothing read
/// out of bounds. Returns the element size and a closure giving element `i`'s bytes.
pub(super) fn accessor_bytes<'b>(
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

pub(super) fn read_primitive(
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

pub(super) fn read_uvs(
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
