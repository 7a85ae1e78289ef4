//! Scene files: several objects, their materials, the camera, the light and the
//! environment, written by hand in TOML (`envmap --scene FILE`, `envmap render --scene
//! FILE`).
//!
//! ```toml
//! environment = "builtin:sky"   # optional; a path is relative to this file
//! skybox = true                 # optional, as are exposure and tonemap
//!
//! [camera]                      # optional: yaw, pitch, distance, fov (degrees), target
//! yaw = 20.0
//! pitch = 12.0
//! distance = 7.0
//!
//! [light]                       # optional
//! direction = [1.0, 1.0, 0.6]
//!
//! [dynamic]                     # optional: objects reflect each other
//! on = true
//! method = "cube"               # the first object's captured cube map, or "exact": traced
//! size = 256                    # face size of the captured cube map
//!
//! [probe]                       # optional: a local (box-projected) probe
//! local = true
//! position = [0.0, 1.5, 0.0]
//! box = [[-5.0, -1.0, -5.0], [5.0, 4.0, 5.0]]
//!
//! [[probes]]                    # reflection probes, blended per pixel (crate::probes)
//! position = [-2.5, 1.5, 0.0]   # the capture point, inside the proxy box
//! proxy = [[-5.0, 0.0, -2.5], [0.0, 3.0, 2.5]]      # box-projection's box
//! influence = [[-5.0, 0.0, -2.5], [0.6, 3.0, 2.5]]  # where it lights (default: proxy)
//! blend = 0.6                   # or [x, y, z]: the fade inside the influence box
//! importance = 0                # higher first; among equals the smaller box
//! cube = "probes/left.ktx2"     # its baked cube map (envmap bake-probes writes them)
//!
//! [[objects]]                   # the first is the main object
//! shape = "sphere"              # sphere, cube, plane, or model (with model = "x.glb")
//! position = [-1.2, 0.0, 0.0]
//! scale = 1.0                   # or [x, y, z]
//! rotation = [0.0, 30.0, 0.0]   # degrees about x, y and z, applied z, then x, then y
//! f0 = "metal"                  # dielectric, moderate, metal, or a number in [0, 1]
//! base_color = [0.8, 0.1, 0.1]  # linear RGB
//! roughness = 0.0
//! shininess = 64.0
//! env_mapping = true
//! material = "glass"            # a preset laid down first: plastic, metal, glass, water, diamond
//! ior = 1.5                     # light through the object: its index of refraction
//! transmission = 1.0            # the share of the unreflected light that enters
//! thin = false                  # a thin shell (a bubble) instead of a solid
//! thickness = 0.1               # the shell's wall, or the path through a mesh
//! attenuation = { color = [0.3, 0.7, 0.9], distance = 1.0 }   # Beer–Lambert absorption
//! dispersion = 0.0              # 20 / the Abbe number
//! exact_fresnel = true          # the dielectric Fresnel equations (false: Schlick)
//! moves = true                  # not the first object: left out of probe bakes
//! ```
//!
//! Every key is checked: an unknown one, a value out of range or a second model is an
//! error naming the file and the key. Only the first object can be a glTF model.

use crate::camera::OrbitCamera;
use crate::geometry::{SceneObject, Shape};
use crate::material::{F0, Material};
use crate::probes::ReflectionProbe;
use crate::scene::{Prop, Scene};
use glam::{EulerRot, Quat, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The largest scene file read: it is a few lines of text.
pub const MAX_BYTES: u64 = 1 << 20;

/// A scene file, read.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneFile {
    /// The file it came from.
    pub path: PathBuf,
    /// The scene (its main object first).
    pub scene: Scene,
    /// The camera, where the file sets one.
    pub camera: Option<OrbitCamera>,
    /// The environment spec, a path resolved against the file's folder.
    pub environment: Option<String>,
    /// The glTF model the main object is, resolved against the file's folder.
    pub model: Option<PathBuf>,
}

