//! Every WGSL file under `shaders/` parses and validates with naga under WebGL2-level
//! capabilities, translates to GLSL ES 3.00 (what WebGL2 runs), is used by the renderer,
//! and lays out its uniform structs exactly like their Rust twins.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

#[path = "../../../tests/common/testdata.rs"]
mod testdata;

use envmap_render::shaders;
use envmap_render::uniforms::{BlitUniforms, MaterialUniforms, MipUniforms, ObjectUniforms, SkyUniforms};
use naga::valid::{Capabilities, ValidationFlags, Validator};
use std::collections::BTreeMap;
use std::mem::offset_of;

/// WebGL2 offers no optional capability: no f64, no storage, no push constants...
fn webgl2_caps() -> Capabilities {
    Capabilities::empty()
}

fn wgsl_files() -> Vec<std::path::PathBuf> {
    let dir = testdata::repo_root().join("shaders");
    let files: Vec<_> = testdata::files_under(&dir)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    // Two public suites pass silently when their folder is missing; this one does not.
    assert!(!files.is_empty(), "no .wgsl file under {}", dir.display());
    files
}

fn parse_and_validate(path: &std::path::Path) -> (naga::Module, naga::valid::ModuleInfo) {
    let source = std::fs::read_to_string(path).unwrap();
    let name = path.display().to_string();
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, &name)));
    let info = Validator::new(ValidationFlags::all(), webgl2_caps())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, &name)));
    (module, info)
}

#[test]
fn every_shader_validates_for_webgl2() {
    for path in wgsl_files() {
        let (module, info) = parse_and_validate(&path);
        assert!(!module.entry_points.is_empty(), "{}: no entry point", path.display());
        // Translate each entry point to GLSL ES 3.00, as wgpu does for WebGL2.
        for ep in &module.entry_points {
            let options = naga::back::glsl::Options {
                version: naga::back::glsl::Version::Embedded { version: 300, is_webgl: true },
                ..Default::default()
            };
            let pipeline = naga::back::glsl::PipelineOptions {
                shader_stage: ep.stage,
                entry_point: ep.name.clone(),
                multiview: None,
            };
            let mut out = String::new();
            let mut writer = naga::back::glsl::Writer::new(
                &mut out,
                &module,
                &info,
                &options,
                &pipeline,
                naga::proc::BoundsCheckPolicies::default(),
            )
            .unwrap_or_else(|e| panic!("{} {}: {e}", path.display(), ep.name));
            writer.write().unwrap_or_else(|e| panic!("{} {}: {e}", path.display(), ep.name));
            assert!(out.starts_with("#version 300 es"), "{}", out.lines().next().unwrap_or_default());
        }
    }
}

#[test]
fn every_shader_file_is_compiled_into_the_renderer() {
    let root = testdata::repo_root();
    let mut on_disk: Vec<String> = wgsl_files()
        .iter()
        .map(|p| p.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/"))
        .collect();
    let mut used: Vec<String> = shaders::ALL.iter().map(|s| s.path.to_string()).collect();
    on_disk.sort();
    used.sort();
    assert_eq!(on_disk, used, "shaders/ and envmap_render::shaders::ALL must list the same files");
    for s in shaders::ALL {
        let text = std::fs::read_to_string(root.join(s.path)).unwrap();
        assert_eq!(text, s.source, "{} is stale in the build", s.path);
    }
}

#[test]
fn broken_wgsl_gives_a_located_diagnostic() {
    // The same route the test above takes must reject what WebGL2 cannot run (f64 here)
    // and report a position in the file.
    let source = "@fragment fn fs() -> @location(0) vec4<f32> {\n    let x: f64 = 1.0lf;\n    return vec4<f32>(f32(x));\n}";
    let module = naga::front::wgsl::parse_str(source).unwrap();
    let err = Validator::new(ValidationFlags::all(), webgl2_caps()).validate(&module).unwrap_err();
    let text = err.emit_to_string_with_path(source, "broken.wgsl");
    assert!(text.contains("broken.wgsl:2:18"), "{text}");
}

/// Offsets of each named member of WGSL struct `name`, and the struct's size.
fn wgsl_layout(path: &str, name: &str) -> (BTreeMap<String, u32>, u32) {
    let (module, _) = parse_and_validate(&testdata::repo_root().join(path));
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("{path}: no struct {name}"));
    let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("{name} is not a struct") };
    assert_eq!(layouter[handle].size, *span);
    let offsets = members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect();
    (offsets, *span)
}

/// Compare the WGSL layout with the Rust one; padding members (`_pad*`) are only counted
/// through the total size.
fn check(path: &str, name: &str, rust_size: usize, rust: &[(&str, usize)]) {
    let (wgsl, span) = wgsl_layout(path, name);
    assert_eq!(span as usize, rust_size, "{name}: WGSL size {span} vs Rust {rust_size}");
    let named: BTreeMap<String, u32> = wgsl.into_iter().filter(|(n, _)| !n.starts_with("_pad")).collect();
    let rust: BTreeMap<String, u32> = rust.iter().map(|(n, o)| (n.to_string(), *o as u32)).collect();
    assert_eq!(named, rust, "{name}: member offsets differ between {path} and Rust");
}

#[test]
fn uniform_structs_match_their_rust_twins() {
    check(
        "shaders/skybox.wgsl",
        "SkyUniforms",
        size_of::<SkyUniforms>(),
        &[
            ("inv_view_proj", offset_of!(SkyUniforms, inv_view_proj)),
            ("eye", offset_of!(SkyUniforms, eye)),
            ("encode_srgb", offset_of!(SkyUniforms, encode_srgb)),
        ],
    );
    check(
        "shaders/reflect.wgsl",
        "ObjectUniforms",
        size_of::<ObjectUniforms>(),
        &[
            ("view_proj", offset_of!(ObjectUniforms, view_proj)),
            ("model", offset_of!(ObjectUniforms, model)),
            ("normal_matrix", offset_of!(ObjectUniforms, normal_matrix)),
            ("eye", offset_of!(ObjectUniforms, eye)),
            ("light_dir", offset_of!(ObjectUniforms, light_dir)),
            ("light_color", offset_of!(ObjectUniforms, light_color)),
            ("base_color", offset_of!(ObjectUniforms, base_color)),
            ("shininess", offset_of!(ObjectUniforms, shininess)),
            ("specular", offset_of!(ObjectUniforms, specular)),
            ("ambient", offset_of!(ObjectUniforms, ambient)),
            ("f0", offset_of!(ObjectUniforms, f0)),
            ("env_mapping", offset_of!(ObjectUniforms, env_mapping)),
            ("encode_srgb", offset_of!(ObjectUniforms, encode_srgb)),
            ("f0_from_model", offset_of!(ObjectUniforms, f0_from_model)),
            ("material_from_model", offset_of!(ObjectUniforms, material_from_model)),
        ],
    );
    check(
        "shaders/reflect.wgsl",
        "MaterialUniforms",
        size_of::<MaterialUniforms>(),
        &[("base_color", offset_of!(MaterialUniforms, base_color)), ("f0", offset_of!(MaterialUniforms, f0))],
    );
    check(
        "shaders/mipmap.wgsl",
        "MipUniforms",
        size_of::<MipUniforms>(),
        &[("face", offset_of!(MipUniforms, face)), ("size", offset_of!(MipUniforms, size))],
    );
    check(
        "shaders/blit.wgsl",
        "BlitUniforms",
        size_of::<BlitUniforms>(),
        &[("encode_srgb", offset_of!(BlitUniforms, encode_srgb))],
    );
}
