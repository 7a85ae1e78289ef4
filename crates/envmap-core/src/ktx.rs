//! KTX2 cube maps out: the container engines load prefiltered environments from.
//!
//! A KTX2 file (Khronos, "KTX File Format Specification 2.0") is an 80-byte header, an
//! index of mip levels, a data format descriptor (DFD) saying how a texel's bits are
//! laid out, key/value metadata, and the levels' texels. For a cube map the header says
//! six faces, and each level holds them in layer order `+X −X +Y −Y +Z −Z`, rows from
//! the top: exactly [`CubeMap`]'s own order, so a file's faces are envmap's cube-space
//! faces, with no flip. (How a renderer turns a world direction into a cube-space one is
//! its convention, not the file's; see `--convention` in the README.)
//!
//! The header, level index and DFD are made by the `ktx2` crate, so this module only
//! decides what goes in them and packs the texels ([`encode_cube`]), in the formats
//! [`KtxFormat`] names. Levels may be Zstandard supercompressed (each level on its own,
//! as the format requires), by `ruzstd`, which is pure Rust. Reading such files is a
//! loader's work: [`crate::load::ktx2`].

use crate::cube::Face;
use crate::cubemap::{CubeMap, mip_size};
use glam::Vec3;
use half::f16;
use ktx2::{Format, Header, Index, LevelIndex, SupercompressionScheme};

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
    pub(crate) fn vk(self) -> Format {
        match self {
            KtxFormat::Rgba16f => Format::R16G16B16A16_SFLOAT,
            KtxFormat::Rgb9e5 => Format::E5B9G9R9_UFLOAT_PACK32,
            KtxFormat::Rgba8Srgb => Format::R8G8B8A8_SRGB,
            KtxFormat::Rgba32f => Format::R32G32B32A32_SFLOAT,
        }
    }

    pub(crate) fn from_vk(format: Format) -> Option<KtxFormat> {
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
                // Alpha is kept where the format has it: a probe's bake holds distances there.
                let a = cube.texel_alpha(face, x, y);
                match format {
                    KtxFormat::Rgba16f => {
                        for v in [c.x, c.y, c.z, a] {
                            out.extend_from_slice(&f16::from_f32(v).to_le_bytes());
                        }
                    }
                    KtxFormat::Rgb9e5 => out.extend_from_slice(&pack_rgb9e5(c).to_le_bytes()),
                    KtxFormat::Rgba32f => {
                        for v in [c.x, c.y, c.z, a] {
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

    #[test]
    fn half_and_full_floats_keep_alpha_where_a_probe_keeps_its_distances() {
        let cube = CubeMap::from_fn_rgba_supersampled(4, 1, "probe", |d| (d.abs()).extend(0.25 + d.x.abs()));
        assert!(cube.has_alpha());
        for format in [KtxFormat::Rgba16f, KtxFormat::Rgba32f] {
            let opts = KtxWrite { format, zstd: false, metadata: Vec::new() };
            let bytes = encode_cube(std::slice::from_ref(&cube), &opts).unwrap();
            let path = std::path::Path::new("probe.ktx2");
            let back = crate::load::ktx2::load_bytes(path, &bytes, &crate::load::LoadOptions::default())
                .unwrap()
                .cube;
            for face in Face::ALL {
                for (x, y) in [(0, 0), (3, 1), (2, 3)] {
                    let (a, b) = (cube.texel_alpha(face, x, y), back.texel_alpha(face, x, y));
                    assert!((a - b).abs() < 1e-3, "{format:?} {face:?} {x},{y}: {a} -> {b}");
                }
            }
        }
    }
}