/// Why a scene file cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct SceneFileError {
    /// The file.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Doc {
    environment: Option<String>,
    skybox: Option<bool>,
    exposure: Option<f32>,
    tonemap: Option<String>,
    camera: Option<CameraDoc>,
    light: Option<LightDoc>,
    dynamic: Option<DynamicDoc>,
    probe: Option<ProbeDoc>,
    #[serde(default)]
    probes: Vec<ProbesDoc>,
    #[serde(default)]
    objects: Vec<ObjectDoc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDoc {
    yaw: Option<f32>,
    pitch: Option<f32>,
    distance: Option<f32>,
    fov: Option<f32>,
    target: Option<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightDoc {
    direction: [f32; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DynamicDoc {
    on: Option<bool>,
    method: Option<String>,
    size: Option<u32>,
    faces_per_frame: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProbeDoc {
    local: Option<bool>,
    position: Option<[f32; 3]>,
    #[serde(rename = "box")]
    bounds: Option<[[f32; 3]; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProbesDoc {
    position: [f32; 3],
    proxy: [[f32; 3]; 2],
    influence: Option<[[f32; 3]; 2]>,
    blend: Option<ScaleDoc>,
    importance: Option<i32>,
    cube: Option<String>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum F0Doc {
    Value(f32),
    Name(String),
}

#[derive(Deserialize)]
#[serde(untagged)]
enum ScaleDoc {
    Uniform(f32),
    Axes([f32; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectDoc {
    shape: String,
    model: Option<String>,
    position: Option<[f32; 3]>,
    scale: Option<ScaleDoc>,
    rotation: Option<[f32; 3]>,
    f0: Option<F0Doc>,
    base_color: Option<[f32; 3]>,
    roughness: Option<f32>,
    shininess: Option<f32>,
    env_mapping: Option<bool>,
    material: Option<String>,
    ior: Option<f32>,
    transmission: Option<f32>,
    thin: Option<bool>,
    thickness: Option<f32>,
    attenuation: Option<AttenuationDoc>,
    dispersion: Option<f32>,
    exact_fresnel: Option<bool>,
    moves: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AttenuationDoc {
    color: [f32; 3],
    distance: f32,
}

/// Read and check the scene file at `path`: a regular file (a FIFO would block, a device
/// such as `/dev/zero` never ends), read no further than [`MAX_BYTES`], as UTF-8.
pub fn load(path: &Path) -> Result<SceneFile, SceneFileError> {
    use std::io::Read;
    let fail = |message: String| SceneFileError { path: path.display().to_string(), message };
    let file = crate::load::open_regular(path).map_err(|e| fail(format!("cannot read it: {e}")))?;
    // The length is checked on what is read, not on what the file says it holds: it may
    // grow while it is read.
    let mut bytes = Vec::new();
    file.take(MAX_BYTES + 1).read_to_end(&mut bytes).map_err(|e| fail(format!("cannot read it: {e}")))?;
    if bytes.len() as u64 > MAX_BYTES {
        return Err(fail(format!("it is over {MAX_BYTES} bytes, too large for a scene file")));
    }
    let text = String::from_utf8(bytes).map_err(|e| fail(format!("it is not UTF-8 text ({e})")))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    parse(&text, dir)
        .map(|mut f| {
            f.path = path.to_path_buf();
            f
        })
        .map_err(fail)
}

/// The longest line of a TOML error kept: the parser echoes the offending line whole, and
/// one deep array is a line of hundreds of kilobytes.
const MAX_ERROR_LINE: usize = 160;

/// `message` with each line cut to [`MAX_ERROR_LINE`] characters.
fn cut_lines(message: &str) -> String {
    message
        .lines()
        .map(|l| match l.char_indices().nth(MAX_ERROR_LINE) {
            Some((i, _)) => format!("{} ...", &l[..i]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Parse scene-file text, resolving relative paths against `dir`. The error's lines are
/// cut to a useful excerpt: they quote what the file says (a TOML line, a material's name),
/// and that may be a megabyte.
pub fn parse(text: &str, dir: &Path) -> Result<SceneFile, String> {
    parse_whole(text, dir).map_err(|e| cut_lines(&e))
}

fn parse_whole(text: &str, dir: &Path) -> Result<SceneFile, String> {
    let doc: Doc = toml::from_str(text).map_err(|e| e.to_string().trim_end().to_string())?;
    let mut scene = Scene { object: None, ..Scene::default() };
    if let Some(s) = doc.skybox {
        scene.skybox = s;
    }
    if let Some(e) = doc.exposure {
        scene.exposure = e;
    }
    if let Some(t) = &doc.tonemap {
        scene.tonemap = crate::tonemap::ToneMapper::parse(t)
            .ok_or_else(|| format!("tonemap: {t:?} is not one of {}", crate::tonemap::ToneMapper::names()))?;
    }
    if let Some(l) = &doc.light {
        let d = Vec3::from_array(l.direction);
        if !d.is_finite() || d.length() < 1e-6 {
            return Err(format!("light direction must be a non-zero vector, got {d}"));
        }
        scene.light.direction = d.normalize();
    }
    if let Some(d) = &doc.dynamic {
        scene.dynamic.on = d.on.unwrap_or(true);
        if let Some(m) = &d.method {
            scene.dynamic.method = match m.as_str() {
                "cube" => crate::DynamicMethod::Cube,
                "exact" => crate::DynamicMethod::Exact,
                _ => return Err(format!("dynamic method: {m:?} is not one of cube, exact")),
            };
        }
        scene.dynamic.size = d.size.unwrap_or(scene.dynamic.size);
        scene.dynamic.faces_per_frame = d.faces_per_frame.unwrap_or(scene.dynamic.faces_per_frame);
    }
    if let Some(p) = &doc.probe {
        scene.probe.local = p.local.unwrap_or(true);
        if let Some(c) = p.position {
            scene.probe.position = Vec3::from_array(c);
        }
        if let Some([lo, hi]) = p.bounds {
            (scene.probe.min, scene.probe.max) = (Vec3::from_array(lo), Vec3::from_array(hi));
        }
    }
    for (i, p) in doc.probes.iter().enumerate() {
        scene.probes.push(reflection_probe(p, dir).map_err(|e| format!("probe {}: {e}", i + 1))?);
    }
    let mut model = None;
    for (i, o) in doc.objects.iter().enumerate() {
        let at = |m: String| format!("object {}: {m}", i + 1);
        let (object, material) = object(o).map_err(at)?;
        if object.shape == Shape::Model {
            if i > 0 {
                return Err(at("only the first object can be a glTF model".into()));
            }
            let file =
                o.model.as_deref().ok_or_else(|| at("shape \"model\" needs model = \"FILE.glb\"".into()))?;
            model = Some(dir.join(file));
        } else if o.model.is_some() {
            return Err(at("model = ... goes with shape = \"model\"".into()));
        }
        if i == 0 && o.moves.is_some() {
            return Err(at(
                "moves = ... is for the other objects (the main one is always baked into probes)".into(),
            ));
        }
        if i == 0 {
            scene.object = Some(object);
            scene.material = material;
        } else {
            scene.props.push(Prop { object, material, moves: o.moves.unwrap_or(false) });
        }
    }
    scene.validate().map_err(|e| e.to_string())?;
    let camera = doc.camera.as_ref().map(|c| {
        let d = OrbitCamera::default();
        OrbitCamera {
            yaw_deg: c.yaw.unwrap_or(d.yaw_deg),
            pitch_deg: c.pitch.unwrap_or(d.pitch_deg),
            distance: c.distance.unwrap_or(d.distance),
            fov_y_deg: c.fov.unwrap_or(d.fov_y_deg),
            target: c.target.map_or(d.target, Vec3::from_array),
            ..d
        }
    });
    if let Some(c) = &camera {
        c.validate().map_err(|e| format!("camera: {e}"))?;
    }
    let environment = doc.environment.map(|e| {
        if e.starts_with("builtin:") || Path::new(&e).is_absolute() {
            e
        } else {
            dir.join(e).display().to_string()
        }
    });
    Ok(SceneFile { path: PathBuf::new(), scene, camera, environment, model })
}

/// One `[[probes]]` entry, checked: the influence box is the proxy box unless given, the
/// blend distance 0 (a hard edge) unless given, and a cube path is resolved against `dir`.
fn reflection_probe(p: &ProbesDoc, dir: &Path) -> Result<ReflectionProbe, String> {
    let corners = |[lo, hi]: [[f32; 3]; 2]| [Vec3::from_array(lo), Vec3::from_array(hi)];
    let proxy = corners(p.proxy);
    let probe = ReflectionProbe {
        position: Vec3::from_array(p.position),
        proxy,
        influence: p.influence.map_or(proxy, corners),
        blend: match p.blend {
            Some(ScaleDoc::Uniform(b)) => Vec3::splat(b),
            Some(ScaleDoc::Axes(a)) => Vec3::from_array(a),
            None => Vec3::ZERO,
        },
        importance: p.importance.unwrap_or(0),
        cube: p.cube.as_ref().map(|c| dir.join(c)),
    };
    probe.validate().map_err(|e| e.to_string())?;
    Ok(probe)
}

/// One `[[objects]]` entry as a placed shape and its material.
fn object(o: &ObjectDoc) -> Result<(SceneObject, Material), String> {
    let shape = match o.shape.trim().to_ascii_lowercase().as_str() {
        "model" => Shape::Model,
        s => {
            Shape::parse(s).ok_or_else(|| format!("shape {s:?} is not one of sphere, cube, plane, model"))?
        }
    };
    let mut object = SceneObject::new(shape);
    if let Some(p) = o.position {
        object.transform.translation = Vec3::from_array(p);
    }
    match o.scale {
        Some(ScaleDoc::Uniform(s)) => object.transform.scale = Vec3::splat(s),
        Some(ScaleDoc::Axes(a)) => object.transform.scale = Vec3::from_array(a),
        None => {}
    }
    if let Some([x, y, z]) = o.rotation {
        object.transform.rotation =
            Quat::from_euler(EulerRot::YXZ, y.to_radians(), x.to_radians(), z.to_radians());
    }
    object.transform.validate().map_err(|e| e.to_string())?;
    let mut m = Material::default();
    // The preset and the refraction first, as on the command line: an explicit F0 after.
    let preset = match &o.material {
        Some(name) => Some(crate::material::MaterialPreset::parse(name).ok_or_else(|| {
            format!("material {name:?} is not one of plastic, metal, glass, water, diamond")
        })?),
        None => None,
    };
    let refraction = crate::choices::RefractionChoices {
        preset,
        ior: o.ior,
        transmission: o.transmission,
        thin_walled: o.thin,
        thickness: o.thickness,
        attenuation: o.attenuation.as_ref().map(|a| (Vec3::from_array(a.color), a.distance)),
        dispersion: o.dispersion,
        exact_fresnel: o.exact_fresnel,
    };
    refraction.apply(&mut m);
    match &o.f0 {
        Some(F0Doc::Value(v)) => m.f0 = F0::new(*v).map_err(|e| e.to_string())?,
        Some(F0Doc::Name(n)) => m.f0 = F0::parse(n).map_err(|e| e.to_string())?,
        None => {}
    }
    if shape == Shape::Model {
        // A model suggests its own F0 unless the file sets one.
        m.f0_from_model = o.f0.is_none();
    }
    if let Some(c) = o.base_color {
        m.base_color = Vec3::from_array(c);
    }
    m.roughness = o.roughness.unwrap_or(m.roughness);
    m.shininess = o.shininess.unwrap_or(m.shininess);
    m.env_mapping = o.env_mapping.unwrap_or(m.env_mapping);
    m.validate().map_err(|e| e.to_string())?;
    Ok((object, m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_deep_arrays_error_is_cut_to_an_excerpt() {
        let text = format!("environment = {}1{}\n", "[".repeat(20_000), "]".repeat(19_999));
        let e = parse(&text, Path::new(".")).unwrap_err();
        assert!(e.len() < 2_000, "{} bytes of error", e.len());
        assert!(e.lines().all(|l| l.chars().count() <= MAX_ERROR_LINE + 4), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_pipes_and_oversized_files_are_refused_without_reading_them_whole() {
        let e = load(Path::new("/dev/zero")).unwrap_err();
        assert!(e.message.contains("not a regular file"), "{e:?}");
        let tmp = tempfile::tempdir().unwrap();
        let fifo = tmp.path().join("scene.toml");
        if std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
            // Opened without a writer: refused at once, not blocked on.
            let e = load(&fifo).unwrap_err();
            assert!(e.message.contains("not a regular file"), "{e:?}");
        } else {
            envmap_testkit::skip::skip("mkfifo is not available: the FIFO part did not run");
        }
        let big = tmp.path().join("big.toml");
        std::fs::write(&big, "# ".repeat(MAX_BYTES as usize)).unwrap();
        let e = load(&big).unwrap_err();
        assert!(e.message.contains("too large"), "{e:?}");
        let bad = tmp.path().join("bad.toml");
        std::fs::write(&bad, [0xff, 0xfe, b'\n']).unwrap();
        assert!(load(&bad).unwrap_err().message.contains("UTF-8"));
    }

    #[test]
    fn a_scene_of_several_objects_reads_as_written() {
        let text = r#"
            environment = "faces/creek"
            [camera]
            yaw = 30.0
            distance = 8.0
            [dynamic]
            size = 128
            method = "exact"
            [[objects]]
            shape = "sphere"
            position = [-1.2, 0.0, 0.0]
            f0 = "metal"
            [[objects]]
            shape = "sphere"
            position = [1.2, 0.0, 0.0]
            scale = 0.8
            f0 = 0.04
            base_color = [0.8, 0.05, 0.05]
            [[objects]]
            shape = "plane"
            position = [0.0, -1.0, 0.0]
            scale = [6.0, 1.0, 6.0]
            rotation = [0.0, 90.0, 0.0]
            roughness = 0.4
        "#;
        let f = parse(text, Path::new("/scenes")).unwrap();
        let s = &f.scene;
        assert_eq!(s.object.unwrap().transform.translation, Vec3::new(-1.2, 0.0, 0.0));
        assert_eq!(s.material.f0, F0::METAL);
        assert_eq!(s.props.len(), 2);
        assert_eq!(s.props[0].material.f0.get(), 0.04);
        assert_eq!(s.props[0].material.base_color, Vec3::new(0.8, 0.05, 0.05));
        assert_eq!(s.props[0].object.transform.scale, Vec3::splat(0.8));
        assert_eq!(s.props[1].object.shape, Shape::Plane);
        assert_eq!(s.props[1].object.transform.scale, Vec3::new(6.0, 1.0, 6.0));
        let turned = s.props[1].object.transform.rotation * Vec3::X;
        assert!((turned - Vec3::NEG_Z).length() < 1e-5, "{turned}");
        assert_eq!(s.props[1].material.roughness, 0.4);
        assert!(s.dynamic.on && s.dynamic.size == 128 && s.exact_reflections());
        let cam = f.camera.unwrap();
        assert_eq!((cam.yaw_deg, cam.distance), (30.0, 8.0));
        assert_eq!(f.environment.as_deref(), Some("/scenes/faces/creek"));
        assert_eq!(f.model, None);
    }

    #[test]
    fn clear_materials_read_as_on_the_command_line() {
        let text = r#"
            [[objects]]
            shape = "sphere"
            material = "glass"
            [[objects]]
            shape = "cube"
            ior = 1.33
            exact_fresnel = true
            attenuation = { color = [0.3, 0.7, 0.9], distance = 2.0 }
            [[objects]]
            shape = "sphere"
            material = "diamond"
            thin = true
            thickness = 0.05
            transmission = 0.5
        "#;
        let s = parse(text, Path::new(".")).unwrap().scene;
        let glass = s.material.transmission;
        assert!(glass.is_on() && glass.ior == 1.5, "{glass:?}");
        let water = s.props[0].material.transmission;
        assert_eq!((water.weight, water.ior, water.exact_fresnel), (1.0, 1.33, true));
        assert_eq!(
            (water.attenuation_color, water.attenuation_distance),
            (Vec3::new(0.3, 0.7, 0.9), Some(2.0))
        );
        let shell = s.props[1].material.transmission;
        assert_eq!((shell.ior, shell.thin_walled, shell.thickness, shell.weight), (2.42, true, 0.05, 0.5));
        let err = |text: &str| parse(text, Path::new(".")).unwrap_err();
        assert!(err("[[objects]]\nshape = \"sphere\"\nmaterial = \"jade\"").contains("jade"));
        assert!(err("[[objects]]\nshape = \"sphere\"\nior = 9.0").contains("IOR"));
        assert!(err("[[objects]]\nshape = \"plane\"\nmaterial = \"glass\"").contains("transmission"));
    }

    #[test]
    fn mistakes_are_named() {
        let err = |text: &str| parse(text, Path::new(".")).unwrap_err();
        assert!(err("[[objects]]\nshape = \"teapot\"").contains("teapot"));
        let e = err("[[objects]]\nshape = \"sphere\"\nroughnes = 0.3");
        assert!(e.contains("roughnes"), "{e}");
        let e = err("[[objects]]\nshape = \"sphere\"\nf0 = 3.0");
        assert!(e.contains("object 1") && e.contains("F0"), "{e}");
        let e = err("[[objects]]\nshape = \"sphere\"\n[[objects]]\nshape = \"model\"\nmodel = \"a.glb\"");
        assert!(e.contains("object 2") && e.contains("first object"), "{e}");
        assert!(err("[[objects]]\nshape = \"model\"").contains("model = "));
        assert!(err("[[objects]]\nshape = \"cube\"\nscale = 0.0").contains("scale"));
        assert!(err("[light]\ndirection = [0.0, 0.0, 0.0]").contains("light"));
        assert!(err("[dynamic]\nsize = 1").contains("dynamic cube size"));
        assert!(err("[dynamic]\nmethod = \"mirror\"").contains("cube, exact"));
        assert!(err("[camera]\ndistance = -2.0").contains("camera"));
        assert!(err("objects = 3").contains("objects"));
        // A model first is fine, resolved against the file's folder.
        let f = parse("[[objects]]\nshape = \"model\"\nmodel = \"m/fox.glb\"", Path::new("/s")).unwrap();
        assert_eq!(f.model, Some(PathBuf::from("/s/m/fox.glb")));
        assert!(f.scene.material.f0_from_model);
        // No objects: the sky alone.
        assert_eq!(parse("", Path::new(".")).unwrap().scene.object, None);
    }

    #[test]
    fn probes_read_as_written_and_their_mistakes_are_named_with_the_key() {
        let text = r#"
            [[probes]]
            position = [-2.0, 1.5, 0.0]
            proxy = [[-4.0, 0.0, -2.0], [0.0, 3.0, 2.0]]
            influence = [[-4.0, 0.0, -2.0], [0.5, 3.0, 2.0]]
            blend = [0.5, 0.0, 0.25]
            importance = 2
            cube = "baked/left.ktx2"
            [[probes]]
            position = [2.0, 1.5, 0.0]
            proxy = [[0.0, 0.0, -2.0], [4.0, 3.0, 2.0]]
        "#;
        let s = parse(text, Path::new("/s")).unwrap().scene;
        assert_eq!(s.probes.len(), 2);
        let (a, b) = (&s.probes[0], &s.probes[1]);
        assert_eq!(a.influence[1], Vec3::new(0.5, 3.0, 2.0));
        assert_eq!((a.blend, a.importance), (Vec3::new(0.5, 0.0, 0.25), 2));
        assert_eq!(a.cube.as_deref(), Some(Path::new("/s/baked/left.ktx2")));
        // The influence box defaults to the proxy box, the blend to a hard edge.
        assert_eq!((b.influence, b.blend, b.importance, b.cube.clone()), (b.proxy, Vec3::ZERO, 0, None));
        let err = |text: &str| parse(text, Path::new(".")).unwrap_err();
        let probe = |rest: &str| format!("[[probes]]\nposition = [0.0, 1.0, 0.0]\n{rest}");
        let e = err(&probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\nimportanc = 1"));
        assert!(e.contains("importanc"), "{e}");
        let e = err(&probe("proxy = [[1.0, 0.0, -1.0], [-1.0, 2.0, 1.0]]"));
        assert!(e.contains("probe 1: proxy") && e.contains("inverted"), "{e}");
        let e = err(&probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 0.0, 1.0]]"));
        assert!(e.contains("probe 1: proxy") && e.contains("empty"), "{e}");
        let e = err(&probe("proxy = [[-1.0, 2.0, -1.0], [1.0, 3.0, 1.0]]"));
        assert!(e.contains("probe 1: position") && e.contains("inside the proxy box"), "{e}");
        let e = err(&probe(
            "proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\ninfluence = [[0.0, 0.0, 0.0], [0.0, 1.0, 1.0]]",
        ));
        assert!(e.contains("probe 1: influence"), "{e}");
        let e = err(&probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\nblend = -0.5"));
        assert!(e.contains("probe 1: blend"), "{e}");
        let e = err(&probe("influence = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]"));
        assert!(e.contains("proxy"), "{e}");
        let ok = probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\n");
        let e = err(&format!("{ok}[dynamic]\non = true"));
        assert!(e.contains("probes") && e.contains("dynamic"), "{e}");
        let e = err(&ok.repeat(5));
        assert!(e.contains("at most 4"), "{e}");
    }

    #[test]
    fn files_are_checked_before_they_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let big = dir.path().join("big.toml");
        std::fs::write(&big, vec![b'#'; (MAX_BYTES + 1) as usize]).unwrap();
        let e = load(&big).unwrap_err().to_string();
        assert!(e.contains("big.toml") && e.contains("too large"), "{e}");
        let e = load(&dir.path().join("missing.toml")).unwrap_err().to_string();
        assert!(e.contains("missing.toml") && e.contains("cannot read"), "{e}");
        let bad = dir.path().join("bad.toml");
        std::fs::write(&bad, "[[objects]\n").unwrap();
        let e = load(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.toml") && e.contains("line 1"), "{e}");
    }
}
