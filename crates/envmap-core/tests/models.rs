//! glTF models: real sample models load with the right counts; hostile and malformed
//! files give errors, never panics or hangs.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_testkit::data as testdata;

use envmap_core::model::{ModelLimits, load_model, load_model_bytes};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn limits() -> ModelLimits {
    ModelLimits::default()
}

#[test]
fn sample_models_load_with_their_counts() {
    let Some(dir) = testdata::data("gltf") else { return };
    // (file, vertices, triangles, textures, metallic-suggested F0)
    let cases = [
        ("Box/Box.glb", 24, 12, 0, 0.04),
        ("BoxInterleaved/BoxInterleaved.glb", 24, 12, 0, 1.0),
        ("BoxTextured/BoxTextured.glb", 24, 12, 1, 0.04),
        ("Fox/Fox.glb", 1728, 576, 1, 0.04),
        ("AnimatedMorphCube/glTF/AnimatedMorphCube.gltf", 24, 12, 0, 0.04),
    ];
    for (file, verts, tris, textures, f0) in cases {
        let m = load_model(&dir.join(file), &limits()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((m.vertex_count(), m.triangle_count()), (verts, tris), "{file}");
        assert_eq!(m.textures.len(), textures, "{file}");
        assert!((m.suggested_f0() - f0).abs() < 1e-6, "{file}: F0 {}", m.suggested_f0());
        for p in &m.primitives {
            assert_eq!(p.normals.len(), p.positions.len());
            assert_eq!(p.uvs.len(), p.positions.len());
            for n in &p.normals {
                assert!((glam::Vec3::from_array(*n).length() - 1.0).abs() < 1e-4, "{file}: normal {n:?}");
            }
        }
        assert!(m.radius() > 0.0 && m.center().is_finite(), "{file}");
    }
    // Box's base colour is red (factor 0.8, 0, 0); BoxTextured's texture decodes.
    let b = load_model(&dir.join("Box/Box.glb"), &limits()).unwrap();
    assert_eq!(b.primitives[0].material.base_color, [0.8, 0.0, 0.0, 1.0]);
    let t = load_model(&dir.join("BoxTextured/BoxTextured.glb"), &limits()).unwrap();
    assert_eq!(t.primitives[0].material.texture, Some(0));
    assert!(t.textures[0].image.width() >= 64);
    // Box's node turns it by 90° about X (a Y-up correction): its bounds stay a unit cube.
    let size = b.bounds.1 - b.bounds.0;
    assert!((size - glam::Vec3::ONE).abs().max_element() < 1e-5, "{size}");
    // The Fox has no normals: they were computed, and they point outwards on average.
    let fox = load_model(&dir.join("Fox/Fox.glb"), &limits()).unwrap();
    let c = fox.center();
    let p = &fox.primitives[0];
    let outward = p
        .positions
        .iter()
        .zip(&p.normals)
        .filter(|(q, n)| (glam::Vec3::from_array(**q) - c).dot(glam::Vec3::from_array(**n)) > 0.0)
        .count();
    assert!(
        outward * 10 > p.positions.len() * 7,
        "{outward} of {} normals point outwards",
        p.positions.len()
    );
    // Loaded from bytes, a .glb needs nothing else.
    let bytes = std::fs::read(dir.join("BoxTextured/BoxTextured.glb")).unwrap();
    assert_eq!(load_model_bytes("BoxTextured.glb", &bytes, &limits()).unwrap().triangle_count(), 12);
    // A .gltf with an external .bin cannot be loaded from bytes alone, and says why.
    let gltf = std::fs::read(dir.join("AnimatedMorphCube/glTF/AnimatedMorphCube.gltf")).unwrap();
    let e = load_model_bytes("AnimatedMorphCube.gltf", &gltf, &limits()).unwrap_err().to_string();
    assert!(e.contains("external file") && e.contains("AnimatedMorphCube.bin"), "{e}");
}

/// Load `path` on a thread with a deadline: panics and hangs become failures.
fn load_guarded(path: &Path) -> Result<Result<(), String>, String> {
    let (tx, rx) = std::sync::mpsc::channel();
    let p = path.to_path_buf();
    std::thread::spawn(move || {
        let r = std::panic::catch_unwind(|| {
            load_model(&p, &ModelLimits::default()).map(|_| ()).map_err(|e| e.to_string())
        });
        let _ = tx.send(r.map_err(|_| "panicked".to_string()));
    });
    match rx.recv_timeout(Duration::from_secs(20)) {
        Ok(r) => r,
        Err(_) => Err("did not finish within 20 s".into()),
    }
}

#[test]
fn every_validator_test_file_loads_or_errors_without_panic_or_hang() {
    let Some(dir) = testdata::data("gltf-invalid") else { return };
    let files: Vec<PathBuf> = testdata::files_under(&dir)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "gltf" || e == "glb"))
        .collect();
    assert!(files.len() >= 150, "expected the validator's 153 inputs, found {}", files.len());
    let mut broken = Vec::new();
    let (mut loaded, mut refused) = (0, 0);
    for f in &files {
        match load_guarded(f) {
            Ok(Ok(())) => loaded += 1,
            Ok(Err(msg)) => {
                refused += 1;
                let name = f.file_name().unwrap().to_string_lossy();
                assert!(msg.contains(name.as_ref()), "the error names the file: {msg}");
                assert!(!msg.contains('\n'), "one line: {msg}");
                // The validator's report is the oracle: a file it passes may be refused
                // only for having nothing to draw, or by the glTF parser's own strictness
                // (it requires accessor.bufferView and texture.source, which the spec
                // leaves optional), never by envmap's safety checks.
                let report = f.with_file_name(format!("{name}.report.json"));
                if let Ok(text) = std::fs::read_to_string(&report)
                    && text.contains("\"numErrors\": 0")
                {
                    let ours_ok = msg.contains("no triangles") || msg.contains(": not valid glTF: ");
                    assert!(ours_ok, "{} is valid glTF, but: {msg}", f.display());
                }
            }
            Err(why) => broken.push(format!("{}: {why}", f.display())),
        }
    }
    eprintln!("{loaded} loaded, {refused} refused, of {}", files.len());
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A one-triangle glTF whose buffer URI and accessor numbers can be set.
fn triangle(uri: &str, byte_length: usize, count: usize) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
        "buffers":[{{"uri":"{uri}","byteLength":{byte_length}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":12}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                     {{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}}]}}"#
    )
}

fn triangle_bytes(index: u32) -> Vec<u8> {
    let mut b = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u32, 1, index] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

#[test]
fn hostile_uris_and_numbers_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let model_dir = tmp.path().join("model");
    std::fs::create_dir(&model_dir).unwrap();
    std::fs::write(tmp.path().join("secret.bin"), triangle_bytes(2)).unwrap();
    std::fs::write(model_dir.join("tri.bin"), triangle_bytes(2)).unwrap();
    let load = |name: &str, text: String| load_model(&write(&model_dir, name, &text), &limits());

    // The good one loads.
    let m = load("ok.gltf", triangle("tri.bin", 48, 3)).unwrap();
    assert_eq!((m.vertex_count(), m.triangle_count()), (3, 1));
    // Embedded data works too.
    use base64::Engine;
    let data = base64::engine::general_purpose::STANDARD.encode(triangle_bytes(2));
    let m =
        load("data.gltf", triangle(&format!("data:application/octet-stream;base64,{data}"), 48, 3)).unwrap();
    assert_eq!(m.triangle_count(), 1);

    for (name, uri, needle) in [
        ("up.gltf", "../secret.bin", "refused"),
        ("encoded.gltf", "%2E%2E/secret.bin", "refused"),
        ("abs.gltf", "/etc/passwd", "refused"),
        ("http.gltf", "http://127.0.0.1/tri.bin", "refused"),
        ("file.gltf", "file:///etc/passwd", "refused"),
        ("missing.gltf", "nothing.bin", "cannot open"),
    ] {
        let e = load(name, triangle(uri, 48, 3)).unwrap_err().to_string();
        assert!(e.contains(needle), "{name}: {e}");
        assert!(e.contains(name) || e.contains("nothing.bin"), "{name}: the error names the file: {e}");
    }
    #[cfg(unix)]
    {
        // A symbolic link out of the folder is refused too.
        std::os::unix::fs::symlink(tmp.path().join("secret.bin"), model_dir.join("link.bin")).unwrap();
        let e = load("link.gltf", triangle("link.bin", 48, 3)).unwrap_err().to_string();
        assert!(e.contains("outside the model's folder"), "{e}");
    }
    // Numbers: a buffer far larger than the cap is refused before anything is read.
    let e = load("huge.gltf", triangle("tri.bin", 1 << 40, 3)).unwrap_err().to_string();
    assert!(e.contains("over the memory budget"), "{e}");
    // Declared longer than the file.
    let e = load("short.gltf", triangle("tri.bin", 4800, 3)).unwrap_err().to_string();
    assert!(e.contains("declares 4800 bytes but holds 48"), "{e}");
    // An accessor claiming more elements than its view holds.
    let e = load("count.gltf", triangle("tri.bin", 48, 3_000_000)).unwrap_err().to_string();
    assert!(e.contains("do not fit"), "{e}");
    // An index naming no vertex.
    std::fs::write(model_dir.join("bad-index.bin"), triangle_bytes(7)).unwrap();
    let e = load("index.gltf", triangle("bad-index.bin", 48, 3)).unwrap_err().to_string();
    assert!(e.contains("index 7") && e.contains("names no vertex"), "{e}");
}

