//! `envmap convert`, `envmap bake` and `envmap figures`, run as a user would: layouts
//! converted there and back give the same texels, baked files load, the figures show
//! what their captions say, and nothing is overwritten unasked.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_core::CubeMap;
use envmap_core::cube::Face;
use envmap_core::load::{LoadOptions, load_path};
use envmap_testkit::data as testdata;
use std::path::Path;
use std::process::Command;

mod support;
use support::{fails, ok};

fn load(path: &Path) -> CubeMap {
    load_path(path, &LoadOptions::default()).unwrap().cube
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn ldr_layouts_round_trip_texel_for_texel() {
    let Some(creek) = testdata::data("cubemaps/Creek") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let t = |name: &str| tmp.path().join(name);
    ok(&["convert", s(&creek), "--face-size", "64", "--out", s(&t("a.ktx2"))]);
    let a = load(&t("a.ktx2"));
    assert_eq!((a.size(), a.is_hdr()), (64, false));
    // Through every layout and back into KTX2.
    let steps: [(&str, &str, &[&str]); 6] = [
        ("a.ktx2", "h.png", &["--layout", "hcross"]),
        ("h.png", "v.png", &["--layout", "vcross"]),
        ("v.png", "hs.png", &["--layout", "hstrip"]),
        ("hs.png", "vs.png", &["--layout", "vstrip"]),
        ("vs.png", "faces", &[]),
        ("faces", "b.ktx2", &["--zstd", "--mips"]),
    ];
    for (from, to, extra) in steps {
        let (src, out) = (t(from), t(to));
        let mut args = vec!["convert", s(&src)];
        args.extend_from_slice(&["--out", s(&out)]);
        args.extend_from_slice(extra);
        ok(&args);
        let back = load(&out);
        assert_eq!(back.texels(), a.texels(), "{from} -> {to} changed texels");
    }
    // The cross has its faces where a cross has them: +Z in the middle of the middle row.
    let h = image::open(t("h.png")).unwrap().into_rgba8();
    assert_eq!((h.width(), h.height()), (256, 192));
    assert_eq!(
        &h.get_pixel(64 + 10, 64 + 20).0,
        &a.face_srgb8(Face::PosZ).unwrap()[(20 * 64 + 10) * 4..][..4]
    );
    // The mip chain went in: seven levels, 64 down to 1.
    let bytes = std::fs::read(t("b.ktx2")).unwrap();
    let reader = ktx2::Reader::new(bytes.as_slice()).unwrap();
    assert_eq!(reader.header().level_count, 7);
    assert!(reader.header().supercompression_scheme.is_some());
}

/// An 8-bit cube written to a float format (EXR, Radiance HDR) holds radiance: its sRGB
/// codes decoded, not the codes divided by 255, which would read back as light too bright
/// by up to 4.6x in the midtones.
#[test]
fn ldr_cubes_written_as_float_images_read_back_as_radiance() {
    let Some(creek) = testdata::data("cubemaps/Creek") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let t = |name: &str| tmp.path().join(name);
    ok(&["convert", s(&creek), "--face-size", "32", "--out", s(&t("c.png")), "--layout", "hcross"]);
    let ldr = load(&t("c.png"));
    assert!(!ldr.is_hdr());
    for layout in ["hcross", "vcross", "hstrip"] {
        let out = t(&format!("{layout}.exr"));
        ok(&["convert", s(&t("c.png")), "--out", s(&out), "--layout", layout]);
        let back = load(&out);
        assert!(back.is_hdr(), "{layout}: an EXR is linear");
        for face in Face::ALL {
            for (x, y) in [(0, 0), (5, 17), (31, 31), (16, 16)] {
                let (a, b) = (back.texel(face, x, y), ldr.texel(face, x, y));
                assert!((a - b).abs().max_element() <= 1e-5, "{layout} {face} ({x},{y}): {a} against {b}");
            }
        }
    }
    // A panorama resamples: its light is the cube's (the buggy codes / 255 are far off).
    ok(&["convert", s(&t("c.png")), "--out", s(&t("pano.exr")), "--layout", "panorama"]);
    let back = load(&t("pano.exr"));
    let (a, b) = (back.mean_radiance(), ldr.mean_radiance());
    assert!(
        (a - b).abs().max_element() <= 0.02 * b.max_element(),
        "panorama's mean {a} against the cube's {b}"
    );
    ok(&["convert", s(&t("c.png")), "--out", s(&t("pano.hdr")), "--layout", "panorama"]);
    let (a, b) = (load(&t("pano.hdr")).mean_radiance(), ldr.mean_radiance());
    assert!(
        (a - b).abs().max_element() <= 0.03 * b.max_element(),
        "Radiance panorama's mean {a} against {b}"
    );
}

#[test]
fn hdr_layouts_round_trip_and_panoramas_resample() {
    let Some(venice) = testdata::data("hdri/venice_sunset_1k.hdr") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let t = |name: &str| tmp.path().join(name);
    ok(&["convert", s(&venice), "--face-size", "64", "--out", s(&t("v.ktx2"))]);
    let v = load(&t("v.ktx2"));
    assert!(v.is_hdr());
    // Half floats to EXR's full floats and back are exact.
    ok(&["convert", s(&t("v.ktx2")), "--out", s(&t("v.exr")), "--layout", "vcross"]);
    ok(&["convert", s(&t("v.exr")), "--out", s(&t("exr-faces"))]);
    ok(&["convert", s(&t("exr-faces")), "--out", s(&t("v2.ktx2"))]);
    assert_eq!(load(&t("v2.ktx2")).texels(), v.texels());
    // Radiance .hdr keeps 8 bits of mantissa a texel.
    ok(&["convert", s(&t("v.ktx2")), "--out", s(&t("hdr-faces")), "--face-ext", "hdr"]);
    let r = load(&t("hdr-faces"));
    for face in Face::ALL {
        for (x, y) in [(0, 0), (31, 7), (63, 63)] {
            let (a, b) = (r.texel(face, x, y), v.texel(face, x, y));
            assert!(
                (a - b).abs().max_element() <= b.max_element() / 64.0 + 1e-6,
                "{face} ({x},{y}): {a} vs {b}"
            );
        }
    }
    // rgb9e5 loses a little more, within its 9 bits.
    ok(&["convert", s(&t("v.ktx2")), "--out", s(&t("v9.ktx2")), "--format", "rgb9e5", "--zstd"]);
    let nine = load(&t("v9.ktx2"));
    let (a, b) = (nine.texel(Face::PosY, 10, 10), v.texel(Face::PosY, 10, 10));
    assert!((a - b).abs().max_element() <= b.max_element() / 256.0, "{a} {b}");
    // Cube -> panorama -> cube: the same light up to resampling.
    ok(&["convert", s(&t("v.ktx2")), "--out", s(&t("pano.exr")), "--layout", "panorama"]);
    let pano = image::open(t("pano.exr")).unwrap();
    assert_eq!((pano.width(), pano.height()), (256, 128));
    ok(&["convert", s(&t("pano.exr")), "--out", s(&t("back.ktx2"))]);
    let back = load(&t("back.ktx2"));
    assert_eq!(back.size(), 64);
    let (mut err, mut total) = (0.0, 0.0);
    for face in Face::ALL {
        for y in 0..64 {
            for x in 0..64 {
                err += (back.texel(face, x, y) - v.texel(face, x, y)).abs().element_sum();
                total += v.texel(face, x, y).element_sum();
            }
        }
    }
    eprintln!("panorama round trip: {:.2} % of the radiance", 100.0 * err / total);
    assert!(err / total < 0.025, "panorama round trip differs by {:.1} %", 100.0 * err / total);
    // And the mean light (solid-angle weighted) is kept to within a thousandth.
    let (m0, m1) = (v.mean_radiance(), back.mean_radiance());
    eprintln!("mean light: {m0} before, {m1} after");
    assert!((m0 - m1).abs().max_element() < 0.001 * m0.max_element(), "{m0} {m1}");
}

#[test]
fn bake_writes_what_engines_load() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("baked");
    ok(&["bake", "builtin:sky", "--face-size", "64", "--out", s(&dir), "--format", "rgb9e5", "--zstd"]);
    let spec = std::fs::read(dir.join("specular.ktx2")).unwrap();
    let reader = ktx2::Reader::new(spec.as_slice()).unwrap();
    let h = reader.header();
    assert_eq!((h.pixel_width, h.face_count, h.level_count), (64, 6, 7));
    assert_eq!(h.format, Some(ktx2::Format::E5B9G9R9_UFLOAT_PACK32));
    let roughness = reader.key_value_data().find(|(k, _)| *k == "envmap.roughness").unwrap().1;
    assert!(String::from_utf8_lossy(roughness).contains("i / 6"));
    let diffuse = load(&dir.join("diffuse.ktx2"));
    assert_eq!(diffuse.size(), 32);
    // The sky is above: irradiance from +Y beats that from -Y.
    assert!(diffuse.texel(Face::PosY, 16, 16).length() > diffuse.texel(Face::NegY, 16, 16).length());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sh9.json")).unwrap()).unwrap();
    assert_eq!(json["irradiance_over_pi"].as_array().unwrap().len(), 9);
    // Again without --force: refused, and the files are untouched.
    let before = std::fs::read(dir.join("sh9.json")).unwrap();
    fails(&["bake", "builtin:debug", "--out", s(&dir)], 1, "already exists; use --force");
    assert_eq!(std::fs::read(dir.join("sh9.json")).unwrap(), before);
    ok(&["bake", "builtin:debug", "--face-size", "16", "--out", s(&dir), "--force"]);
    assert_ne!(std::fs::read(dir.join("sh9.json")).unwrap(), before);
}

