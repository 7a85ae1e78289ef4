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
    assert!(e.contains("over the limit"), "{e}");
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