#[test]
fn node_cycles_and_empty_scenes_are_errors() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("tri.bin"), triangle_bytes(2)).unwrap();
    let cyclic = triangle("tri.bin", 48, 3)
        .replace(r#""nodes":[{"mesh":0}]"#, r#""nodes":[{"mesh":0,"children":[1]},{"children":[0]}]"#);
    let r = load_guarded(&write(tmp.path(), "cycle.gltf", &cyclic)).expect("no panic, no hang");
    assert!(r.is_err(), "a cycle must not load");
    let empty = r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[]}]}"#;
    let e = load_model(&write(tmp.path(), "empty.gltf", empty), &limits()).unwrap_err().to_string();
    assert!(e.contains("no triangles"), "{e}");
    let e = load_model(&write(tmp.path(), "junk.glb", "glTF\u{2}\0\0\0garbage"), &limits())
        .unwrap_err()
        .to_string();
    assert!(e.contains("junk.glb") && e.contains("not valid glTF"), "{e}");
}

/// A row of the hardening issue's table: a primitive with 2 indices (no whole triangle)
/// used to reach the GPU as an empty index buffer and panic in wgpu. It is skipped with a
/// warning; a model with nothing else to draw is refused with a message.
#[test]
fn a_primitive_without_a_whole_triangle_is_skipped() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("tri.bin"), triangle_bytes(2)).unwrap();
    // The same buffer, read once as a triangle and once as two indices only.
    let two = triangle("tri.bin", 48, 3)
        .replace(r#""indices":1}]"#, r#""indices":1},{"attributes":{"POSITION":0},"indices":2}]"#)
        .replace(
            r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}]"#,
            r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"},{"bufferView":1,"componentType":5125,"count":2,"type":"SCALAR"}]"#,
        );
    assert!(two.contains(r#""count":2"#), "the fixture was edited: {two}");
    let m = load_model(&write(tmp.path(), "two.gltf", &two), &ModelLimits::default()).unwrap();
    assert_eq!(m.primitives.len(), 1, "the triangle stays, the pair of indices goes");
    assert_eq!(m.triangle_count(), 1);
    assert!(m.warnings.iter().any(|w| w.contains("no whole triangle")), "{:?}", m.warnings);
    // Only the pair: nothing to draw, which is an error naming the file.
    let only = triangle("tri.bin", 48, 3)
        .replace(r#""indices":1}]"#, r#""indices":2}]"#)
        .replace(
            r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}]"#,
            r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"},{"bufferView":1,"componentType":5125,"count":2,"type":"SCALAR"}]"#,
        );
    let e = load_model(&write(tmp.path(), "only.gltf", &only), &ModelLimits::default()).unwrap_err();
    assert!(e.to_string().contains("only.gltf"), "{e}");
}

