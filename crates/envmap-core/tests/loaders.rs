//! Loading real cube maps and panoramas, layouts round-tripping, and bad input.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_testkit::data as testdata;
use envmap_testkit::files::{crc32, png_header_only};

use envmap_core::cube::{Face, cube_to_world, face_uv_to_dir};
use envmap_core::load::{Decoded, EnvError, Layout, LoadOptions, decode_image, load_environment, load_path};
use envmap_core::{CubeMap, color::srgb8_to_linear};
use glam::{Vec2, Vec3};
use std::path::Path;

fn opts() -> LoadOptions {
    LoadOptions::default()
}

#[test]
fn six_face_folders_load() {
    for name in ["Creek", "SaintLazarusChurch"] {
        let Some(dir) = testdata::data(&format!("cubemaps/{name}")) else { return };
        let cube = load_path(&dir, &opts()).unwrap().cube;
        assert_eq!(cube.size(), 512, "{name}");
        assert!(!cube.is_hdr());
        // Each face equals its file, pixel for pixel.
        for (face, file) in Face::ALL.iter().zip(["posx", "negx", "posy", "negy", "posz", "negz"]) {
            let img = image::open(dir.join(format!("{file}.jpg"))).unwrap().into_rgba8();
            assert_eq!(cube.face_srgb8(*face).unwrap(), img.as_raw().as_slice(), "{name} {file}");
        }
    }
}

#[test]
fn vertical_strip_loads_in_layer_order() {
    let Some(path) = testdata::data("cubemaps/single-image/Ryfjallet_cubemap.png") else { return };
    let cube = load_path(&path, &opts()).unwrap().cube;
    assert_eq!(cube.size(), 256);
    let img = image::open(&path).unwrap().into_rgba8();
    for face in Face::ALL {
        let y0 = face.layer() as u32 * 256;
        for (x, y) in [(0, 0), (17, 200), (255, 255)] {
            let p = img.get_pixel(x, y0 + y).0;
            assert_eq!(cube.texel(face, x, y), srgb8_to_linear([p[0], p[1], p[2]]));
        }
    }
}

#[test]
fn panoramas_load_as_hdr_and_map_unmirrored() {
    let Some(dir) = testdata::data("hdri") else { return };
    for name in ["venice_sunset_1k.hdr", "royal_esplanade_1k.hdr", "dresden_square_1k.hdr"] {
        let path = dir.join(name);
        let cube = load_path(&path, &opts()).unwrap().cube;
        assert!(cube.is_hdr(), "{name}");
        assert_eq!(cube.size(), 256, "{name}: face size defaults to width / 4");
        let Decoded::Hdr(pano) = decode_image(&path, &opts()).unwrap() else { panic!("{name} is not HDR") };
        // Texel centres of the cube against bilinear reads of the panorama at the same
        // direction, through the documented mapping.
        for face in Face::ALL {
            for (x, y) in [(10u32, 20u32), (128, 128), (200, 31)] {
                let uv = Vec2::new((x as f32 + 0.5) / 256.0, (y as f32 + 0.5) / 256.0);
                let d = cube_to_world(face_uv_to_dir(face, uv).normalize());
                let puv = envmap_core::load::equirect_uv(d);
                // Bilinear, written out independently: wrap in x, clamp in y.
                let (fx, fy) = (puv.x * 1024.0 - 0.5, (puv.y * 512.0 - 0.5).clamp(0.0, 511.0));
                let (x0, y0) = (fx.floor(), fy.floor());
                let at = |x: f32, y: f32| {
                    let p = pano.get_pixel((x as i32).rem_euclid(1024) as u32, (y as u32).min(511)).0;
                    Vec3::new(p[0], p[1], p[2])
                };
                let (ax, ay) = (fx - x0, fy - y0);
                let want = (at(x0, y0) * (1.0 - ax) + at(x0 + 1.0, y0) * ax) * (1.0 - ay)
                    + (at(x0, y0 + 1.0) * (1.0 - ax) + at(x0 + 1.0, y0 + 1.0) * ax) * ay;
                let got = cube.texel(face, x, y);
                assert!(
                    (got - want).abs().max_element() < 1e-4 * want.max_element().max(1.0),
                    "{name} {face} ({x},{y}): {got} vs {want}"
                );
            }
        }
        let custom = load_path(&path, &LoadOptions { face_size: Some(64), ..opts() }).unwrap().cube;
        assert_eq!(custom.size(), 64);
        // Mean radiance is preserved by the conversion (within resampling error).
        let (a, b) = (cube.mean_radiance(), custom.mean_radiance());
        assert!((a - b).abs().max_element() < 0.05 * a.max_element(), "{name}: {a} vs {b}");
    }
}