#[test]
fn bad_conversions_fail_clearly_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let t = |name: &str| tmp.path().join(name);
    let Some(venice) = testdata::data("hdri/venice_sunset_1k.hdr") else { return };
    fails(&["convert", s(&venice), "--out", s(&t("v.png"))], 1, "HDR environment does not fit 8-bit PNG");
    fails(&["convert", s(&venice), "--out", s(&t("v.jpg"))], 1, "cannot write .jpg");
    fails(&["convert", s(&t("nope.hdr")), "--out", s(&t("x.ktx2"))], 1, "nope.hdr: no such file");
    fails(&["convert", "builtin:sky", "--out", s(&t("x.ktx2")), "--format", "bogus"], 2, "invalid value");
    fails(&["convert", s(&venice), "--out", s(&t("x.ktx2")), "--format", "rgba8-srgb"], 1, "HDR cube map");
    fails(&["bake", "builtin:sky", "--out", s(&t("b")), "--format", "rgba8-srgb"], 1, "HDR maps");
    fails(&["render", "--out", s(&t("c.png")), "--convention", "unreal"], 2, "expected envmap or threejs");
    // A panorama is 2:1: an odd width was written as 3x1 and then refused on reading.
    fails(
        &["convert", "builtin:sky", "--layout", "panorama", "--width", "3", "--out", s(&t("p.exr"))],
        2,
        "even",
    );
    // Outputs over the memory budget are refused before they are made (a 32768-wide
    // panorama of a 16-texel cube went past 4 GiB, an EXR cross of faces 3200 to 2.4 GiB).
    let wide_out = t("wide.exr");
    let wide = ["convert", "builtin:sky", "--face-size", "16", "--layout", "panorama", "--width", "32768"];
    let wide = [&wide[..], &["--out", s(&wide_out)]].concat();
    fails(
        &wide,
        1,
        "32768x16384 equirectangular panorama takes about 16 GiB to write, over the memory budget",
    );
    // No file was left behind by any of them, temporaries included.
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
    std::fs::write(t("mine.ktx2"), b"mine").unwrap();
    fails(&["convert", "builtin:sky", "--out", s(&t("mine.ktx2"))], 1, "already exists");
    assert_eq!(std::fs::read(t("mine.ktx2")).unwrap(), b"mine");
}

