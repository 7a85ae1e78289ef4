//! The GLB container: a 12-byte header, then a JSON chunk and an optional BIN chunk,
//! split by our own checked reader (lengths against the bytes there, alignment, order).

use super::*;

/// Split a GLB container into its JSON and BIN chunks, every length checked. (The gltf
/// crate's own reader overflows on some malformed headers.)
pub(super) fn split_glb<'b>(
    path: &Path,
    bytes: &'b [u8],
) -> Result<(&'b [u8], Option<&'b [u8]>), ModelError> {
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
