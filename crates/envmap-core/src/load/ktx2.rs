//! KTX2 cube maps in: the reader behind `.ktx2` environments and KTX2 faces.
//!
//! Reading is defensive like every other loader: the header and level index are checked
//! (six square faces, sizes that halve, byte lengths that match the format) and the
//! decoded size is checked against the memory budget before any texel is decoded.
//! Zstandard-supercompressed levels are decoded by `ruzstd`, which is pure Rust and so
//! also reads such files in the browser. The formats and the writer are
//! [`crate::ktx`]'s.

use super::{EnvError, LoadOptions, LoadedEnv};
use crate::cubemap::{CubeMap, mip_size};
use crate::ktx::{KtxFormat, unpack_rgb9e5};
use half::f16;
use ktx2::SupercompressionScheme;
use std::path::Path;

/// What a KTX2 file holds, from its header: enough to check sizes before decoding.
#[derive(Clone, Debug, PartialEq)]
pub struct KtxInfo {
    /// Face size of level 0.
    pub size: u32,
    /// Levels stored.
    pub levels: u32,
    /// The texel format.
    pub format: KtxFormat,
    /// Whether levels are Zstandard supercompressed.
    pub zstd: bool,
    /// The key/value metadata (values without their final NUL).
    pub metadata: Vec<(String, String)>,
}

fn bad(path: &Path, message: impl Into<String>) -> EnvError {
    EnvError::Ktx2 { path: path.to_path_buf(), message: message.into() }
}

/// The `ktx2` crate's parser, after a check of what it would panic on: a basic data
/// format descriptor whose texel block dimension byte is 255 (it adds one to it in a
/// `u8`; found by fuzzing). In the browser a panic cannot be caught, so the check comes
/// first; natively the parse also runs guarded, like the image decoders.
fn reader<'a>(path: &Path, bytes: &'a [u8]) -> Result<ktx2::Reader<&'a [u8]>, EnvError> {
    let u32_at = |at: usize| bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    if let (Some(offset), Some(length)) = (u32_at(48), u32_at(52)) {
        let (start, end) = (offset as usize + 4, offset as usize + length as usize);
        let mut at = start;
        while at + 8 <= end {
            let (Some(word), Some(sizes)) = (u32_at(at), u32_at(at + 4)) else { break };
            let block = (sizes >> 16) as usize;
            let dims = bytes.get(at + 12..at + 16);
            if word == 0 && block >= 16 && dims.is_some_and(|d| d.contains(&255)) {
                return Err(bad(
                    path,
                    "not a valid KTX2 file: a texel block dimension of 256 in its data format descriptor",
                ));
            }
            if block == 0 {
                break;
            }
            at += block;
        }
    }
    super::guarded(path, || {
        ktx2::Reader::new(bytes).map_err(|e| bad(path, format!("not a valid KTX2 file: {e}")))
    })
}