fn write(img: &image::DynamicImage, path: &Path) {
    img.save(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}

#[test]
fn layouts_round_trip_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let mut sources: Vec<CubeMap> = vec![envmap_core::builtin::debug(32)];
    if let Some(dir) = testdata::data("cubemaps/Creek") {
        sources.push(load_path(&dir, &opts()).unwrap().cube);
    }
    for cube in &sources {
        for layout in
            [Layout::HorizontalCross, Layout::VerticalCross, Layout::HorizontalStrip, Layout::VerticalStrip]
        {
            let img = cube.to_layout_image(layout).unwrap();
            let path = tmp.path().join(format!("{layout}.png").replace(' ', "-"));
            write(&img, &path);
            let back = load_path(&path, &opts()).unwrap().cube;
            assert_eq!(back.size(), cube.size(), "{layout}");
            assert_eq!(back.texels(), cube.texels(), "{layout} of {}", cube.label());
        }
    }
    // HDR survives a float EXR cross exactly too.
    let hdr = CubeMap::from_fn_linear(16, "hdr", true, |d| (d + Vec3::ONE) * 2.5);
    let path = tmp.path().join("cross.exr");
    write(&hdr.to_layout_image(Layout::HorizontalCross).unwrap(), &path);
    let back = load_path(&path, &opts()).unwrap().cube;
    assert!(back.is_hdr());
    assert_eq!(back.texels(), hdr.texels());
    assert!(hdr.to_layout_image(Layout::Equirect).is_none());
}

/// Crosses made outside envmap (`scripts/make-crosses.py`, its layout written from the
/// Vulkan specification's face table and checked edge by edge there) from six real faces
/// load as exactly those faces: a mistake in envmap's own layout table shows here, where a
/// cross envmap wrote and read back would pass it both ways.
#[test]
fn crosses_made_outside_envmap_load_as_their_faces() {
    let Some(dir) = testdata::data("cubemaps/cross-check") else { return };
    let faces = load_path(&dir.join("faces"), &opts()).unwrap().cube;
    assert_eq!(faces.size(), 64);
    // The layout is told by the image's shape: 4:3 horizontal, 3:4 vertical.
    for file in ["horizontal-cross.png", "vertical-cross.png"] {
        let cross = load_path(&dir.join(file), &opts()).unwrap().cube;
        assert_eq!(cross.size(), faces.size(), "{file}");
        assert!(
            cross.texels() == faces.texels(),
            "{file}: the faces envmap reads from it are not the six it was made of"
        );
    }
}

#[test]
fn invalid_images_give_errors_not_panics() {
    let Some(dir) = testdata::data("images-invalid") else { return };
    let files: Vec<_> = testdata::files_under(&dir)
        .into_iter()
        .filter(|p| {
            let e = p.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
            matches!(e.as_deref(), Some("png" | "jpg" | "jpeg"))
        })
        .collect();
    assert!(files.len() >= 30, "expected the 33 malformed images, found {}", files.len());
    let mut decoded = Vec::new();
    for path in &files {
        // Loading it as an environment must fail, whatever the reason.
        let err = load_path(path, &opts()).expect_err(&path.display().to_string());
        let msg = err.to_string();
        let name = path.file_name().unwrap().to_string_lossy();
        assert!(msg.contains(name.as_ref()), "error does not name the file: {msg}");
        assert!(!msg.contains('\n'), "one line: {msg}");
        if decode_image(path, &opts()).is_ok() {
            decoded.push(name.into_owned());
        }
    }
    // The decoders accept a few files whose only fault is a checksum or a predictor value
    // (Pillow decodes the same three); those still fail as environments (they are not
    // 2:1, 4:3, ... images). Everything else must be a decode error.
    decoded.sort();
    let tolerated = ["dc-predictor-overflow.jpg", "x_interlaced_chck.png", "xcsn0g01.png"];
    for d in &decoded {
        assert!(tolerated.contains(&d.as_str()), "{d} decoded although it is corrupt");
    }
    eprintln!("decoders accepted {} of {} malformed files: {decoded:?}", decoded.len(), files.len());
}

