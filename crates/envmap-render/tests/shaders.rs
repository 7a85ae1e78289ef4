//! Every WGSL file under `shaders/` parses and validates with naga under WebGL2-level
//! capabilities (each module alone, and each shader with the modules it lists), translates
//! to GLSL ES 3.00 (what WebGL2 runs), is used by the renderer, and lays out its uniform
//! structs exactly like their Rust twins; the GGX steps carry their Rust twins' names.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_testkit::data as testdata;

use envmap_render::shaders;
use envmap_render::uniforms::{
    BlendProbeUniforms, BlitUniforms, ClearUniforms, ExactObject, ExactObjects, LayerMapUniforms,
    MaterialUniforms, MipUniforms, ObjectUniforms, PrefilterUniforms, ProbeSetUniforms, ProbeUniforms,
    SkyUniforms,
};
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

fn validate_source(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(source, name)));
    let info = Validator::new(ValidationFlags::all(), webgl2_caps())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(source, name)));
    (module, info)
}

/// The compiled form of a shader file: its modules and constants, then the file.
fn compiled(path: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let shader =
        shaders::ALL.iter().find(|s| s.path == path).unwrap_or_else(|| panic!("{path} is not compiled"));
    validate_source(path, &shader.full_source())
}

#[test]
fn every_shader_validates_for_webgl2() {
    // Each module must stand on its own too, with the modules it names as its needs.
    for m in shaders::MODULES {
        let mut text: String = needed(&m).iter().map(|n| format!("{}\n", n.source)).collect();
        text.push_str(m.source);
        let (module, _) = validate_source(m.path, &text);
        assert!(module.entry_points.is_empty(), "{}: a module has no entry points", m.path);
    }
    for shader in shaders::ALL {
        let (module, info) = validate_source(shader.path, &shader.full_source());
        assert!(!module.entry_points.is_empty(), "{}: no entry point", shader.path);
        // Translate each entry point to GLSL ES 3.00, as wgpu does for WebGL2, under every
        // combination of the shader's pipeline constants.
        let variants = override_combinations(&module);
        for constants in &variants {
            let (module, info) =
                naga::back::pipeline_constants::process_overrides(&module, &info, None, constants)
                    .unwrap_or_else(|e| panic!("{} with {constants:?}: {e}", shader.path));
            for (i, ep) in module.entry_points.iter().enumerate() {
                // Kept honest both ways: an entry point is on the list exactly where it
                // reads a multisampled texture.
                let listed = WEBGPU_ONLY.contains(&(shader.path, ep.name.as_str()));
                let samples = reads_samples(&module, info.get_entry_point(i));
                assert_eq!(
                    listed, samples,
                    "{} {}: on the WebGPU-only list, reads samples",
                    shader.path, ep.name
                );
                if !listed {
                    try_glsl(&module, &info, ep)
                        .unwrap_or_else(|e| panic!("{} {}: {e}", shader.path, ep.name));
                }
            }
        }
    }
}

/// The modules `m` needs, each once, in an order where each follows its own needs.
fn needed(m: &shaders::Module) -> Vec<shaders::Module> {
    let mut out: Vec<shaders::Module> = Vec::new();
    for n in m.needs {
        for d in needed(n).into_iter().chain([*n]) {
            if !out.contains(&d) {
                out.push(d);
            }
        }
    }
    out
}