/// Review findings of the hardening issue, each now held by a test: a texture image is
/// decoded once however many textures name it (300 textures on one 2048x2048 PNG took
/// gigabytes); a failed decode is not retried per primitive.
#[test]
fn an_image_named_by_many_textures_is_decoded_once() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("tri.bin"), triangle_bytes(2)).unwrap();
    image::RgbaImage::from_pixel(2048, 2048, image::Rgba([200, 100, 50, 255]))
        .save(tmp.path().join("solid.png"))
        .unwrap();
    std::fs::write(tmp.path().join("junk.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    // 300 primitives, each with its own material and texture, all on one image; then
    // 50 on an image that cannot be decoded.
    let model = |image: &str, n: usize| {
        let prims: Vec<String> = (0..n)
            .map(|i| {
                format!(r#"{{"attributes":{{"POSITION":0,"TEXCOORD_0":0}},"indices":1,"material":{i}}}"#)
            })
            .collect();
        let materials: Vec<String> = (0..n)
            .map(|i| format!(r#"{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":{i}}}}}}}"#))
            .collect();
        let textures: Vec<String> = (0..n).map(|_| r#"{"source":0}"#.to_string()).collect();
        triangle("tri.bin", 48, 3)
            .replace(r#"[{"attributes":{"POSITION":0},"indices":1}]"#, &format!("[{}]", prims.join(",")))
            .replace(
                r#""buffers""#,
                &format!(
                    r#""materials":[{}],"textures":[{}],"images":[{{"uri":"{image}"}}],"buffers""#,
                    materials.join(","),
                    textures.join(",")
                ),
            )
            // The positions double as UVs: three floats a vertex read as two.
            .replace(
                r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}]"#,
                r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"},{"bufferView":0,"componentType":5126,"count":3,"type":"VEC2"}]"#,
            )
            .replace(r#""TEXCOORD_0":0"#, r#""TEXCOORD_0":2"#)
    };
    let start = std::time::Instant::now();
    let m = load_model(&write(tmp.path(), "many.gltf", &model("solid.png", 300)), &limits()).unwrap();
    assert_eq!(m.primitives.len(), 300);
    assert_eq!(m.textures.len(), 1, "one image, one sampler: one texture");
    assert!(m.primitives.iter().all(|p| p.material.texture == Some(0)));
    assert!(start.elapsed() < Duration::from_secs(20), "took {:?}", start.elapsed());
    let m = load_model(&write(tmp.path(), "junk.gltf", &model("junk.png", 50)), &limits()).unwrap();
    let failed: Vec<_> = m.warnings.iter().filter(|w| w.contains("drawn without it")).collect();
    assert_eq!(failed.len(), 50, "one warning a texture: {:?}", m.warnings.first());
    assert!(m.textures.is_empty());
}

/// Review findings: only buffer 0 may use a GLB's binary chunk (every buffer without a
/// URI used to copy all of it); a URI buffer reads its declared length and no more.
#[test]
fn buffers_read_only_what_they_declare() {
    let tmp = tempfile::tempdir().unwrap();
    // A sparse file of 64 GiB whose first 48 bytes are the triangle.
    let big = tmp.path().join("big.bin");
    std::fs::write(&big, triangle_bytes(2)).unwrap();
    std::fs::OpenOptions::new().write(true).open(&big).unwrap().set_len(64 << 30).unwrap();
    let start = std::time::Instant::now();
    let m = load_model(&write(tmp.path(), "big.gltf", &triangle("big.bin", 48, 3)), &limits()).unwrap();
    assert_eq!(m.triangle_count(), 1);
    assert!(start.elapsed() < Duration::from_secs(5), "read more than it needed: {:?}", start.elapsed());

    // A GLB whose second buffer claims the binary chunk.
    let json = triangle("x", 48, 3)
        .replace(
            r#""buffers":[{"uri":"x","byteLength":48}]"#,
            r#""buffers":[{"byteLength":48},{"byteLength":48}]"#,
        )
        .replace(r#"{"buffer":0,"byteOffset":36"#, r#"{"buffer":1,"byteOffset":36"#);
    let glb = glb(&json, &triangle_bytes(2));
    let e = load_model_bytes("two.glb", &glb, &limits()).unwrap_err().to_string();
    assert!(e.contains("only buffer 0 may refer to the GLB binary chunk"), "{e}");
    // With one buffer it loads, borrowing the chunk.
    let json = triangle("x", 48, 3).replace(r#""uri":"x","#, "");
    assert_eq!(load_model_bytes("one.glb", &glb_of(&json), &limits()).unwrap().triangle_count(), 1);
}

fn glb_of(json: &str) -> Vec<u8> {
    glb(json, &triangle_bytes(2))
}

/// A GLB container of `json` and `bin`, padded as the spec says.
fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((12 + 8 + j.len() + 8 + b.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b);
    out
}

/// Review findings: a NORMAL (or TEXCOORD) accessor's count is compared with the vertex
/// count before it is read; NaN positions (which glam's min/max skip, so they passed the
/// bounds check) drop the triangles that use them, with a warning.
#[test]
fn attribute_counts_and_non_finite_positions() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("tri.bin"), triangle_bytes(2)).unwrap();
    let normals = triangle("tri.bin", 48, 3)
        .replace(r#""POSITION":0}"#, r#""POSITION":0,"NORMAL":2}"#)
        .replace(
            r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}]"#,
            r#"{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"},{"bufferView":0,"componentType":5126,"count":1000000,"type":"VEC3"}]"#,
        );
    let e = load_model(&write(tmp.path(), "normals.gltf", &normals), &limits()).unwrap_err().to_string();
    assert!(e.contains("has 1000000 normals for 3 positions"), "{e}");

    // Two triangles over four vertices, one vertex NaN: the triangle using it goes.
    let mut b = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, f32::NAN, 1.0, 0.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u32, 1, 2, 1, 3, 2] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    std::fs::write(tmp.path().join("nan.bin"), &b).unwrap();
    let nan = triangle("nan.bin", 72, 4)
        .replace(r#""byteOffset":0,"byteLength":36"#, r#""byteOffset":0,"byteLength":48"#)
        .replace(r#""byteOffset":36,"byteLength":12"#, r#""byteOffset":48,"byteLength":24"#)
        .replace(r#""componentType":5125,"count":3"#, r#""componentType":5125,"count":6"#);
    let m = load_model(&write(tmp.path(), "nan.gltf", &nan), &limits()).unwrap();
    assert_eq!(m.triangle_count(), 1);
    assert!(
        m.warnings.iter().any(|w| w.contains("1 triangle with non-finite vertex positions dropped")),
        "{:?}",
        m.warnings
    );
    assert!(m.bounds.0.is_finite() && m.bounds.1.is_finite());
    assert!(m.primitives.iter().flat_map(|p| &p.positions).all(|p| p.iter().all(|c| c.is_finite())));
    // Every position NaN: nothing left to draw, an error.
    let all =
        b.iter().enumerate().map(|(i, &x)| if i < 48 && i % 4 == 3 { 0xff } else { x }).collect::<Vec<_>>();
    std::fs::write(tmp.path().join("allnan.bin"), all).unwrap();
    let e = load_model(&write(tmp.path(), "allnan.gltf", &nan.replace("nan.bin", "allnan.bin")), &limits())
        .unwrap_err()
        .to_string();
    assert!(e.contains("allnan.gltf"), "{e}");
}

/// Review findings: a model that is a symbolic link to `/dev/zero` read forever; a FIFO
/// used as a buffer hung. Only regular files are opened, checked on the open handle.
#[cfg(unix)]
#[test]
fn devices_and_pipes_are_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink("/dev/zero", tmp.path().join("zero.glb")).unwrap();
    let start = std::time::Instant::now();
    let e = load_model(&tmp.path().join("zero.glb"), &limits()).unwrap_err().to_string();
    assert!(e.contains("zero.glb") && e.contains("not a regular file"), "{e}");
    let fifo = tmp.path().join("pipe.bin");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().map(|s| s.success());
    if made.is_ok_and(|ok| ok) {
        let r = load_guarded(&write(tmp.path(), "pipe.gltf", &triangle("pipe.bin", 48, 3)));
        let e = r.expect("no hang, no panic").unwrap_err();
        assert!(e.contains("pipe.bin") && e.contains("not a regular file"), "{e}");
    } else {
        envmap_testkit::skip("mkfifo is not available: the FIFO part did not run");
    }
    assert!(start.elapsed() < Duration::from_secs(10));
}

/// The memory budget covers a model too: its buffers, the vertex data made from them and
/// its decoded textures are counted before they are allocated.
#[test]
fn a_model_over_the_budget_is_refused_naming_what_does_not_fit() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("tri.bin"), triangle_bytes(2)).unwrap();
    image::RgbaImage::from_pixel(1024, 1024, image::Rgba([1, 2, 3, 255]))
        .save(tmp.path().join("big.png"))
        .unwrap();
    let textured = triangle("tri.bin", 48, 3)
        .replace(r#""indices":1}"#, r#""indices":1,"material":0}"#)
        .replace(
            r#""buffers""#,
            r#""materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],"textures":[{"source":0}],"images":[{"uri":"big.png"}],"buffers""#,
        );
    let path = write(tmp.path(), "textured.gltf", &textured);
    // 1 MiB: the buffer and the triangle fit, a 1024² texture (4 MiB decoded) does not;
    // the model is drawn without it, and the warning says why.
    let tight = ModelLimits { memory_budget: 1 << 20, ..limits() };
    let m = load_model(&path, &tight).unwrap();
    assert!(m.textures.is_empty());
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("image 0 needs") && w.contains("over the memory budget of 1 MiB")),
        "{:?}",
        m.warnings
    );
    assert_eq!(load_model(&path, &limits()).unwrap().textures.len(), 1);
    // A buffer declared larger than the budget is refused before it is read.
    let e = load_model(&write(tmp.path(), "b.gltf", &triangle("tri.bin", 2 << 20, 3)), &tight).unwrap_err();
    assert!(e.to_string().contains("buffer 0 needs 2 MiB"), "{e}");
}

/// The transmission extensions (the Khronos sample models for them are not in the test
/// data, so a generated triangle carries them): each value read, defaults where absent,
/// out-of-range values clamped, and a material without a transmission factor opaque.
#[test]
fn khr_transmission_ior_volume_and_dispersion_are_read() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("tri.bin"), triangle_bytes(2)).unwrap();
    let with = |material: &str| {
        let text = triangle("tri.bin", 48, 3)
            .replace(r#""indices":1}]"#, r#""indices":1,"material":0}]"#)
            .replacen("{", &format!(r#"{{"materials":[{material}],"#), 1);
        let m = load_model(&write(tmp.path(), "t.gltf", &text), &ModelLimits::default()).unwrap();
        m.primitives[0].material.transmission
    };
    let full = with(
        r#"{"extensions":{
            "KHR_materials_transmission":{"transmissionFactor":0.8},
            "KHR_materials_ior":{"ior":1.33},
            "KHR_materials_volume":{"thicknessFactor":0.25,"attenuationColor":[0.5,0.6,0.7],"attenuationDistance":2.0},
            "KHR_materials_dispersion":{"dispersion":0.4}}}"#,
    )
    .expect("transmissive");
    assert_eq!((full.weight, full.ior, full.thickness, full.dispersion), (0.8, 1.33, 0.25, 0.4));
    assert!(!full.thin_walled);
    assert_eq!(full.attenuation_color, glam::Vec3::new(0.5, 0.6, 0.7));
    assert_eq!(full.attenuation_distance, Some(2.0));
    assert!(full.validate().is_ok());
    // Transmission alone: thin-walled (no volume), glass's index, no absorption.
    let thin = with(r#"{"extensions":{"KHR_materials_transmission":{"transmissionFactor":1}}}"#).unwrap();
    assert!(thin.thin_walled && thin.ior == 1.5 && thin.attenuation_distance.is_none());
    // Out of range: clamped into what envmap draws.
    let wild = with(
        r#"{"extensions":{"KHR_materials_transmission":{"transmissionFactor":7},"KHR_materials_ior":{"ior":0},
            "KHR_materials_volume":{"thicknessFactor":-3,"attenuationDistance":-1}}}"#,
    )
    .unwrap();
    assert_eq!((wild.weight, wild.ior, wild.thickness), (1.0, 1.5, 0.0));
    assert!(wild.validate().is_ok());
    // No factor, or a zero one: opaque.
    assert!(with(r#"{"extensions":{"KHR_materials_ior":{"ior":2.0}}}"#).is_none());
    assert!(with(r#"{"extensions":{"KHR_materials_transmission":{"transmissionFactor":0}}}"#).is_none());
}

#[test]
fn rays_meet_a_model_where_its_surface_is() {
    let Some(dir) = testdata::data("gltf") else { return };
    let b = load_model(&dir.join("Box/Box.glb"), &limits()).unwrap();
    // The Khronos Box is the unit cube about the origin: a ray down −Z from z = 5 meets
    // its +Z face at distance 4.5, facing the ray.
    let (lo, hi) = b.bounds;
    assert!((hi - lo - glam::Vec3::ONE).length() < 1e-4, "{lo} {hi}");
    let o = glam::Vec3::new(0.1, 0.2, 5.0);
    let (t, n) = b.intersect(o, glam::Vec3::NEG_Z).unwrap();
    assert!((t - (5.0 - hi.z)).abs() < 1e-4, "{t}");
    assert!((n - glam::Vec3::Z).length() < 1e-4, "{n}");
    // Beside it, nothing.
    assert!(b.intersect(glam::Vec3::new(3.0, 0.0, 5.0), glam::Vec3::NEG_Z).is_none());
    // The fox from its side: hit before its centre, on a normal facing back along the ray.
    let fox = load_model(&dir.join("Fox/Fox.glb"), &limits()).unwrap();
    let c = fox.center();
    let o = c + glam::Vec3::X * 4.0 * fox.radius();
    let (t, n) = fox.intersect(o, glam::Vec3::NEG_X).unwrap();
    assert!(t < 4.0 * fox.radius(), "{t}");
    assert!(n.dot(glam::Vec3::X).abs() > 0.0 && n.is_normalized(), "{n}");
}