fn save_png(path: &Path, w: u32, h: u32, rgb: [u8; 3]) {
    image::RgbImage::from_pixel(w, h, image::Rgb(rgb)).save(path).unwrap();
}

#[test]
fn folder_errors_name_the_face_and_file() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    // Empty folder.
    let e = load_path(d, &opts()).unwrap_err();
    assert!(matches!(e, EnvError::NoFaces { .. }), "{e}");
    assert!(e.to_string().contains("posx/negx"), "{e}");
    // Five faces: the missing one is named.
    for n in ["posx", "negx", "posy", "posz", "negz"] {
        save_png(&d.join(format!("{n}.png")), 8, 8, [10, 20, 30]);
    }
    let e = load_path(d, &opts()).unwrap_err();
    assert!(matches!(e, EnvError::MissingFace { face: Face::NegY, .. }), "{e}");
    assert!(e.to_string().contains("missing cube face -Y") && e.to_string().contains("negy"), "{e}");
    // Sixth face of another size: both sizes and both files named.
    save_png(&d.join("negy.png"), 16, 16, [10, 20, 30]);
    let e = load_path(d, &opts()).unwrap_err().to_string();
    assert!(e.contains("negy.png is 16x16") && e.contains("posx.png is 8x8"), "{e}");
    // Not square.
    save_png(&d.join("negy.png"), 8, 9, [10, 20, 30]);
    let e = load_path(d, &opts()).unwrap_err().to_string();
    assert!(e.contains("negy.png") && e.contains("not square: 8x9"), "{e}");
    // Two candidates for one face.
    save_png(&d.join("negy.png"), 8, 8, [10, 20, 30]);
    std::fs::copy(d.join("negy.png"), d.join("NEGY.jpg")).unwrap();
    let e = load_path(d, &opts()).unwrap_err().to_string();
    assert!(e.contains("more than one file for cube face -Y"), "{e}");
    std::fs::remove_file(d.join("NEGY.jpg")).unwrap();
    // Complete: loads.
    let cube = load_path(d, &opts()).unwrap().cube;
    assert_eq!(cube.size(), 8);
    // A face that is not an image.
    std::fs::write(d.join("posy.png"), b"this is not a png").unwrap();
    let e = load_path(d, &opts()).unwrap_err();
    assert!(matches!(e, EnvError::Decode { .. }), "{e}");
    assert!(e.to_string().contains("posy.png: cannot decode image"), "{e}");
}

#[test]
fn other_naming_schemes_and_hdr_faces() {
    let tmp = tempfile::tempdir().unwrap();
    for (i, n) in ["right", "left", "top", "bottom", "front", "back"].iter().enumerate() {
        save_png(&tmp.path().join(format!("{n}.png")), 4, 4, [i as u8 * 40, 0, 0]);
    }
    let cube = load_path(tmp.path(), &opts()).unwrap().cube;
    for face in Face::ALL {
        assert_eq!(cube.texel(face, 1, 1), srgb8_to_linear([face.layer() as u8 * 40, 0, 0]));
    }
    // px..nz with one float face makes the whole cube HDR.
    let tmp = tempfile::tempdir().unwrap();
    for n in ["px", "nx", "py", "ny", "pz"] {
        save_png(&tmp.path().join(format!("{n}.png")), 4, 4, [255, 255, 255]);
    }
    let hdr = image::Rgb32FImage::from_pixel(4, 4, image::Rgb([4.0, 2.0, 1.0]));
    image::DynamicImage::ImageRgb32F(hdr).save(tmp.path().join("nz.exr")).unwrap();
    let cube = load_path(tmp.path(), &opts()).unwrap().cube;
    assert!(cube.is_hdr());
    assert_eq!(cube.texel(Face::NegZ, 0, 0), Vec3::new(4.0, 2.0, 1.0));
    assert!((cube.texel(Face::PosX, 0, 0) - Vec3::ONE).abs().max_element() < 1e-6);
}

#[test]
fn single_image_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("odd.png");
    save_png(&p, 30, 20, [0, 0, 0]);
    let e = load_path(&p, &opts()).unwrap_err().to_string();
    assert!(e.contains("odd.png") && e.contains("30x20") && e.contains("horizontal cross 4:3"), "{e}");
    let forced = LoadOptions { layout: Some(Layout::VerticalStrip), ..opts() };
    let e = load_path(&p, &forced).unwrap_err().to_string();
    assert!(e.contains("not a vertical strip") && e.contains("1:6"), "{e}");
    let e = load_environment(tmp.path().join("nope.hdr").to_str().unwrap(), &opts()).unwrap_err();
    assert!(matches!(e, EnvError::NotFound(_)), "{e}");
}