/// Every assignment of the module's pipeline constants: booleans both ways, integers
/// over 0..=3 (the tone mappers).
fn override_combinations(module: &naga::Module) -> Vec<naga::back::PipelineConstants> {
    let mut out = vec![naga::back::PipelineConstants::default()];
    for (_, o) in module.overrides.iter() {
        let name = o.name.clone().expect("pipeline constants are named");
        use envmap_core::probe;
        // The dynamic lookup's search constants and the inner bounces take the one value
        // the renderer sets.
        let fixed = [
            ("REFRACT_BOUNCES", envmap_core::refract::BOUNCES as f64),
            ("REFRACT_MAX_BOUNCES", envmap_core::refract::MAX_BOUNCES as f64),
            ("REFRACT_RESIDUAL", envmap_core::refract::RESIDUAL as f64),
            ("EXACT_DEPTH", envmap_core::interreflect::DEPTH as f64),
            // The frame's sample count.
            ("LAYER_SAMPLES", 4.0),
            ("DEPTH_SEARCH_FAR", probe::DEPTH_SEARCH_FAR as f64),
            ("DEPTH_SEARCH_STEPS", probe::DEPTH_SEARCH_STEPS as f64),
            ("DEPTH_REFINE_STEPS", probe::DEPTH_REFINE_STEPS as f64),
            ("DEPTH_SEARCH_NEAR", probe::DEPTH_SEARCH_NEAR as f64),
            ("DEPTH_EDGE", probe::DEPTH_EDGE as f64),
            ("LEVEL_POWER", envmap_core::ibl::LEVEL_POWER as f64),
        ];
        let one;
        let values: &[f64] = match (fixed.iter().find(|(n, _)| *n == name), &module.types[o.ty].inner) {
            (Some((_, v)), _) => {
                one = [*v];
                &one
            }
            (None, naga::TypeInner::Scalar(naga::Scalar::BOOL)) => &[0.0, 1.0],
            // The tone mappers.
            (None, _) => &[0.0, 1.0, 2.0, 3.0],
        };
        out = out
            .into_iter()
            .flat_map(|c| {
                let name = name.clone();
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.insert(name.clone(), *v);
                    c
                })
            })
            .collect();
    }
    out
}

/// Entry points the renderer uses only where the adapter can run them, never on WebGL2:
/// those that resolve a multisampled layer themselves (GLSL ES 3.00 has no multisampled
/// textures; the layer is resolved by the pass there: envmap_render's layer setup picks
/// the resolve by the backend).
const WEBGPU_ONLY: [(&str, &str); 2] =
    [("shaders/composite.wgsl", "fs_composite_samples"), ("shaders/skybox.wgsl", "fs_sky_over_samples")];

/// Whether an entry point of `module` (its `info`) reads a multisampled texture.
fn reads_samples(module: &naga::Module, info: &naga::valid::FunctionInfo) -> bool {
    module.global_variables.iter().any(|(h, g)| {
        let multi = matches!(
            module.types[g.ty].inner,
            naga::TypeInner::Image { class: naga::ImageClass::Sampled { multi: true, .. }, .. }
        );
        multi && !info[h].is_empty()
    })
}

/// `ep` in GLSL ES 3.00 for WebGL2, as wgpu translates it, or why it cannot be.
fn try_glsl(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    ep: &naga::EntryPoint,
) -> Result<(), String> {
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
        module,
        info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .map_err(|e| e.to_string())?;
    writer.write().map_err(|e| e.to_string())?;
    assert!(out.starts_with("#version 300 es"), "{}", out.lines().next().unwrap_or_default());
    Ok(())
}

#[test]
fn the_renderer_sets_only_constants_the_shaders_declare() {
    let (sky, _) = compiled(shaders::SKYBOX.path);
    let (object, _) = compiled(shaders::REFLECT.path);
    let names = |m: &naga::Module| -> Vec<String> {
        let mut v: Vec<String> = m.overrides.iter().filter_map(|(_, o)| o.name.clone()).collect();
        v.sort();
        v
    };
    assert_eq!(
        names(&sky),
        [
            "CAPTURE",
            "DECODE_SAMPLES",
            "DEVICE_LOD",
            "ENCODE_SRGB",
            "LAYER_SAMPLES",
            "LOCAL_PROBE",
            "SKY_TAPS",
            "TONEMAP"
        ]
    );
    assert_eq!(
        names(&object),
        [
            "CAPTURE",
            "DEPTH_EDGE",
            "DEPTH_REFINE_STEPS",
            "DEPTH_SEARCH_FAR",
            "DEPTH_SEARCH_NEAR",
            "DEPTH_SEARCH_STEPS",
            "DEVICE_LOD",
            "DIFFUSE_IBL",
            "DYNAMIC",
            "ENCODE_SRGB",
            "EXACT",
            "EXACT_DEPTH",
            "GLOSSY",
            "LEVEL_POWER",
            "LOCAL_PROBE",
            "PROBES",
            "PROBE_DEPTH",
            "REFRACT_BOUNCES",
            "REFRACT_MAX_BOUNCES",
            "REFRACT_RESIDUAL",
            "TONEMAP",
            "TRANSMISSION",
        ]
    );
    // 8192 object variants (four TONEMAP values, eleven flags), all of which translate
    // (checked above).
    assert_eq!(override_combinations(&object).len(), 8192);
}