/// Check a KTX2 file's header and level index: a cube map (six square faces, no array,
/// no depth) in a format envmap reads, with levels whose sizes halve and whose byte
/// lengths match. Reads no texel.
pub fn inspect(path: &Path, bytes: &[u8]) -> Result<KtxInfo, EnvError> {
    let reader = reader(path, bytes)?;
    let h = reader.header();
    let format = h.format.and_then(KtxFormat::from_vk).ok_or_else(|| {
        bad(
            path,
            format!(
                "texel format {:?} is not one envmap reads (rgba16f, rgb9e5, rgba8 sRGB, rgba32f)",
                h.format
            ),
        )
    })?;
    if h.face_count != 6 {
        return Err(bad(path, format!("not a cube map: {} face(s), a cube map has 6", h.face_count)));
    }
    if h.pixel_width != h.pixel_height || h.pixel_depth != 0 || h.layer_count > 1 {
        return Err(bad(
            path,
            format!(
                "faces must be square, not arrays and not 3D: {}x{}, depth {}, {} layers",
                h.pixel_width, h.pixel_height, h.pixel_depth, h.layer_count
            ),
        ));
    }
    let zstd = match h.supercompression_scheme {
        None => false,
        Some(SupercompressionScheme::Zstandard) => true,
        Some(other) => {
            return Err(bad(
                path,
                format!("supercompression {other:?} is not supported (none or Zstandard)"),
            ));
        }
    };
    let size = h.pixel_width;
    let levels = h.level_count.max(1);
    if levels > crate::cubemap::mip_count(size) {
        return Err(bad(
            path,
            format!(
                "{levels} mip levels, but {size}x{size} faces have at most {}",
                crate::cubemap::mip_count(size)
            ),
        ));
    }
    for (i, level) in reader.levels().enumerate() {
        let n = mip_size(size, i as u32) as u64;
        // A header may say faces of four billion texels: 6 n² bytes is past u64.
        let Some(want) = (6 * n).checked_mul(n).and_then(|t| t.checked_mul(format.texel_bytes() as u64))
        else {
            return Err(bad(path, format!("faces of {n}x{n} texels are too large to hold")));
        };
        let stored = if zstd { level.uncompressed_byte_length } else { level.data.len() as u64 };
        if stored != want {
            return Err(bad(
                path,
                format!(
                    "mip level {i} holds {stored} bytes, but six faces of {n}x{n} {} need {want}",
                    format.name()
                ),
            ));
        }
    }
    let metadata = reader
        .key_value_data()
        .map(|(k, v)| {
            (k.to_string(), String::from_utf8_lossy(v.strip_suffix(&[0]).unwrap_or(v)).into_owned())
        })
        .collect();
    Ok(KtxInfo { size, levels, format, zstd, metadata })
}

/// Decode the levels `range` of a KTX2 cube map (checked by [`inspect`]) into cube maps,
/// after checking that what they decode to fits the memory budget; with the number of
/// values out of range replaced.
pub fn decode_levels(
    path: &Path,
    bytes: &[u8],
    range: std::ops::Range<u32>,
    opts: &LoadOptions,
) -> Result<(KtxInfo, Vec<CubeMap>, u64), EnvError> {
    let info = inspect(path, bytes)?;
    let range = range.start.min(info.levels)..range.end.min(info.levels);
    let need: u64 = range
        .clone()
        .map(|l| {
            let n = mip_size(info.size, l) as u64;
            // The file's bytes, plus RGBA texels (f32 for HDR formats) of each level.
            let texel = info.format.texel_bytes() as u64 + if info.format.is_hdr() { 16 } else { 4 };
            (6 * n).saturating_mul(n).saturating_mul(texel)
        })
        .fold(bytes.len() as u64, u64::saturating_add);
    if need > opts.memory_budget {
        return Err(super::over_budget_error(path, need, opts));
    }
    let reader = reader(path, bytes)?;
    let label = path.display().to_string();
    let mut out = Vec::new();
    let mut replaced = 0;
    for (i, level) in reader.levels().enumerate() {
        let i = i as u32;
        if !range.contains(&i) {
            continue;
        }
        let n = mip_size(info.size, i);
        let want = 6 * (n as usize).pow(2) * info.format.texel_bytes();
        let raw;
        let data = if info.zstd {
            let mut buf = vec![0u8; want];
            let mut decoder = ruzstd::decoding::FrameDecoder::new();
            // The decoder's window is memory too (128 MiB at most): it gets what the
            // budget leaves, and a frame asking for more is refused before it is taken.
            let window = (opts.memory_budget - need).min(ruzstd::decoding::DEFAULT_MAX_WINDOW_SIZE);
            decoder.set_max_window_size(window);
            let got = decoder.decode_all(level.data, &mut buf).map_err(|e| {
                use ruzstd::decoding::errors::FrameDecoderError as Z;
                bad(
                    path,
                    match e {
                        Z::WindowSizeTooBig { requested, .. } => format!(
                            "mip level {i}: its Zstandard window of {} is over what the memory budget of {} \
                             leaves ({}): a larger --memory-budget",
                            super::format_bytes(requested),
                            super::format_bytes(opts.memory_budget),
                            super::format_bytes(window)
                        ),
                        Z::TargetTooSmall => {
                            format!(
                                "mip level {i}: decompresses to more than the {want} bytes the level holds"
                            )
                        }
                        e => format!(
                            "mip level {i}: cannot decompress: {}",
                            super::decode::one_line(&e.to_string())
                        ),
                    },
                )
            })?;
            if got != want {
                return Err(bad(path, format!("mip level {i}: decompressed to {got} bytes, not {want}")));
            }
            raw = buf;
            &raw[..]
        } else {
            level.data
        };
        let (cube, bad) = decode_texels(data, n, info.format, format!("{label} level {i}"));
        replaced += bad;
        out.push(cube);
    }
    Ok((info, out, replaced))
}

