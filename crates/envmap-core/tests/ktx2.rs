//! KTX2 cube maps written by envmap, read back by the `ktx2` crate's parser (whose checks
//! we did not write) and by envmap's own loader; bad files refused with a reason; the
//! baked maps against the prefilter and the harmonics they come from.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_core::bake::{DIFFUSE_SIZE, bake};
use envmap_core::cube::Face;
use envmap_core::ibl::{Needs, PreparedEnvironment, irradiance_over_pi};
use envmap_core::ktx::{self, KtxFormat, KtxWrite, unpack_rgb9e5};
use envmap_core::load::ktx2 as reader;
use envmap_core::load::{EnvError, LoadOptions, load_path};
use envmap_core::mips::MipChain;
use envmap_core::{CubeMap, color::srgb8_to_linear};
use envmap_testkit::data as testdata;
use glam::Vec3;
use half::f16;
use std::path::Path;

fn write(format: KtxFormat, zstd: bool) -> KtxWrite {
    KtxWrite { format, zstd, metadata: vec![("envmap.test".into(), "yes".into())] }
}

fn creek() -> Option<CubeMap> {
    let dir = testdata::data("cubemaps/Creek")?;
    let opts = LoadOptions { face_size: Some(64), ..LoadOptions::default() };
    Some(load_path(&dir, &opts).unwrap().cube)
}

fn venice() -> Option<CubeMap> {
    let path = testdata::data("hdri/venice_sunset_1k.hdr")?;
    let opts = LoadOptions { face_size: Some(32), ..LoadOptions::default() };
    Some(load_path(&path, &opts).unwrap().cube)
}

/// The texel bytes of level `i` as the `ktx2` crate hands them out, decompressed with
/// ruzstd's streaming decoder when the file is supercompressed.
fn level_data(reader: &ktx2::Reader<&[u8]>, i: usize) -> Vec<u8> {
    let level = reader.levels().nth(i).unwrap();
    match reader.header().supercompression_scheme {
        None => level.data.to_vec(),
        Some(ktx2::SupercompressionScheme::Zstandard) => {
            let mut out = Vec::new();
            let mut src = level.data;
            let mut dec = ruzstd::decoding::StreamingDecoder::new(&mut src).unwrap();
            std::io::Read::read_to_end(&mut dec, &mut out).unwrap();
            assert_eq!(out.len() as u64, level.uncompressed_byte_length);
            out
        }
        Some(other) => panic!("unexpected supercompression {other:?}"),
    }
}