#[test]
fn figures_show_what_their_captions_say() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("figs");
    let args = ["figures", "--out", s(&dir), "--size", "160x120", "--frames", "1", "--backend", "cpu"];
    ok(&args);
    let fig = |name: &str| image::open(dir.join(name)).unwrap().into_rgb8();
    let centre = |name: &str| fig(name).get_pixel(80, 60).0.map(i32::from);
    // The skybox alone: no red object in the middle.
    let sky = centre("1-skybox.png");
    assert!(sky[0] < sky[2] + 30, "{sky:?}");
    // The F0 sweep: the red base colour fades as F0 grows and the environment takes over.
    let redness = |c: [i32; 3]| c[0] - (c[1] + c[2]) / 2;
    let (a, b, c) = (centre("4-f0-0.04.png"), centre("5-f0-0.1.png"), centre("6-f0-1.png"));
    assert!(redness(a) > redness(b) && redness(b) > redness(c) + 40, "{a:?} {b:?} {c:?}");
    // Environment mapping on changes the cube; off, it is Phong alone.
    assert_ne!(fig("7-cube-phong.png"), fig("8-cube-envmap.png"));
    // The sheet holds eight tiles in two rows, with captions: dark text on its light ground.
    let sheet = fig("contact-sheet.png");
    assert_eq!(sheet.width(), 4 * 320 + 5 * 12);
    let band = sheet.height() - 74..sheet.height() - 12;
    let dark = band.clone().flat_map(|y| (0..sheet.width()).map(move |x| (x, y)));
    let dark = dark.filter(|&(x, y)| sheet.get_pixel(x, y).0[0] < 120).count();
    assert!(dark > 500, "no caption text under the last row ({dark} dark pixels in rows {band:?})");
    // Again without --force: refused.
    fails(&args, 1, "already exists; use --force");

    // The hardening issue's rows: a figure of 1x16384 made a contact sheet of 56 GB and
    // aborted after writing eight figures; 1x1000 a sheet of 1340x640198. A tile is now
    // at most 320x480, so the sheet stays small whatever the figures' shape.
    let thin = tmp.path().join("thin");
    ok(&["figures", "--out", s(&thin), "--size", "1x16384", "--frames", "1", "--backend", "cpu"]);
    let sheet = image::open(thin.join("contact-sheet.png")).unwrap();
    assert!(
        sheet.width() == 4 * 320 + 5 * 12 && sheet.height() < 1400,
        "{}x{}",
        sheet.width(),
        sheet.height()
    );
    // Figures that would pass the memory budget are refused before any is drawn.
    let big = tmp.path().join("big");
    fails(&["figures", "--out", s(&big), "--size", "16384x16384"], 1, "over the memory budget of 1 GiB");
    assert!(!big.exists());
}