#[test]
fn every_shader_file_is_compiled_into_the_renderer() {
    let root = testdata::repo_root();
    let mut on_disk: Vec<String> = wgsl_files()
        .iter()
        .map(|p| p.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/"))
        .collect();
    let files = shaders::ALL
        .iter()
        .map(|s| (s.path, s.source))
        .chain(shaders::MODULES.iter().map(|m| (m.path, m.source)));
    let mut used: Vec<String> = files.clone().map(|(p, _)| p.to_string()).collect();
    on_disk.sort();
    used.sort();
    assert_eq!(on_disk, used, "shaders/ and envmap_render::shaders must list the same files");
    for (path, source) in files {
        let text = std::fs::read_to_string(root.join(path)).unwrap();
        assert_eq!(text, source, "{path} is stale in the build");
    }
    // Every module is used by some shader, and every shader names its modules in its
    // header, each after the modules it needs; every module names its needs in its own.
    let listed = |source: &'static str, path: &str, key: &str| -> Vec<String> {
        let line = source.lines().find(|l| l.starts_with(key));
        let line = line.unwrap_or_else(|| panic!("{path}: no \"{key}\" line"));
        line[key.len()..]
            .split(';')
            .next()
            .unwrap()
            .split(',')
            .map(|m| m.trim().trim_end_matches('.').to_string())
            .filter(|m| !m.is_empty())
            .collect()
    };
    let name =
        |m: &shaders::Module| m.path.trim_start_matches("shaders/").trim_end_matches(".wgsl").to_string();
    for m in shaders::MODULES {
        assert!(shaders::ALL.iter().any(|s| s.modules.contains(&m)), "{} is used by no shader", m.path);
        if !m.needs.is_empty() || m.source.contains("// Needs:") {
            let names: Vec<String> = m.needs.iter().map(name).collect();
            assert_eq!(listed(m.source, m.path, "// Needs:"), names, "{}: the header's needs", m.path);
        }
    }
    for s in shaders::ALL {
        // The header's "Modules:" line lists exactly what the renderer compiles with it.
        let compiled: Vec<String> = s.modules.iter().map(name).collect();
        assert_eq!(listed(s.source, s.path, "// Modules:"), compiled, "{}: the header's module list", s.path);
        for (i, m) in s.modules.iter().enumerate() {
            for n in m.needs {
                assert!(s.modules[..i].contains(n), "{}: {} needs {} before it", s.path, m.path, n.path);
            }
        }
    }
    // Error lines map back to the file they came from: the modules', the constants', then
    // the shader's own.
    let cube_lines = shaders::CUBE.source.lines().count() as u32;
    assert_eq!(shaders::REFLECT.locate(3), ("shaders/cube.wgsl", 3));
    assert_eq!(shaders::REFLECT.locate(cube_lines + 2), ("shaders/tonemap.wgsl", 2));
    let before: u32 = shaders::REFLECT.modules.iter().map(|m| m.source.lines().count() as u32).sum::<u32>()
        + shaders::REFLECT.constants.len() as u32;
    assert_eq!(shaders::REFLECT.locate(before + 5), ("shaders/reflect.wgsl", 5));
    let full = shaders::REFLECT.full_source();
    assert_eq!(full.lines().nth(before as usize + 4), shaders::REFLECT.source.lines().nth(4));
    let before: u32 = shaders::PREFILTER.modules.iter().map(|m| m.source.lines().count() as u32).sum();
    assert_eq!(shaders::PREFILTER.locate(before + 1), (shaders::CONSTANTS_PATH, 1));
    assert_eq!(shaders::PREFILTER.locate(before + 2), ("shaders/prefilter.wgsl", 1));
    assert_eq!(shaders::BLIT.locate(0), ("shaders/blit.wgsl", 0));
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
    let (module, _) = compiled(path);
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
            ("env_rot", offset_of!(SkyUniforms, env_rot)),
            ("exposure_scale", offset_of!(SkyUniforms, exposure_scale)),
            ("probe", offset_of!(SkyUniforms, probe)),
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
            ("env_rot", offset_of!(ObjectUniforms, env_rot)),
            ("sh", offset_of!(ObjectUniforms, sh)),
            ("shininess", offset_of!(ObjectUniforms, shininess)),
            ("specular", offset_of!(ObjectUniforms, specular)),
            ("ambient", offset_of!(ObjectUniforms, ambient)),
            ("f0", offset_of!(ObjectUniforms, f0)),
            ("env_mapping", offset_of!(ObjectUniforms, env_mapping)),
            ("f0_from_model", offset_of!(ObjectUniforms, f0_from_model)),
            ("material_from_model", offset_of!(ObjectUniforms, material_from_model)),
            ("roughness", offset_of!(ObjectUniforms, roughness)),
            ("exposure_scale", offset_of!(ObjectUniforms, exposure_scale)),
            ("glossy_lod", offset_of!(ObjectUniforms, glossy_lod)),
            ("world_to_local", offset_of!(ObjectUniforms, world_to_local)),
            ("clear", offset_of!(ObjectUniforms, clear)),
            ("shape", offset_of!(ObjectUniforms, shape)),
            ("exact_fresnel", offset_of!(ObjectUniforms, exact_fresnel)),
            ("near_count", offset_of!(ObjectUniforms, near_count)),
            ("exact_self", offset_of!(ObjectUniforms, exact_self)),
            ("probe", offset_of!(ObjectUniforms, probe)),
            ("near", offset_of!(ObjectUniforms, near)),
            ("capture", offset_of!(ObjectUniforms, capture)),
        ],
    );
    check(
        "shaders/reflect.wgsl",
        "Probe",
        size_of::<ProbeUniforms>(),
        &[
            ("position", offset_of!(ProbeUniforms, position)),
            ("box_min", offset_of!(ProbeUniforms, box_min)),
            ("box_max", offset_of!(ProbeUniforms, box_max)),
        ],
    );
    check(
        "shaders/reflect.wgsl",
        "ClearUniforms",
        size_of::<ClearUniforms>(),
        &[
            ("iors", offset_of!(ClearUniforms, iors)),
            ("sigma", offset_of!(ClearUniforms, sigma)),
            ("weight", offset_of!(ClearUniforms, weight)),
            ("thickness", offset_of!(ClearUniforms, thickness)),
            ("thin_walled", offset_of!(ClearUniforms, thin_walled)),
            ("dispersive", offset_of!(ClearUniforms, dispersive)),
        ],
    );
    check(
        "shaders/prefilter.wgsl",
        "PrefilterUniforms",
        size_of::<PrefilterUniforms>(),
        &[
            ("face", offset_of!(PrefilterUniforms, face)),
            ("size", offset_of!(PrefilterUniforms, size)),
            ("roughness", offset_of!(PrefilterUniforms, roughness)),
            ("src_size", offset_of!(PrefilterUniforms, src_size)),
        ],
    );
    check(
        "shaders/reflect.wgsl",
        "MaterialUniforms",
        size_of::<MaterialUniforms>(),
        &[
            ("base_color", offset_of!(MaterialUniforms, base_color)),
            ("f0", offset_of!(MaterialUniforms, f0)),
            ("clear", offset_of!(MaterialUniforms, clear)),
        ],
    );
    check(
        "shaders/reflect.wgsl",
        "ExactObject",
        size_of::<ExactObject>(),
        &[
            ("world_to_local", offset_of!(ExactObject, world_to_local)),
            ("base_color", offset_of!(ExactObject, base_color)),
            ("params", offset_of!(ExactObject, params)),
            ("shape", offset_of!(ExactObject, shape)),
        ],
    );
    // The size holds the capacity: the WGSL constant against envmap_core's.
    check(
        "shaders/reflect.wgsl",
        "ExactObjects",
        size_of::<ExactObjects>(),
        &[("count", offset_of!(ExactObjects, count)), ("objects", offset_of!(ExactObjects, objects))],
    );
    check(
        "shaders/reflect.wgsl",
        "BlendProbe",
        size_of::<BlendProbeUniforms>(),
        &[
            ("position", offset_of!(BlendProbeUniforms, position)),
            ("proxy_min", offset_of!(BlendProbeUniforms, proxy_min)),
            ("proxy_max", offset_of!(BlendProbeUniforms, proxy_max)),
            ("influence_min", offset_of!(BlendProbeUniforms, influence_min)),
            ("influence_max", offset_of!(BlendProbeUniforms, influence_max)),
            ("blend", offset_of!(BlendProbeUniforms, blend)),
        ],
    );
    // The size holds the capacity: MAX_PROBES.
    check(
        "shaders/reflect.wgsl",
        "ProbeSet",
        size_of::<ProbeSetUniforms>(),
        &[("count", offset_of!(ProbeSetUniforms, count)), ("probes", offset_of!(ProbeSetUniforms, probes))],
    );
    check(
        "shaders/mipmap.wgsl",
        "MipUniforms",
        size_of::<MipUniforms>(),
        &[("face", offset_of!(MipUniforms, face)), ("size", offset_of!(MipUniforms, size))],
    );
    check(
        "shaders/composite.wgsl",
        "LayerMap",
        size_of::<LayerMapUniforms>(),
        &[("origin", offset_of!(LayerMapUniforms, origin)), ("size", offset_of!(LayerMapUniforms, size))],
    );
    check(
        "shaders/blit.wgsl",
        "BlitUniforms",
        size_of::<BlitUniforms>(),
        &[("encode_srgb", offset_of!(BlitUniforms, encode_srgb))],
    );
}

