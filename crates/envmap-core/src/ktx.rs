//! KTX2 cube maps: the container engines load prefiltered environments from.
//!
//! A KTX2 file (Khronos, "KTX File Format Specification 2.0") is an 80-byte header, an
//! index of mip levels, a data format descriptor (DFD) saying how a texel's bits are
//! laid out, key/value metadata, and the levels' texels. For a cube map the header says
//! six faces, and each level holds them in layer order `+X −X +Y −Y +Z −Z`, rows from
//! the top: exactly [`CubeMap`]'s own order, so a file's faces are envmap's cube-space
//! faces, with no flip. (How a renderer turns a world direction into a cube-space one is
//! its convention, not the file's; see `--convention` in the README.)
//!
//! The header, level index and DFD are made and parsed by the `ktx2` crate, so this
//! module only decides what goes in them and packs the texels. Levels may be Zstandard
//! supercompressed (each level on its own, as the format requires), by `ruzstd`, which
//! is pure Rust and so also reads such files in the browser.
//!
//! Reading is defensive like every other loader: the header and level index are checked
//! (six square faces, sizes that halve, byte lengths that match the format) and the
//! decoded size is checked against the memory budget before any texel is decoded.

use crate::cube::Face;
use crate::cubemap::{CubeMap, mip_size};
use crate::load::{EnvError, LoadOptions};
use glam::Vec3;
use half::f16;
use ktx2::{Format, Header, Index, LevelIndex, SupercompressionScheme};
use std::path::Path;

/// The texel formats envmap writes and reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KtxFormat {
    /// `VK_FORMAT_R16G16B16A16_SFLOAT`: half floats, 8 bytes a texel; HDR.
    Rgba16f,
    /// `VK_FORMAT_E5B9G9R9_UFLOAT_PACK32`: three 9-bit mantissas and a shared 5-bit
    /// exponent, 4 bytes a texel; HDR, no alpha, no negatives (what Bevy ships).
    Rgb9e5,
    /// `VK_FORMAT_R8G8B8A8_SRGB`: 8-bit sRGB codes; an LDR cube map stored as it is.
    Rgba8Srgb,
    /// `VK_FORMAT_R32G32B32A32_SFLOAT`: full floats, 16 bytes a texel (read only).
    Rgba32f,
}

impl KtxFormat {
    fn vk(self) -> Format {
        match self {
            KtxFormat::Rgba16f => Format::R16G16B16A16_SFLOAT,
            KtxFormat::Rgb9e5 => Format::E5B9G9R9_UFLOAT_PACK32,
            KtxFormat::Rgba8Srgb => Format::R8G8B8A8_SRGB,
            KtxFormat::Rgba32f => Format::R32G32B32A32_SFLOAT,
        }
    }

    fn from_vk(format: Format) -> Option<KtxFormat> {
        [KtxFormat::Rgba16f, KtxFormat::Rgb9e5, KtxFormat::Rgba8Srgb, KtxFormat::Rgba32f]
            .into_iter()
            .find(|f| f.vk() == format)
    }

    /// Bytes a texel.
    pub fn texel_bytes(self) -> usize {
        match self {
            KtxFormat::Rgba16f => 8,
            KtxFormat::Rgb9e5 | KtxFormat::Rgba8Srgb => 4,
            KtxFormat::Rgba32f => 16,
        }
    }

    /// Whether texels hold linear values beyond 1.
    pub fn is_hdr(self) -> bool {
        !matches!(self, KtxFormat::Rgba8Srgb)
    }

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            KtxFormat::Rgba16f => "rgba16f",
            KtxFormat::Rgb9e5 => "rgb9e5",
            KtxFormat::Rgba8Srgb => "rgba8-srgb",
            KtxFormat::Rgba32f => "rgba32f",
        }
    }
}

/// How to write a KTX2 file.
#[derive(Clone, Debug)]
pub struct KtxWrite {
    /// The texel format.
    pub format: KtxFormat,
    /// Zstandard supercompression of each level.
    pub zstd: bool,
    /// Key/value metadata besides `KTXwriter` (keys that start with `KTX` are reserved).
    pub metadata: Vec<(String, String)>,
}