/// Whether `bytes` start like a KTX2 file.
pub fn is_ktx2(bytes: &[u8]) -> bool {
    bytes.starts_with(&ktx2::MAGIC)
}

/// Load a KTX2 cube map held in memory as an environment: level 0, or the stored level
/// whose face size `--face-size` names (a KTX2 file is not resampled on load).
pub fn load_bytes(path: &Path, bytes: &[u8], opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    let info = inspect(path, bytes)?;
    let level = match opts.face_size {
        None => 0,
        Some(want) => (0..info.levels).find(|&l| mip_size(info.size, l) == want).ok_or_else(|| {
            let sizes: Vec<String> = (0..info.levels).map(|l| mip_size(info.size, l).to_string()).collect();
            bad(path, format!("has no level of face size {want}; its levels are {}", sizes.join(", ")))
        })?,
    };
    let size = mip_size(info.size, level);
    if size > opts.max_dimension {
        return Err(EnvError::BadFaceSize {
            what: path.display().to_string(),
            size,
            max: opts.max_dimension,
        });
    }
    let (_, mut cubes, replaced) = decode_levels(path, bytes, level..level + 1, opts)?;
    let mut cube = cubes.pop().expect("one level decoded");
    cube.set_label(path.display().to_string());
    let mut notes = Vec::new();
    if level > 0 {
        notes.push(format!("{}: using stored mip level {level} ({size}x{size})", path.display()));
    }
    if replaced > 0 {
        let s = if replaced == 1 { "" } else { "s" };
        notes.push(format!("{}: {replaced} texel value{s} {}", path.display(), super::decode::OUT_OF_RANGE));
    }
    Ok(LoadedEnv { cube, notes })
}

/// Load a KTX2 file as an environment ([`load_bytes`]); its size is checked against the
/// memory budget before it is read.
#[cfg(not(target_arch = "wasm32"))]
pub fn load_file(path: &Path, opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    use std::io::Read;
    let io = |source| EnvError::Io { path: path.to_path_buf(), source };
    let file = super::open_regular(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len > opts.memory_budget {
        return Err(super::over_budget_error(path, len, opts));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    // take(): a file that grows while it is read still stops at what was checked.
    file.take(len).read_to_end(&mut bytes).map_err(io)?;
    load_bytes(path, &bytes, opts)
}

/// A cube map from one level's texels, with the number of values out of range (NaN, ±∞,
/// negative or over the largest half float) replaced, as every loader does.
fn decode_texels(data: &[u8], size: u32, format: KtxFormat, label: String) -> (CubeMap, u64) {
    let word = |c: &[u8]| u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    let mut replaced = 0u64;
    let mut finite = |v: f32| match super::decode::sanitized(v) {
        None => v,
        Some(r) => {
            replaced += 1;
            r
        }
    };
    let cube = match format {
        KtxFormat::Rgba8Srgb => CubeMap::from_srgb8(size, data.to_vec(), label),
        KtxFormat::Rgba16f => CubeMap::from_linear_f32(
            size,
            data.chunks_exact(2).map(|c| finite(f16::from_le_bytes([c[0], c[1]]).to_f32())).collect(),
            label,
        ),
        KtxFormat::Rgba32f => CubeMap::from_linear_f32(
            size,
            data.chunks_exact(4).map(|c| finite(f32::from_bits(word(c)))).collect(),
            label,
        ),
        // Nine-bit mantissas and a five-bit exponent: always finite.
        KtxFormat::Rgb9e5 => CubeMap::from_linear_f32(
            size,
            data.chunks_exact(4)
                .flat_map(|c| {
                    let v = unpack_rgb9e5(word(c));
                    [v.x, v.y, v.z, 1.0]
                })
                .collect(),
            label,
        ),
    };
    (cube.expect("level sizes were checked by inspect"), replaced)
}