#[test]
fn files_parse_with_the_ktx2_crate_and_hold_every_texel() {
    let Some(ldr) = creek() else { return };
    let Some(hdr) = venice() else { return };
    let chain = MipChain::build(hdr.clone());
    let levels = chain.levels();
    for (format, zstd) in [
        (KtxFormat::Rgba16f, false),
        (KtxFormat::Rgba16f, true),
        (KtxFormat::Rgb9e5, false),
        (KtxFormat::Rgb9e5, true),
    ] {
        let bytes = ktx::encode_cube(levels, &write(format, zstd)).unwrap();
        let reader = ktx2::Reader::new(bytes.as_slice()).unwrap();
        let h = reader.header();
        assert_eq!((h.pixel_width, h.pixel_height, h.pixel_depth), (32, 32, 0));
        assert_eq!((h.face_count, h.layer_count, h.level_count), (6, 0, 6));
        assert_eq!(h.supercompression_scheme.is_some(), zstd);
        let dfd = reader.basic_dfd().unwrap();
        assert_eq!(dfd.transfer_function, Some(ktx2::TransferFunction::Linear), "{format:?}");
        assert_eq!(dfd.color_model, Some(ktx2::ColorModel::RGBSDA));
        let kv: Vec<(String, Vec<u8>)> =
            reader.key_value_data().map(|(k, v)| (k.to_string(), v.to_vec())).collect();
        assert!(kv.iter().any(|(k, v)| k == "KTXwriter" && v.starts_with(b"envmap ")), "{kv:?}");
        assert!(kv.iter().any(|(k, v)| k == "envmap.test" && v == b"yes\0"));
        // Level data is stored smallest level first, each aligned when not compressed.
        let offsets: Vec<u64> =
            reader.levels().map(|l| l.data.as_ptr() as u64 - bytes.as_ptr() as u64).collect();
        assert!(offsets.windows(2).all(|w| w[0] > w[1]), "{offsets:?}");
        if !zstd {
            assert!(offsets.iter().all(|o| o % format.texel_bytes().max(4) as u64 == 0), "{offsets:?}");
        }
        for (i, level) in levels.iter().enumerate() {
            let data = level_data(&reader, i);
            let n = level.size() as usize;
            assert_eq!(data.len(), 6 * n * n * format.texel_bytes());
            for face in Face::ALL {
                for (x, y) in [(0, 0), (n - 1, 0), (n / 2, n / 3), (n - 1, n - 1)] {
                    let at = ((face.layer() * n + y) * n + x) * format.texel_bytes();
                    let want = level.texel(face, x as u32, y as u32);
                    let got = match format {
                        KtxFormat::Rgba16f => {
                            let c = |k: usize| {
                                f16::from_le_bytes([data[at + 2 * k], data[at + 2 * k + 1]]).to_f32()
                            };
                            assert_eq!(c(3), 1.0);
                            Vec3::new(c(0), c(1), c(2))
                        }
                        _ => unpack_rgb9e5(u32::from_le_bytes(data[at..at + 4].try_into().unwrap())),
                    };
                    // Half floats keep 11 significant bits; rgb9e5 9 bits of the largest channel.
                    let tol = match format {
                        KtxFormat::Rgba16f => want.abs() / 1024.0 + 1e-7,
                        _ => Vec3::splat(want.max_element() / 256.0 + 1e-7),
                    };
                    assert!(
                        (got - want).abs().cmple(tol).all(),
                        "{format:?} level {i} {face} ({x},{y}): {got} vs {want}"
                    );
                }
            }
        }
    }
    // 8-bit sRGB: the codes themselves, with the sRGB transfer function declared.
    let bytes = ktx::encode_cube(std::slice::from_ref(&ldr), &write(KtxFormat::Rgba8Srgb, false)).unwrap();
    let reader = ktx2::Reader::new(bytes.as_slice()).unwrap();
    assert_eq!(reader.header().format, Some(ktx2::Format::R8G8B8A8_SRGB));
    assert_eq!(reader.basic_dfd().unwrap().transfer_function, Some(ktx2::TransferFunction::SRGB));
    let data = level_data(&reader, 0);
    let faces: Vec<u8> = Face::ALL.iter().flat_map(|f| ldr.face_srgb8(*f).unwrap().to_vec()).collect();
    assert_eq!(data, faces);
    // And an HDR cube is refused as 8-bit, rather than clamped without a word.
    assert!(ktx::encode_cube(&[hdr], &write(KtxFormat::Rgba8Srgb, false)).is_err());
}

#[test]
fn envmap_loads_its_own_files_back() {
    let Some(ldr) = creek() else { return };
    let Some(hdr) = venice() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for (cube, format, zstd) in [
        (&ldr, KtxFormat::Rgba8Srgb, true),
        (&hdr, KtxFormat::Rgba16f, false),
        (&hdr, KtxFormat::Rgb9e5, true),
    ] {
        let chain = MipChain::build(cube.clone());
        let path = tmp.path().join(format!("{}-{zstd}.ktx2", format.name()));
        std::fs::write(&path, ktx::encode_cube(chain.levels(), &write(format, zstd)).unwrap()).unwrap();
        let back = load_path(&path, &LoadOptions::default()).unwrap().cube;
        assert_eq!(back.size(), cube.size());
        assert_eq!(back.is_hdr(), format.is_hdr());
        if format == KtxFormat::Rgba8Srgb {
            assert_eq!(back.texels(), cube.texels(), "8-bit texels come back exactly");
        }
        for face in Face::ALL {
            for (x, y) in [(0, 0), (5, 17), (cube.size() - 1, cube.size() - 1)] {
                let (a, b) = (back.texel(face, x, y), cube.texel(face, x, y));
                assert!(
                    (a - b).abs().max_element() <= b.max_element() / 256.0 + 1e-6,
                    "{format:?} {face}: {a} {b}"
                );
            }
        }
        // --face-size picks a stored level; a size that is not stored is named.
        let opts = LoadOptions { face_size: Some(cube.size() / 4), ..LoadOptions::default() };
        let loaded = load_path(&path, &opts).unwrap();
        assert_eq!(loaded.cube.size(), cube.size() / 4);
        assert!(loaded.notes[0].contains("mip level 2"), "{:?}", loaded.notes);
        let opts = LoadOptions { face_size: Some(7), ..LoadOptions::default() };
        let e = load_path(&path, &opts).unwrap_err().to_string();
        assert!(e.contains("has no level of face size 7"), "{e}");
    }
}