#[test]
fn the_sample_count_is_written_from_rust_and_the_ggx_steps_have_twins() {
    // One number on both sides: the shader declares none of its own.
    let n = envmap_core::ibl::PREFILTER_SAMPLES;
    assert_eq!(shaders::PREFILTER.constants_source(), format!("const PREFILTER_SAMPLES: u32 = {n}u;\n"));
    assert!(!shaders::PREFILTER.source.contains(&n.to_string()), "prefilter.wgsl hard-codes {n}");
    let (module, _) = compiled(shaders::PREFILTER.path);
    let samples = module.types.iter().find(|(_, t)| t.name.as_deref() == Some("Samples")).unwrap().1;
    let naga::TypeInner::Struct { span, .. } = samples.inner else { panic!("Samples is a struct") };
    assert_eq!(span, n * 16, "one vec4 a sample");
    // Each GGX step in WGSL is named after its Rust original in envmap_core::ibl::ggx.
    let rust =
        std::fs::read_to_string(testdata::repo_root().join("crates/envmap-core/src/ibl/ggx.rs")).unwrap();
    let (ggx, _) = validate_source(shaders::GGX.path, shaders::GGX.source);
    assert!(ggx.functions.len() >= 5, "the GGX steps are functions");
    for (_, f) in ggx.functions.iter() {
        let name = f.name.as_deref().unwrap();
        assert!(rust.contains(&format!("pub fn {name}(")), "ggx.wgsl {name} has no twin in ibl/ggx.rs");
    }
}