/// Why a cube chain cannot be written.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum KtxWriteError {
    /// No level was given.
    #[error("no mip level to write")]
    Empty,
    /// Level `level` is not half the size of the one before.
    #[error("mip level {level} is {size}x{size}, but a chain from {base}x{base} needs {want}x{want}")]
    BadChain {
        /// The level.
        level: usize,
        /// Its face size.
        size: u32,
        /// Level 0's face size.
        base: u32,
        /// The size it should have.
        want: u32,
    },
    /// An HDR cube cannot be stored as 8-bit sRGB without losing its range.
    #[error("an HDR cube map cannot be stored as {0}; use rgba16f or rgb9e5")]
    HdrAsLdr(&'static str),
    /// Reading formats only.
    #[error("envmap does not write {0}")]
    Unsupported(&'static str),
}

/// Pack linear RGB into `E5B9G9R9_UFLOAT_PACK32`, as the format's definition
/// (`EXT_texture_shared_exponent`) does it: negatives and NaN become 0, values above the
/// largest representable (65408) are clamped, and the shared exponent is that of the
/// largest channel, rounded.
pub fn pack_rgb9e5(c: Vec3) -> u32 {
    const N: i32 = 9;
    const B: i32 = 15;
    const MAX: f32 = 65408.0; // (2^9 − 1) / 2^9 · 2^(31 − 15)
    let clamp = |x: f32| if x.is_nan() { 0.0 } else { x.clamp(0.0, MAX) };
    let (r, g, b) = (clamp(c.x), clamp(c.y), clamp(c.z));
    let max = r.max(g).max(b);
    // floor(log2(0)) is −∞; the max() keeps the exponent at its smallest.
    let mut exp = (max.log2().floor() as i32).max(-B - 1) + 1 + B;
    let scale = |e: i32| 2f32.powi(e - B - N);
    if (max / scale(exp) + 0.5).floor() as i32 == 1 << N {
        exp += 1;
    }
    let m = |x: f32| ((x / scale(exp) + 0.5).floor() as u32).min((1 << N) - 1);
    m(r) | (m(g) << 9) | (m(b) << 18) | ((exp as u32) << 27)
}

/// Unpack `E5B9G9R9_UFLOAT_PACK32` into linear RGB.
pub fn unpack_rgb9e5(p: u32) -> Vec3 {
    let scale = 2f32.powi((p >> 27) as i32 - 15 - 9);
    let m = |shift: u32| ((p >> shift) & 0x1ff) as f32 * scale;
    Vec3::new(m(0), m(9), m(18))
}

/// The texels of one level, in the file's order (faces in layer order, rows from the top).
fn level_bytes(cube: &CubeMap, format: KtxFormat) -> Vec<u8> {
    let n = cube.size();
    let mut out = Vec::with_capacity(6 * (n * n) as usize * format.texel_bytes());
    for face in Face::ALL {
        if format == KtxFormat::Rgba8Srgb
            && let Some(data) = cube.face_srgb8(face)
        {
            out.extend_from_slice(data);
            continue;
        }
        for y in 0..n {
            for x in 0..n {
                let c = cube.texel(face, x, y);
                match format {
                    KtxFormat::Rgba16f => {
                        for v in [c.x, c.y, c.z, 1.0] {
                            out.extend_from_slice(&f16::from_f32(v).to_le_bytes());
                        }
                    }
                    KtxFormat::Rgb9e5 => out.extend_from_slice(&pack_rgb9e5(c).to_le_bytes()),
                    KtxFormat::Rgba32f => {
                        for v in [c.x, c.y, c.z, 1.0] {
                            out.extend_from_slice(&v.to_le_bytes());
                        }
                    }
                    KtxFormat::Rgba8Srgb => {
                        let [r, g, b] = crate::color::linear_to_srgb8(c);
                        out.extend_from_slice(&[r, g, b, 255]);
                    }
                }
            }
        }
    }
    out
}

fn pad_to(out: &mut Vec<u8>, align: usize) {
    while !out.len().is_multiple_of(align) {
        out.push(0);
    }
}

/// The key/value section: entries sorted by key, each `length, key\0value\0`, padded to 4.
fn key_values(pairs: &[(String, String)]) -> Vec<u8> {
    let mut sorted: Vec<&(String, String)> = pairs.iter().collect();
    sorted.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    let mut out = Vec::new();
    for (k, v) in sorted {
        let len = k.len() + 1 + v.len() + 1;
        out.extend_from_slice(&(len as u32).to_le_bytes());
        out.extend_from_slice(k.as_bytes());
        out.push(0);
        out.extend_from_slice(v.as_bytes());
        out.push(0);
        pad_to(&mut out, 4);
    }
    out
}

/// Encode a cube map and its mip levels (level 0 first, each half the size of the one
/// before) as a KTX2 file.
pub fn encode_cube(levels: &[CubeMap], opts: &KtxWrite) -> Result<Vec<u8>, KtxWriteError> {
    let base = levels.first().ok_or(KtxWriteError::Empty)?;
    for (i, l) in levels.iter().enumerate() {
        let want = mip_size(base.size(), i as u32);
        if l.size() != want || (i > 0 && levels[i - 1].size() == 1) {
            return Err(KtxWriteError::BadChain { level: i, size: l.size(), base: base.size(), want });
        }
    }
    if opts.format == KtxFormat::Rgba8Srgb && levels.iter().any(CubeMap::is_hdr) {
        return Err(KtxWriteError::HdrAsLdr(opts.format.name()));
    }
    let (dfd, type_size) = ktx2::dfd::Basic::from_format(opts.format.vk())
        .map_err(|_| KtxWriteError::Unsupported(opts.format.name()))?;
    let dfd_block = ktx2::dfd::Block::Basic(dfd).to_vec();
    let mut dfd_section = ((dfd_block.len() + 4) as u32).to_le_bytes().to_vec();
    dfd_section.extend_from_slice(&dfd_block);

    let mut pairs = vec![("KTXwriter".to_string(), format!("envmap {}", env!("CARGO_PKG_VERSION")))];
    pairs.extend(opts.metadata.iter().cloned());
    let kvd = key_values(&pairs);

    let level_count = levels.len();
    let dfd_offset = Header::LENGTH + level_count * LevelIndex::LENGTH;
    let kvd_offset = dfd_offset + dfd_section.len();
    let mut out = vec![0u8; dfd_offset];
    out.extend_from_slice(&dfd_section);
    out.extend_from_slice(&kvd);

    // Levels are stored smallest first; uncompressed ones aligned to lcm(texel size, 4).
    let align = if opts.zstd { 1 } else { opts.format.texel_bytes().max(4) };
    let mut index =
        vec![LevelIndex { byte_offset: 0, byte_length: 0, uncompressed_byte_length: 0 }; level_count];
    for (i, level) in levels.iter().enumerate().rev() {
        let raw = level_bytes(level, opts.format);
        let data = if opts.zstd {
            ruzstd::encoding::compress_to_vec(raw.as_slice(), ruzstd::encoding::CompressionLevel::Fastest)
        } else {
            raw.clone()
        };
        pad_to(&mut out, align);
        index[i] = LevelIndex {
            byte_offset: out.len() as u64,
            byte_length: data.len() as u64,
            uncompressed_byte_length: raw.len() as u64,
        };
        out.extend_from_slice(&data);
    }
    let header = Header {
        format: Some(opts.format.vk()),
        type_size,
        pixel_width: base.size(),
        pixel_height: base.size(),
        pixel_depth: 0,
        layer_count: 0,
        face_count: 6,
        level_count: level_count as u32,
        supercompression_scheme: opts.zstd.then_some(SupercompressionScheme::Zstandard),
        index: Index {
            dfd_byte_offset: dfd_offset as u32,
            dfd_byte_length: dfd_section.len() as u32,
            kvd_byte_offset: if kvd.is_empty() { 0 } else { kvd_offset as u32 },
            kvd_byte_length: kvd.len() as u32,
            sgd_byte_offset: 0,
            sgd_byte_length: 0,
        },
    };
    out[..Header::LENGTH].copy_from_slice(&header.as_bytes());
    for (i, l) in index.iter().enumerate() {
        let at = Header::LENGTH + i * LevelIndex::LENGTH;
        out[at..at + LevelIndex::LENGTH].copy_from_slice(&l.as_bytes());
    }
    Ok(out)
}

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
    crate::load::guarded(path, || {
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
        let want = 6 * n * n * format.texel_bytes() as u64;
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
/// non-finite values replaced by black.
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
            6 * n * n * (info.format.texel_bytes() as u64 + if info.format.is_hdr() { 16 } else { 4 })
        })
        .sum::<u64>()
        + bytes.len() as u64;
    if need > opts.memory_budget {
        return Err(crate::load::over_budget_error(path, need, opts));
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
            let got = decoder
                .decode_all(level.data, &mut buf)
                .map_err(|e| bad(path, format!("mip level {i}: cannot decompress: {e}")))?;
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
pub fn load_bytes(path: &Path, bytes: &[u8], opts: &LoadOptions) -> Result<crate::load::LoadedEnv, EnvError> {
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
        notes.push(format!(
            "{}: {replaced} non-finite texel value{s} replaced by black (NaN or infinite)",
            path.display()
        ));
    }
    Ok(crate::load::LoadedEnv { cube, notes })
}

/// Load a KTX2 file as an environment ([`load_bytes`]); its size is checked against the
/// memory budget before it is read.
#[cfg(not(target_arch = "wasm32"))]
pub fn load_file(path: &Path, opts: &LoadOptions) -> Result<crate::load::LoadedEnv, EnvError> {
    use std::io::Read;
    let io = |source| EnvError::Io { path: path.to_path_buf(), source };
    let file = crate::load::open_regular(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len > opts.memory_budget {
        return Err(crate::load::over_budget_error(path, len, opts));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    // take(): a file that grows while it is read still stops at what was checked.
    file.take(len).read_to_end(&mut bytes).map_err(io)?;
    load_bytes(path, &bytes, opts)
}

/// A cube map from one level's texels, with the number of non-finite values (NaN, ±∞,
/// which half and full floats can hold) replaced by black, as every loader does.
fn decode_texels(data: &[u8], size: u32, format: KtxFormat, label: String) -> (CubeMap, u64) {
    let word = |c: &[u8]| u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    let mut replaced = 0u64;
    let mut finite = |v: f32| {
        if v.is_finite() {
            v
        } else {
            replaced += 1;
            0.0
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgb9e5_round_trips_within_its_precision() {
        for c in [
            Vec3::ZERO,
            Vec3::ONE,
            Vec3::new(0.5, 0.25, 0.125),
            Vec3::new(1000.0, 1.0, 0.001),
            Vec3::new(65408.0, 0.0, 3.0),
            Vec3::new(0.999_99, 0.0, 0.0),
        ] {
            let back = unpack_rgb9e5(pack_rgb9e5(c));
            // 9 mantissa bits of the largest channel: steps of max/512 at most.
            let step = c.max_element() / 256.0;
            assert!((back - c).abs().max_element() <= step + 1e-30, "{c} -> {back}");
        }
        // Known encodings: 1.0 is mantissa 256 with exponent 16; red 1, the rest 0.
        assert_eq!(pack_rgb9e5(Vec3::new(1.0, 0.0, 0.0)), 256 | (16 << 27));
        assert_eq!(unpack_rgb9e5(pack_rgb9e5(Vec3::new(-1.0, f32::NAN, 1e9))), Vec3::new(0.0, 0.0, 65408.0));
    }
}
