//! The fuzz targets' bodies (feature `fuzz`), and what they share: the limits they load
//! under, and the properties every successful load must have (beyond not panicking,
//! hanging or exceeding the budget). The fuzz crate (`fuzz/`) runs them under libFuzzer
//! with a budgeted allocator; envmap-core's regression test replays every finding through
//! them, so that what the fuzzer found is replayed by exactly the code that found it.

use envmap_core::CubeMap;
use envmap_core::cubemap::CubeTexels;
use envmap_core::load::LoadOptions;
use envmap_core::model::{Model, ModelLimits};

/// The budget the targets load under: small, so that a loader that allocates before it
/// checks shows up as libFuzzer's RSS limit (`scripts/fuzz.sh` sets it to 1 GiB).
pub const BUDGET: u64 = 64 << 20;

/// The heap the targets may hold at once: four times the budget (the loaders' own
/// accounting is of decoded data; this leaves room for what they do not count).
pub const HEAP_LIMIT: usize = 4 * BUDGET as usize;

/// Environment options for fuzzing.
pub fn load_options() -> LoadOptions {
    LoadOptions { memory_budget: BUDGET, max_dimension: 4096, ..LoadOptions::default() }
}

/// Model limits for fuzzing.
pub fn model_limits() -> ModelLimits {
    ModelLimits { memory_budget: BUDGET, max_texture_dimension: 4096, ..ModelLimits::default() }
}

/// What a loaded cube must be: a face size within the limits, finite texels.
pub fn check_cube(cube: &CubeMap) {
    assert!(cube.size() >= 1 && cube.size() <= 4096, "face size {}", cube.size());
    if let CubeTexels::LinearF32(d) = cube.texels() {
        assert!(d.iter().all(|v| v.is_finite()), "a non-finite texel reached the cube");
    }
}

/// What a loaded model must be: something to draw, every index naming a vertex,
/// finite positions and bounds, one normal and UV per vertex.
pub fn check_model(m: &Model) {
    assert!(!m.primitives.is_empty());
    assert!(m.bounds.0.is_finite() && m.bounds.1.is_finite());
    for p in &m.primitives {
        assert!(!p.indices.is_empty() && p.indices.len().is_multiple_of(3));
        assert!(p.indices.iter().all(|&i| (i as usize) < p.positions.len()));
        assert_eq!(p.normals.len(), p.positions.len());
        assert_eq!(p.uvs.len(), p.positions.len());
        assert!(p.positions.iter().flatten().all(|c| c.is_finite()));
        assert!(p.normals.iter().flatten().all(|c| c.is_finite()));
        assert!(p.material.texture.is_none_or(|t| t < m.textures.len()));
    }
}

/// One line, naming the file: what every error message must be.
pub fn check_message(message: &str, name: &str) {
    assert!(!message.contains('\n'), "more than one line: {message}");
    assert!(message.contains(name) || message.starts_with("no files"), "does not name {name}: {message}");
}

/// Let through the panics the loaders catch themselves (inside an image decoder, which
/// `envmap_core::load` turns into an error): libfuzzer-sys's hook aborts on any panic,
/// caught or not, so it is called only for the others.
fn pass_caught_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let abort = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !envmap_core::load::in_decoder() {
                abort(info);
            }
        }));
    });
}

/// `env_image`: one image as an environment; the format is sniffed (PNG, JPEG, Radiance
/// HDR, OpenEXR), the layout detected from the aspect ratio (crosses, strips, panoramas).
pub fn env_image(data: &[u8]) {
    pass_caught_panics();
    let files = [("fuzz.img".to_string(), data.to_vec())];
    match envmap_core::load::load_files(&files, &load_options()) {
        Ok(loaded) => check_cube(&loaded.cube),
        Err(e) => check_message(&e.to_string(), "fuzz.img"),
    }
}