#[test]
fn files_made_for_threejs_show_there_what_envmap_shows() {
    let tmp = tempfile::tempdir().unwrap();
    let t = |name: &str| tmp.path().join(name);
    ok(&["convert", "builtin:debug", "--face-size", "32", "--out", s(&t("envmap.ktx2"))]);
    ok(&["convert", "builtin:debug", "--face-size", "32", "--for", "threejs", "--out", s(&t("three.ktx2"))]);
    let render = |env: &Path, convention: &str, out: &str| {
        let out = t(out);
        let size = ["--size", "96x64", "--backend", "cpu", "--f0", "metal"];
        let mut args = vec!["render", "--env", s(env), "--convention", convention, "--out", s(&out)];
        args.extend_from_slice(&size);
        ok(&args);
        image::open(out).unwrap().into_rgb8()
    };
    // three.js's lookup of the file made for it is envmap's lookup of the original.
    let mine = render(&t("envmap.ktx2"), "envmap", "mine.png");
    let theirs = render(&t("three.ktx2"), "threejs", "theirs.png");
    let worst =
        mine.pixels().zip(theirs.pixels()).map(|(a, b)| (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap());
    assert!(worst.max().unwrap() <= 1, "the two pictures differ");
    // Without the turn they do not.
    let wrong = render(&t("envmap.ktx2"), "threejs", "wrong.png");
    assert_ne!(mine, wrong);
    // Bake for three.js: the cube files turn, the harmonics (world directions) stay.
    ok(&["bake", "builtin:debug", "--face-size", "16", "--out", s(&t("b1"))]);
    ok(&["bake", "builtin:debug", "--face-size", "16", "--for", "threejs", "--out", s(&t("b2"))]);
    let sh = |d: &str| std::fs::read_to_string(t(d).join("sh9.json")).unwrap();
    let (sh1, sh2): (serde_json::Value, serde_json::Value) =
        (serde_json::from_str(&sh("b1")).unwrap(), serde_json::from_str(&sh("b2")).unwrap());
    assert_eq!(sh1["radiance"], sh2["radiance"]);
    let (d1, d2) = (load(&t("b1").join("diffuse.ktx2")), load(&t("b2").join("diffuse.ktx2")));
    assert_eq!(d1.turned_half_about_y().texels(), d2.texels());
}

/// The hardening issue's rows: a folder of faces whose later face failed (a full disk, a
/// file-size limit) kept the earlier faces; bake with --force into a folder where
/// `sh9.json` is a folder wrote two files and then failed. A file-size limit in a child
/// (`ulimit -f`, its signal ignored, so a write past it fails as on a full disk) stands in
/// for the full disk: the faces before the one that fails are staged, never moved into
/// place, and the folder the command made is gone.
#[cfg(unix)]
#[test]
fn a_failed_folder_output_leaves_nothing_behind() {
    let tmp = tempfile::tempdir().unwrap();
    let t = |name: &str| tmp.path().join(name);
    ok(&["convert", "builtin:sky", "--face-size", "128", "--out", s(&t("whole"))]);
    let size = |f: &str| std::fs::metadata(t("whole").join(f)).unwrap().len();
    let (first, third) = (size("px.png").max(size("nx.png")), size("py.png"));
    assert!(third > first + 1024, "the test needs py.png larger than px and nx: {first} {third}");
    // In 1024-byte blocks: px and nx fit, py does not.
    let blocks = first.div_ceil(1024) + 1;
    assert!(blocks * 1024 < third);
    let out = t("faces");
    let script = format!(
        "trap '' XFSZ; ulimit -f {blocks}; exec \"$0\" convert builtin:sky --face-size 128 --out \"$1\""
    );
    let o =
        Command::new("bash").args(["-c", &script, env!("CARGO_BIN_EXE_envmap"), s(&out)]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("py.png") && err.contains("File too large"), "{err}");
    assert!(!out.exists(), "left: {:?}", std::fs::read_dir(&out).map(|d| d.count()));
    // Into a folder of the user's: its own files stay as they were, and no face is added.
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let o =
        Command::new("bash").args(["-c", &script, env!("CARGO_BIN_EXE_envmap"), s(&out)]).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let left: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, ["notes.txt"], "{left:?}");
    // A full disk while writing an EXR is said as such (it said "Format error decoding").
    let exr = t("cross.exr");
    let script_exr = "trap '' XFSZ; ulimit -f 8; exec \"$0\" convert builtin:sky --face-size 128 --layout hcross --out \"$1\"";
    let o = Command::new("bash")
        .args(["-c", script_exr, env!("CARGO_BIN_EXE_envmap"), s(&exr)])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("cross.exr: cannot write it: File too large") && !err.contains("decoding"), "{err}");
    assert!(!exr.exists());
    // bake: a folder where sh9.json goes is refused before anything is written.
    let baked = t("baked");
    std::fs::create_dir_all(baked.join("sh9.json")).unwrap();
    fails(&["bake", "builtin:sky", "--face-size", "16", "--out", s(&baked), "--force"], 1, "is a folder");
    let left: Vec<_> = std::fs::read_dir(&baked).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, ["sh9.json"], "{left:?}");
}
