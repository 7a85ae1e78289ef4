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
//! parallax = "depth"            # box (default): box-projected; depth: by the bake's distances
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
//! Every key is checked: an unknown one or a value out of range is an error naming the
//! file and the key. Any number of objects can be glTF models when the first one is: the
//! others are placed by their transforms and drawn with it as one mesh
//! ([`crate::model::placed`]), each with its glTF materials.

use crate::camera::OrbitCamera;
use crate::geometry::{SceneObject, Shape};
use crate::material::{F0, Material};
use crate::probes::{Parallax, ReflectionProbe};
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
    /// The scene's other models, each placed in the world: drawn as part of the main
    /// object's mesh ([`crate::model::placed`]; load them with [`SceneFile::load_model`]).
    pub more_models: Vec<crate::model::placed::PlacedModel>,
}

impl SceneFile {
    /// The main object's model with the scene's other models put into its space, or
    /// `None` where the main object is no model.
    pub fn load_model(
        &self,
        limits: &crate::model::ModelLimits,
    ) -> Option<Result<crate::model::Model, crate::model::ModelError>> {
        let main = self.model.as_deref()?;
        let at = self.scene.object.map(|o| o.transform).unwrap_or_default();
        Some(crate::model::placed::load_placed((main, &at), &self.more_models, limits))
    }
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
    parallax: Option<String>,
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
    let (mut model, mut more_models) = (None, Vec::new());
    for (i, o) in doc.objects.iter().enumerate() {
        let at = |m: String| format!("object {}: {m}", i + 1);
        let (object, material) = object(o).map_err(at)?;
        if object.shape == Shape::Model {
            let file =
                o.model.as_deref().ok_or_else(|| at("shape \"model\" needs model = \"FILE.glb\"".into()))?;
            if i > 0 {
                // Drawn as part of the first object's mesh: placed, with its glTF materials.
                if model.is_none() {
                    return Err(at("a second model needs a model as the first object (the scene's models are drawn together as its main object)".into()));
                }
                if let Some(key) = material_key(o) {
                    return Err(at(format!(
                        "{key} = ...: a model after the first takes its materials from its glTF file and the first object's settings"
                    )));
                }
                let path = dir.join(file);
                more_models.push(crate::model::placed::PlacedModel { path, transform: object.transform });
                continue;
            }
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
    Ok(SceneFile { path: PathBuf::new(), scene, camera, environment, model, more_models })
}

/// The first material key an object sets (`moves` among them: a model drawn with the main
/// object's mesh is baked with it), if any.
fn material_key(o: &ObjectDoc) -> Option<&'static str> {
    [
        ("f0", o.f0.is_some()),
        ("base_color", o.base_color.is_some()),
        ("roughness", o.roughness.is_some()),
        ("shininess", o.shininess.is_some()),
        ("env_mapping", o.env_mapping.is_some()),
        ("material", o.material.is_some()),
        ("ior", o.ior.is_some()),
        ("transmission", o.transmission.is_some()),
        ("thin", o.thin.is_some()),
        ("thickness", o.thickness.is_some()),
        ("attenuation", o.attenuation.is_some()),
        ("dispersion", o.dispersion.is_some()),
        ("exact_fresnel", o.exact_fresnel.is_some()),
        ("moves", o.moves.is_some()),
    ]
    .into_iter()
    .find_map(|(k, set)| set.then_some(k))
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
        parallax: match p.parallax.as_deref().map(str::trim) {
            None => Parallax::Box,
            Some(name) => Parallax::from_name(name)
                .ok_or_else(|| format!("parallax: expected \"box\" or \"depth\", got {name:?}"))?,
        },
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
mod tests;