/// `env_faces`: six faces; the input's first 12 bytes are six little-endian u16 lengths,
/// the rest is cut into the six files (the last takes what is left).
pub fn env_faces(data: &[u8]) {
    pass_caught_panics();
    let Some((head, mut rest)) = data.split_at_checked(12) else { return };
    let names = ["posx.png", "negx.png", "posy.png", "negy.png", "posz.png", "negz.png"];
    let mut files = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let len = u16::from_le_bytes([head[2 * i], head[2 * i + 1]]) as usize;
        let (face, tail) = if i == 5 { (rest, &[][..]) } else { rest.split_at(len.min(rest.len())) };
        files.push((name.to_string(), face.to_vec()));
        rest = tail;
    }
    match envmap_core::load::load_files(&files, &load_options()) {
        Ok(loaded) => check_cube(&loaded.cube),
        Err(e) => check_message(&e.to_string(), ".png"),
    }
}

/// `gltf_json`: a `.gltf` held in memory (JSON, embedded `data:` buffers and images).
pub fn gltf_json(data: &[u8]) {
    model("fuzz.gltf", data)
}

/// `glb`: a `.glb` held in memory (the container, its JSON and binary chunks).
pub fn glb(data: &[u8]) {
    model("fuzz.glb", data)
}

fn model(name: &str, data: &[u8]) {
    pass_caught_panics();
    match envmap_core::model::load_model_bytes(name, data, &model_limits()) {
        Ok(m) => check_model(&m),
        Err(e) => check_message(&e.to_string(), name),
    }
}

/// `ktx2`: a KTX2 cube map, every level decoded (Zstandard supercompression included),
/// then level 0 loaded as an environment. The decoder's window comes out of the same
/// budget as the texels, so a frame that asks for a large window is refused, not taken.
pub fn ktx2(data: &[u8]) {
    use envmap_core::load::ktx2;
    pass_caught_panics();
    let path = std::path::Path::new("fuzz.ktx2");
    let opts = load_options();
    match ktx2::decode_levels(path, data, 0..u32::MAX, &opts) {
        Ok((info, cubes, _)) => {
            assert_eq!(cubes.len() as u32, info.levels, "every level decoded");
            for (i, c) in cubes.iter().enumerate() {
                assert_eq!(c.size(), (info.size >> i).max(1), "level {i}'s size");
                check_cube(c);
            }
        }
        Err(e) => check_message(&e.to_string(), "fuzz.ktx2"),
    }
    match ktx2::load_bytes(path, data, &opts) {
        Ok(loaded) => check_cube(&loaded.cube),
        Err(e) => check_message(&e.to_string(), "fuzz.ktx2"),
    }
}

/// `scene_file`: scene-file text. What parses must be a scene the renderers accept (it
/// has been validated) and render to finite pixels: a 4x4 CPU picture of it under a tiny
/// sky, with the dynamic cube made small so that one input stays fast. What does not
/// parse must say why on a few short lines (a TOML error names the line and points at it).
pub fn scene_file(data: &[u8]) {
    use envmap_core::{Needs, PreparedEnvironment, Shape, cpu};
    use std::sync::OnceLock;
    static ENV: OnceLock<PreparedEnvironment> = OnceLock::new();
    let Ok(text) = std::str::from_utf8(data) else { return };
    match envmap_core::scene_file::parse(text, std::path::Path::new("/fuzz")) {
        Ok(file) => {
            let mut scene = file.scene;
            scene.validate().expect("a parsed scene is valid");
            let camera = file.camera.unwrap_or_default();
            camera.validate().expect("a parsed camera is valid");
            if scene.object.is_some_and(|o| o.shape == Shape::Model) {
                // The model's file is not read here (the glTF targets fuzz models).
                return;
            }
            scene.dynamic.size = 4;
            let env = ENV.get_or_init(|| {
                let mut env = PreparedEnvironment::new(envmap_core::builtin::sky(8));
                env.prepare(Needs { mips: true, prefiltered: true, sh9: true });
                env
            });
            let settings = cpu::RenderSettings { width: 4, height: 4, samples: 1 };
            match cpu::render_linear(&scene, &camera, env, &settings, None) {
                Ok(px) => assert!(px.iter().all(|p| p.is_finite()), "a non-finite pixel"),
                Err(e) => panic!("a parsed scene the CPU renderer refuses: {e}"),
            }
        }
        Err(message) => {
            assert!(message.len() <= 2048, "an error of {} bytes", message.len());
            // The parser cuts each line to 160 characters and an ellipsis.
            assert!(message.lines().all(|l| l.chars().count() <= 164), "an error line uncut: {message}");
        }
    }
}