#[test]
fn size_caps_stop_huge_headers_before_allocating() {
    // A valid PNG header claiming 100000 x 50000 pixels, with no data behind it.
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("huge.png");
    let mut png = Vec::new();
    png.extend_from_slice(b"\x89PNG\r\n\x1a\n");
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(b"IHDR");
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&50_000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    png.extend_from_slice(&13u32.to_be_bytes());
    png.extend_from_slice(&ihdr);
    png.extend_from_slice(&crc32(&ihdr).to_be_bytes());
    std::fs::write(&p, &png).unwrap();
    let e = load_path(&p, &opts()).unwrap_err();
    assert!(matches!(e, EnvError::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("huge.png: image too large"), "{e}");
    // A lower cap rejects an ordinary image too.
    let small = tmp.path().join("pano.png");
    save_png(&small, 64, 32, [1, 2, 3]);
    let capped = LoadOptions { max_dimension: 32, ..opts() };
    assert!(matches!(load_path(&small, &capped), Err(EnvError::TooLarge { .. })));
    assert!(load_path(&small, &opts()).is_ok());
}

#[test]
fn files_in_memory_load_like_files_on_disk() {
    use envmap_core::load::load_files;
    let cube = envmap_core::builtin::debug(16);
    // One image: a cross, encoded to PNG bytes.
    let mut png = Vec::new();
    cube.to_layout_image(Layout::HorizontalCross)
        .unwrap()
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let back = load_files(&[("cross.png".into(), png)], &opts()).unwrap().cube;
    assert_eq!(back.texels(), cube.texels());
    // Six faces named px..nz, in any order.
    let mut files = Vec::new();
    for (face, name) in Face::ALL.iter().zip(["px", "nx", "py", "ny", "pz", "nz"]).rev() {
        let mut bytes = Vec::new();
        cube.face_image(*face)
            .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .unwrap();
        files.push((format!("{name}.png"), bytes));
    }
    let back = load_files(&files, &opts()).unwrap().cube;
    assert_eq!(back.texels(), cube.texels());
    // Errors name the files.
    let e = load_files(&files[..3], &opts()).unwrap_err().to_string();
    assert!(e.contains("missing cube face"), "{e}");
    let e = load_files(&[("junk.jpg".into(), b"nope".to_vec())], &opts()).unwrap_err().to_string();
    assert!(e.starts_with("junk.jpg: cannot decode image"), "{e}");
    assert!(load_files(&[], &opts()).unwrap_err().to_string().contains("no files"));
}

/// A row of the hardening issue's table: six Radiance faces declaring 0x0 pixels used to
/// panic while assembling the cube. Now: an error that names a file.
#[test]
fn empty_faces_are_an_error_not_a_panic() {
    let tmp = tempfile::tempdir().unwrap();
    for name in ["posx", "negx", "posy", "negy", "posz", "negz"] {
        std::fs::write(
            tmp.path().join(format!("{name}.hdr")),
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 0\n",
        )
        .unwrap();
    }
    let e = load_environment(tmp.path().to_str().unwrap(), &LoadOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(text.contains(".hdr"), "names the file: {text}");
}

const FACES: [&str; 6] = ["posx", "negx", "posy", "negy", "posz", "negz"];

/// A row of the hardening issue's table: six solid 8192x8192 PNG faces (1.3 MB) took
/// 3.2 GB and 30 s before "GPU error: Out of Memory". Their headers alone now say that
/// they do not fit the budget, in one line with two ways on, before any decoding.
#[test]
fn faces_over_the_budget_are_refused_with_a_way_on() {
    let tmp = tempfile::tempdir().unwrap();
    for f in FACES {
        png_header_only(&tmp.path().join(format!("{f}.png")), 8192, 8192);
    }
    let start = std::time::Instant::now();
    let e = load_path(tmp.path(), &opts()).unwrap_err();
    assert!(start.elapsed() < std::time::Duration::from_secs(2), "{:?}", start.elapsed());
    let msg = e.to_string();
    assert!(matches!(e, EnvError::OverBudget { .. }), "{msg}");
    // Cube 1.5 GiB, one face decoding 448 MiB: 1.9 GiB of a 1 GiB budget; 4096 fits.
    assert!(msg.contains("needs 1.9 GiB of memory decoded, over the memory budget of 1 GiB"), "{msg}");
    assert!(msg.contains("--face-size 4096") && msg.contains("--memory-budget 2 GiB"), "{msg}");
    assert!(!msg.contains('\n'));
    // A smaller budget refuses smaller inputs the same way.
    let small = LoadOptions { memory_budget: 64 << 20, ..opts() };
    let e = load_path(tmp.path(), &LoadOptions { face_size: Some(4096), ..small }).unwrap_err();
    assert!(matches!(e, EnvError::OverBudget { .. }), "{e}");
}

/// `--face-size` reduces a face set while it decodes (it used to apply to panoramas
/// only): one face at full size at a time, within a budget the full cube exceeds. Each
/// reduced texel is the mean, in linear light, of the pixels it covers.
#[test]
fn face_size_reduces_faces_and_crosses_while_decoding() {
    let tmp = tempfile::tempdir().unwrap();
    let n = 512u32;
    for (i, f) in FACES.iter().enumerate() {
        // A face of its own colour, with a 2x2 checker of black and white in the corner.
        let img = image::RgbImage::from_fn(n, n, |x, y| match (x, y) {
            (0..2, 0..2) => image::Rgb(if (x + y) % 2 == 0 { [255; 3] } else { [0; 3] }),
            _ => image::Rgb([40 * i as u8, 200 - 30 * i as u8, 100]),
        });
        img.save(tmp.path().join(format!("{f}.png"))).unwrap();
    }
    // Full size: 6 MiB of cube; one face decoding: 1.75 MiB. A 4 MiB budget refuses it
    // and names a face size that fits.
    let budget = LoadOptions { memory_budget: 4 << 20, ..opts() };
    let e = load_path(tmp.path(), &budget).unwrap_err().to_string();
    assert!(e.contains("--face-size 256"), "{e}");
    let loaded = load_path(tmp.path(), &LoadOptions { face_size: Some(256), ..budget.clone() }).unwrap();
    let cube = loaded.cube;
    assert_eq!(cube.size(), 256);
    assert!(
        loaded.notes.iter().any(|n| n.contains("faces of 512x512 resampled to 256x256")),
        "{:?}",
        loaded.notes
    );
    for (i, face) in Face::ALL.iter().enumerate() {
        let want = srgb8_to_linear([40 * i as u8, 200 - 30 * i as u8, 100]);
        assert!((cube.texel(*face, 100, 100) - want).abs().max_element() < 1e-3, "{face:?}");
        // The checker became linear grey 0.5, not the code average.
        assert!((cube.texel(*face, 0, 0) - Vec3::splat(0.5)).abs().max_element() < 0.01);
    }
    // A horizontal cross of the same faces reduces the same way.
    let full = load_path(tmp.path(), &opts()).unwrap().cube;
    let cross = tmp.path().join("cross.png");
    full.to_layout_image(Layout::HorizontalCross).unwrap().save(&cross).unwrap();
    let from_cross = load_path(&cross, &LoadOptions { face_size: Some(256), ..opts() }).unwrap().cube;
    assert_eq!(from_cross.texels(), cube.texels());
    // And so does a vertical cross, whose −Z face is stored turned.
    let vcross = tmp.path().join("vcross.png");
    full.to_layout_image(Layout::VerticalCross).unwrap().save(&vcross).unwrap();
    let from_vcross = load_path(&vcross, &LoadOptions { face_size: Some(256), ..opts() }).unwrap().cube;
    assert_eq!(from_vcross.texels(), cube.texels());
}

/// A row of the hardening issue's table: an EXR panorama with one NaN and one +inf
/// texel rendered a metal sphere at roughness 0.3 black (NaN spread through mips,
/// prefilter and SH). They are replaced at load, counted in a note, and the picture is
/// the one the clean panorama gives.
#[test]
fn texels_out_of_range_are_replaced_and_counted() {
    use envmap_core::{F0, Needs, OrbitCamera, PreparedEnvironment, Scene, cpu};
    let tmp = tempfile::tempdir().unwrap();
    let clean = image::Rgba32FImage::from_fn(128, 64, |x, y| {
        image::Rgba([0.2 + x as f32 / 128.0, 0.5, 0.1 + y as f32 / 64.0, 1.0])
    });
    let mut bad = clean.clone();
    bad.put_pixel(10, 10, image::Rgba([f32::NAN, 0.5, 0.5, 1.0]));
    bad.put_pixel(70, 40, image::Rgba([f32::INFINITY, 0.5, 0.5, 1.0]));
    bad.put_pixel(100, 20, image::Rgba([0.5, -65504.0, 0.5, 1.0]));
    let (clean_path, bad_path) = (tmp.path().join("clean.exr"), tmp.path().join("bad.exr"));
    image::DynamicImage::ImageRgba32F(clean).save(&clean_path).unwrap();
    image::DynamicImage::ImageRgba32F(bad).save(&bad_path).unwrap();
    let loaded = load_path(&bad_path, &opts()).unwrap();
    assert!(loaded.notes.iter().any(|n| n.contains("3 texels out of range replaced")), "{:?}", loaded.notes);
    let CubeMap { .. } = loaded.cube;
    let render = |cube: CubeMap| {
        let mut scene = Scene::default();
        scene.material.f0 = F0::METAL;
        scene.material.roughness = 0.3;
        scene.diffuse_ibl = true;
        let env = PreparedEnvironment::with(cube, Needs::cpu_render(&scene));
        let settings = cpu::RenderSettings { width: 48, height: 32, samples: 1 };
        cpu::render(&scene, &OrbitCamera::default(), &env, &settings, None).unwrap()
    };
    let (got, want) = (render(loaded.cube), render(load_path(&clean_path, &opts()).unwrap().cube));
    let centre = got.get_pixel(24, 16).0;
    assert!(centre[..3].iter().any(|&c| c > 20), "the sphere is black: {centre:?}");
    // Two texels of 8192 changed: the pictures differ by little, and only near them.
    let diff: u64 = got.pixels().zip(want.pixels()).map(|(a, b)| a.0[0].abs_diff(b.0[0]) as u64).sum();
    assert!(diff < 48 * 32 * 4, "mean difference over 4 codes: {diff}");

    // The row: -65504 in one texel of 33 (a half float's most negative value, in
    // KTX2 and EXR) made a glossy metal sphere black. Now those texels are black, and the
    // sphere a little darker than the clean one.
    let mut speckled = image::Rgba32FImage::from_fn(128, 64, |x, y| {
        image::Rgba([0.2 + x as f32 / 128.0, 0.5, 0.1 + y as f32 / 64.0, 1.0])
    });
    let mut n = 0;
    for (i, px) in speckled.pixels_mut().enumerate() {
        if i % 33 == 0 {
            px.0 = [-65504.0, -65504.0, -65504.0, 1.0];
            n += 1;
        }
    }
    let speckled_path = tmp.path().join("negative.exr");
    image::DynamicImage::ImageRgba32F(speckled).save(&speckled_path).unwrap();
    let loaded = load_path(&speckled_path, &opts()).unwrap();
    assert!(
        loaded.notes.iter().any(|l| l.contains(&format!("{n} texels out of range"))),
        "{:?}",
        loaded.notes
    );
    let got = render(loaded.cube);
    let centre = got.get_pixel(24, 16).0;
    assert!(centre[..3].iter().any(|&c| c > 20), "the sphere is black: {centre:?}");
    let diff: u64 = got.pixels().zip(want.pixels()).map(|(a, b)| a.0[0].abs_diff(b.0[0]) as u64).sum();
    assert!(diff < 48 * 32 * 8, "mean difference over 8 codes: {diff}");

    // Over the largest half float: held at it, as the GPU's cube holds it.
    let mut hot = image::Rgba32FImage::from_pixel(64, 32, image::Rgba([0.5, 0.5, 0.5, 1.0]));
    hot.put_pixel(5, 5, image::Rgba([1e6, 0.5, 0.5, 1.0]));
    let hot_path = tmp.path().join("hot.exr");
    image::DynamicImage::ImageRgba32F(hot).save(&hot_path).unwrap();
    let loaded = load_path(&hot_path, &LoadOptions { face_size: Some(16), ..opts() }).unwrap();
    let envmap_core::cubemap::CubeTexels::LinearF32(texels) = loaded.cube.texels() else {
        panic!("an EXR is linear")
    };
    let max = texels.iter().fold(0.0f32, |m, &t| m.max(t));
    assert!(max <= envmap_core::load::MAX_TEXEL && max > 1000.0, "brightest texel {max}");
    assert!(loaded.notes.iter().any(|l| l.contains("1 texel out of range")), "{:?}", loaded.notes);
}

/// A review finding: a FIFO named `posx.png` hung the loader (and a folder of them is
/// what a hostile archive could unpack). Only regular files are opened.
#[cfg(unix)]
#[test]
fn a_pipe_named_like_a_face_is_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    for f in &FACES[1..] {
        save_png(&tmp.path().join(format!("{f}.png")), 4, 4, [1, 2, 3]);
    }
    let made = std::process::Command::new("mkfifo").arg(tmp.path().join("posx.png")).status();
    if !made.is_ok_and(|s| s.success()) {
        envmap_testkit::skip("mkfifo is not available");
        return;
    }
    let (tx, rx) = std::sync::mpsc::channel();
    let dir = tmp.path().to_path_buf();
    std::thread::spawn(move || {
        let _ = tx.send(load_path(&dir, &opts()).map(|_| ()).map_err(|e| e.to_string()));
    });
    let r = rx.recv_timeout(std::time::Duration::from_secs(10)).expect("the loader hung on a FIFO");
    let e = r.unwrap_err();
    assert!(e.contains("posx.png") && e.contains("not a regular file"), "{e}");
}

/// A load whose request was superseded stops at its next checkpoint (before decoding a
/// face, after each), so quick successive drops do not run several decodes at once.
#[test]
fn a_cancelled_load_stops() {
    let Some(dir) = testdata::data("cubemaps/Creek") else { return };
    let cancel = envmap_core::load::Cancel::new();
    let opts = LoadOptions { cancel: Some(cancel.clone()), ..opts() };
    assert!(load_path(&dir, &opts).is_ok(), "not cancelled: it loads");
    cancel.cancel();
    assert!(matches!(load_path(&dir, &opts), Err(EnvError::Cancelled)));
    let limits = envmap_core::model::ModelLimits { cancel: Some(cancel), ..Default::default() };
    if let Some(gltf) = testdata::data("gltf") {
        let e = envmap_core::model::load_model(&gltf.join("Fox/Fox.glb"), &limits).unwrap_err();
        assert!(e.to_string().contains("cancelled"), "{e}");
    }
}

/// A row of the hardening issue's table: six solid 4096x4096 PNG faces (0.2 MB) took
/// 12.7 s and 1.4 GB to render a 320x200 picture. They load within the default budget
/// (the cube is 384 MiB), exactly; and with `--face-size 512` into a cube of 512².
/// (Their time is a benchmark's to say: 1.5 s to a PNG on the 2-core VM, README.)
#[test]
fn six_4096_faces_load_within_the_budget() {
    let tmp = tempfile::tempdir().unwrap();
    for (i, f) in FACES.iter().enumerate() {
        save_png(&tmp.path().join(format!("{f}.png")), 4096, 4096, [30 * i as u8, 100, 200]);
    }
    let cube = load_path(tmp.path(), &opts()).unwrap().cube;
    assert_eq!(cube.size(), 4096);
    for (i, face) in Face::ALL.iter().enumerate() {
        let want = srgb8_to_linear([30 * i as u8, 100, 200]);
        assert!((cube.texel(*face, 4095, 17) - want).abs().max_element() < 1e-6);
    }
    drop(cube);
    let small = load_path(tmp.path(), &LoadOptions { face_size: Some(512), ..opts() }).unwrap().cube;
    assert_eq!(small.size(), 512);
    assert!((small.texel(Face::NegZ, 3, 300) - srgb8_to_linear([150, 100, 200])).abs().max_element() < 1e-3);
}

/// Found by fuzzing: a 548-byte OpenEXR file whose header declares blocks of 366 MB,
/// which the exr crate allocated before reading them (1 GB for another). Refused from
/// the header, before the decoder runs.
#[test]
fn an_exr_with_huge_blocks_is_refused_from_its_header() {
    let Some(f) = testdata::data("fuzz-regressions/env_image/exr-block-366mb.exr") else { return };
    let bytes = std::fs::read(f).unwrap();
    let small = LoadOptions { memory_budget: 64 << 20, ..opts() };
    let e = envmap_core::load::load_files(&[("x.exr".into(), bytes)], &small).unwrap_err();
    assert!(matches!(e, EnvError::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("x.exr: image too large: its blocks may hold"), "{e}");
}