/// Overwrite a little-endian u32 of a file's bytes.
fn poke(bytes: &mut [u8], at: usize, v: u32) {
    bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

fn load_bytes(bytes: &[u8], opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    reader::load_bytes(Path::new("bad.ktx2"), bytes, opts).map(|l| l.cube)
}

#[test]
fn bad_files_are_refused_with_a_reason() {
    let cube = CubeMap::from_fn_linear(8, "t", true, |d| d.abs());
    let good = ktx::encode_cube(std::slice::from_ref(&cube), &write(KtxFormat::Rgba16f, false)).unwrap();
    let opts = LoadOptions::default();
    let refused = |bytes: &[u8], want: &str| {
        let e = load_bytes(bytes, &opts).unwrap_err().to_string();
        assert!(e.starts_with("bad.ktx2: ") && e.contains(want), "{e}");
    };
    refused(&good[..good.len() - 1], "not a valid KTX2 file");
    refused(&good[..40], "not a valid KTX2 file");
    refused(b"not a ktx2 file at all, just some words and more words", "not a valid KTX2 file");
    let mut b = good.clone();
    poke(&mut b, 36, 1); // faceCount
    refused(&b, "not a cube map");
    let mut b = good.clone();
    poke(&mut b, 24, 4); // pixelHeight
    refused(&b, "must be square");
    let mut b = good.clone();
    poke(&mut b, 12, 37); // R8G8B8A8_UNORM
    refused(&b, "is not one envmap reads");
    let mut b = good.clone();
    poke(&mut b, 20, 16); // pixelWidth, so that level 0 is too short
    poke(&mut b, 24, 16);
    refused(&b, "mip level 0 holds");
    // A texel block dimension of 255 (the ktx2 crate would panic adding one to it): refused
    // before the crate parses it, which matters in the browser, where a panic aborts.
    let mut b = good.clone();
    let dims = ktx2::Header::LENGTH + ktx2::LevelIndex::LENGTH + 4 + 8 + 4;
    b[dims] = 255;
    refused(&b, "a texel block dimension of 256");
    let mut b = good.clone();
    poke(&mut b, 40, 9); // levelCount beyond the index and the chain
    refused(&b, "");

    // A supercompressed file that claims huge faces: its tiny data would decompress to
    // gigabytes. The budget refuses it before anything is allocated.
    let small = ktx::encode_cube(&[cube], &write(KtxFormat::Rgba16f, true)).unwrap();
    let mut b = small.clone();
    poke(&mut b, 20, 16384);
    poke(&mut b, 24, 16384);
    let level0 = ktx2::Header::LENGTH + 16; // uncompressedByteLength of level 0
    b[level0..level0 + 8].copy_from_slice(&(6u64 * 16384 * 16384 * 8).to_le_bytes());
    let e = load_bytes(&b, &opts).unwrap_err().to_string();
    assert!(e.contains("over the memory budget of 1 GiB"), "{e}");
    // Half floats can hold NaN, infinity and negative values: they become black, counted
    // in a note; a full float over the largest half float becomes it (in a 32-bit file).
    let mut data = vec![0.5f32; 6 * 4 * 4 * 4];
    data[0] = f32::NAN;
    data[5] = f32::INFINITY;
    data[10] = -65504.0;
    let nan = CubeMap::from_linear_f32(4, data, "nan").unwrap();
    let b = ktx::encode_cube(&[nan], &write(KtxFormat::Rgba16f, false)).unwrap();
    let loaded = reader::load_bytes(Path::new("nan.ktx2"), &b, &opts).unwrap();
    assert_eq!(loaded.cube.texel(Face::PosX, 0, 0), Vec3::new(0.0, 0.5, 0.5));
    assert_eq!(loaded.cube.texel(Face::PosX, 1, 0), Vec3::new(0.5, 0.0, 0.5));
    assert_eq!(loaded.cube.texel(Face::PosX, 2, 0), Vec3::new(0.5, 0.5, 0.0));
    assert!(loaded.notes[0].contains("3 texel values out of range replaced"), "{:?}", loaded.notes);
    // Garbage in place of the Zstandard frame.
    let mut b = small.clone();
    let start = b.len() - 20;
    b[start..].fill(0xA5);
    let e = load_bytes(&b, &opts).unwrap_err().to_string();
    assert!(e.contains("cannot decompress") || e.contains("decompressed to"), "{e}");
}

#[test]
fn baked_maps_are_the_prefilter_and_the_harmonics() {
    let Some(env) = venice() else { return };
    let baked = bake(env.clone());
    let prepared = PreparedEnvironment::with(env, Needs { mips: true, prefiltered: false, sh9: true });
    // The engines' layout: roughness i / (levels - 1).
    let chain =
        envmap_core::ibl::prefilter_with(prepared.mips().unwrap(), envmap_core::ibl::engine_level_roughness);
    assert_eq!(baked.specular.len(), chain.len());
    for (a, b) in baked.specular.iter().zip(chain) {
        assert_eq!(a.size(), b.size());
        for face in Face::ALL {
            let (x, y) = (a.size() / 2, a.size() / 3);
            assert!((a.texel(face, x, y) - b.texel(face, x, y)).length() < 1e-4);
        }
    }
    // The diffuse cube is E(n)/π of the world normal its texel faces, with its mip chain.
    assert_eq!(baked.diffuse[0].size(), DIFFUSE_SIZE);
    assert_eq!(baked.diffuse.last().unwrap().size(), 1);
    let irr = prepared.irradiance().unwrap();
    let c = baked.diffuse[0].texel(Face::PosY, DIFFUSE_SIZE / 2, DIFFUSE_SIZE / 2);
    let up = irradiance_over_pi(&irr, Vec3::Y);
    assert!((c - up).length() < 0.02 * up.length(), "{c} {up}");
    // Venice at sunset: the sky above is brighter than the ground below.
    let down = baked.diffuse[0].texel(Face::NegY, DIFFUSE_SIZE / 2, DIFFUSE_SIZE / 2);
    assert!(c.length() > down.length(), "{c} {down}");
    // An 8-bit environment is filtered in floats: a blurred level has values between codes.
    let Some(ldr) = creek() else { return };
    let baked = bake(ldr);
    assert!(baked.specular.iter().all(CubeMap::is_hdr));
    let last = baked.specular.last().unwrap();
    let blurred = last.texel(Face::PosX, last.size() / 2, last.size() / 2);
    let codes = |v: f32| (0..=255u8).any(|k| (srgb8_to_linear([k, k, k]).x - v).abs() < 1e-7);
    assert!(!(codes(blurred.x) && codes(blurred.y) && codes(blurred.z)), "{blurred}");
}

/// The hardening issue's row: a level with Zstandard supercompression cost 256 MiB under a
/// 16 MiB budget, the decoder's window (up to 128 MiB, as the frame asks) not counted. A
/// frame asking for a window over what the budget leaves is refused, naming both; under
/// a budget that holds it, it decodes.
#[test]
fn a_zstandard_window_is_held_to_the_memory_budget() {
    // 384 zero bytes (one level of 4 x 4 RGBA8 faces) compressed by the zstandard
    // library with a 128 MiB window and no content size, so the window is the frame's own.
    const FRAME: [u8; 18] = [
        0x28, 0xb5, 0x2f, 0xfd, 0x00, 0x88, 0x4d, 0x00, 0x00, 0x10, 0x00, 0x00, 0x01, 0x00, 0x7b, 0x2a, 0xc0,
        0x02,
    ];
    let cube = CubeMap::from_srgb8(4, vec![9u8; 6 * 4 * 4 * 4], "nine").unwrap();
    let file = ktx::encode_cube(&[cube], &write(KtxFormat::Rgba8Srgb, true)).unwrap();
    let u64_at = |b: &[u8], at: usize| u64::from_le_bytes(b[at..at + 8].try_into().unwrap()) as usize;
    let level0 = ktx2::Header::LENGTH;
    let (offset, length) = (u64_at(&file, level0), u64_at(&file, level0 + 8));
    assert_eq!(offset + length, file.len(), "the one level is the file's end");
    let mut hostile = file[..offset].to_vec();
    hostile.extend_from_slice(&FRAME);
    hostile[level0 + 8..level0 + 16].copy_from_slice(&(FRAME.len() as u64).to_le_bytes());
    let small = LoadOptions { memory_budget: 16 << 20, ..LoadOptions::default() };
    let e = reader::load_bytes(Path::new("window.ktx2"), &hostile, &small).unwrap_err().to_string();
    assert!(e.contains("Zstandard window of 128 MiB") && e.contains("memory budget of 16 MiB"), "{e}");
    // The default budget holds the window: the level decodes, to black.
    let loaded = reader::load_bytes(Path::new("window.ktx2"), &hostile, &LoadOptions::default()).unwrap();
    assert_eq!(loaded.cube.texel(Face::PosX, 0, 0), Vec3::ZERO);
}
