//! Command-line arguments shared by `render` and `bench`, and their parsers.
//!
//! Every value is checked while parsing, so a bad value is a usage error (exit code 2)
//! that names the option, before anything is loaded or rendered.

use crate::parse::*;
use clap::{Args, ValueEnum};
use envmap_core::{F0, LoadOptions, OrbitCamera, Scene, SceneChoices, Shape, cpu::RenderSettings};
use glam::Vec3;

/// Which renderer runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// The wgpu renderer (Vulkan, Metal, DX12 or GL; lavapipe without a GPU).
    Gpu,
    /// The multi-threaded CPU reference renderer.
    Cpu,
}

/// What the reflective object is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ObjectArg {
    /// A built-in shape.
    Shape(Shape),
    /// A glTF model (`.gltf` or `.glb`).
    Model(std::path::PathBuf),
    /// No object: the skybox alone.
    None,
}

impl ObjectArg {
    /// The object the scene shows (a model's file is loaded apart).
    pub fn shape(&self) -> Option<Shape> {
        match self {
            ObjectArg::Shape(s) => Some(*s),
            ObjectArg::Model(_) => Some(Shape::Model),
            ObjectArg::None => None,
        }
    }
}

/// Roughness, exposure, tone mapping and rotation: the same flags for the viewer, `render`
/// and `bench` (unset: the viewer keeps what it remembered, the others use the defaults).
#[derive(Args, Debug, Clone, Default)]
pub struct LookArgs {
    /// GGX roughness in [0, 1]: 0 is the mirror; larger blurs the reflection.
    #[arg(long, value_parser = parse_unit, value_name = "R")]
    pub roughness: Option<f32>,
    /// Exposure in stops (EV), in [-20, 20].
    #[arg(long, value_parser = parse_exposure, allow_negative_numbers = true, value_name = "EV")]
    pub exposure: Option<f32>,
    /// Tone mapper from HDR to the display.
    #[arg(long, value_parser = parse_tonemap, value_name = "none|aces|neutral|reinhard|agx")]
    pub tonemap: Option<envmap_core::tonemap::ToneMapper>,
    /// Rotation of the environment about +Y, in degrees.
    #[arg(long, value_parser = parse_env_rotation, allow_negative_numbers = true, value_name = "DEG")]
    pub env_rotation: Option<f32>,
    /// Whose cube-map convention lookups follow: envmap (also Bevy's, Unity's and
    /// Babylon.js's) or threejs (three.js mirrors x where envmap mirrors z, so its
    /// pictures are turned by 180° about +Y).
    #[arg(long, value_parser = parse_convention, value_name = "envmap|threejs")]
    pub convention: Option<envmap_core::Convention>,
    /// How reflections and the skybox read the cube map: as a distant environment,
    /// box-projected from a local probe (--probe-position, --probe-box) captured inside a
    /// room, or (dynamic) the main object's from a cube map of the scene around it,
    /// captured at its centre every frame, so that it reflects the other objects (the sky
    /// and the others keep the default lookup), or (exact) every object's reflected rays
    /// traced among the other built-in shapes, one surface deeper where they meet a
    /// mirror. Default: local for builtin:room (its own box), else distant.
    #[arg(long, value_parser = parse_reflections, value_name = "distant|local|dynamic|exact")]
    pub reflections: Option<Reflections>,
    /// Face size of the dynamic cube map (--reflections dynamic), 4 to 2048 texels.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(4..=2048))]
    pub dynamic_size: Option<u32>,
    /// Faces of the dynamic cube map captured a frame once it is whole, 1 to 6 (the GPU's
    /// budget; a single picture always captures all six).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..=6))]
    pub dynamic_faces: Option<u32>,
    /// Where the cube map was captured, X,Y,Z, inside --probe-box (default: builtin:room's
    /// centre, 0,1.5,0).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, value_name = "X,Y,Z")]
    pub probe_position: Option<Vec3>,
    /// The local probe's proxy box, MINX,MINY,MINZ,MAXX,MAXY,MAXZ (default: builtin:room's,
    /// -5,-1,-5,5,4,5).
    #[arg(long, value_parser = parse_box, allow_hyphen_values = true, value_name = "X0,Y0,Z0,X1,Y1,Z1")]
    pub probe_box: Option<(Vec3, Vec3)>,
}

impl LookArgs {
    /// The probe choices, with `env`'s default: builtin:room turns box projection on.
    pub fn probe_choices(&self, env: Option<&str>) -> envmap_core::ProbeChoices {
        let room = env.is_some_and(|e| e.trim() == "builtin:room");
        let chosen = match self.reflections {
            Some(Reflections::Distant) => Some(false),
            Some(Reflections::Local) => Some(true),
            Some(Reflections::Dynamic | Reflections::Exact) | None => None,
        };
        let local =
            chosen.or((room || self.probe_position.is_some() || self.probe_box.is_some()).then_some(true));
        envmap_core::ProbeChoices { local, position: self.probe_position, bounds: self.probe_box }
    }
}

/// How reflections read the surroundings (`--reflections`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reflections {
    /// The cube map as a distant environment.
    Distant,
    /// Box-projected from the local probe.
    Local,
    /// The main object's from a cube map captured around it.
    Dynamic,
    /// Every object's reflected rays traced among the others.
    Exact,
}

/// The material preset and refraction: the same flags for the viewer, `render` and
/// `bench`.
#[derive(Args, Debug, Clone, Default)]
pub struct MaterialArgs {
    /// Material preset: opaque plastic or metal, or clear glass (n 1.5), water (1.33) or
    /// diamond (2.42, with dispersion). Other flags adjust it.
    #[arg(long, value_parser = parse_preset, value_name = "plastic|metal|glass|water|diamond")]
    pub material: Option<envmap_core::MaterialPreset>,
    /// Index of refraction in [1, 4], or water, glass or diamond. F0 follows from it, and
    /// the object becomes transmissive unless --transmission says otherwise.
    #[arg(long, value_parser = parse_ior, value_name = "N|water|glass|diamond")]
    pub ior: Option<f32>,
    /// Fraction of the unreflected light that passes into the object, in [0, 1]
    /// (0: opaque, Phong-shaded).
    #[arg(long, value_parser = parse_unit, value_name = "T")]
    pub transmission: Option<f32>,
    /// A thin shell (a bubble, a window) instead of a solid.
    #[arg(long)]
    pub thin: bool,
    /// World units of material: a thin shell's wall, or the path through a glTF model.
    #[arg(long, value_parser = parse_thickness, value_name = "D")]
    pub thickness: Option<f32>,
    /// Absorption: the linear colour R,G,B (each in (0, 1]) white light turns after
    /// DIST world units inside.
    #[arg(long, value_parser = parse_attenuation, value_name = "R,G,B@DIST")]
    pub attenuation: Option<(Vec3, f32)>,
    /// Chromatic dispersion as glTF defines it, 20 / the Abbe number (0: none; diamond's
    /// is 0.36; a few give a clear rainbow fringe).
    #[arg(long, value_parser = parse_dispersion, value_name = "D")]
    pub dispersion: Option<f32>,
    /// How light through the object is split at its surface: the exact dielectric
    /// Fresnel equations (the default) or Schlick's approximation.
    #[arg(long, value_enum, value_name = "exact|schlick")]
    pub fresnel: Option<FresnelArg>,
    /// The same as `--fresnel exact`, now the default.
    #[arg(long, hide = true, conflicts_with = "fresnel")]
    pub exact_fresnel: bool,
}

/// The Fresnel term of a transmissive material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FresnelArg {
    /// The dielectric Fresnel equations.
    Exact,
    /// Schlick's approximation from the index's F0.
    Schlick,
}

impl MaterialArgs {
    /// These flags as choices.
    pub fn choices(&self) -> envmap_core::RefractionChoices {
        envmap_core::RefractionChoices {
            preset: self.material,
            ior: self.ior,
            transmission: self.transmission,
            thin_walled: self.thin.then_some(true),
            thickness: self.thickness,
            attenuation: self.attenuation,
            dispersion: self.dispersion,
            exact_fresnel: match (self.fresnel, self.exact_fresnel) {
                (Some(f), _) => Some(f == FresnelArg::Exact),
                (None, true) => Some(true),
                (None, false) => None,
            },
        }
    }
}

/// How `envmap` with no subcommand opens the viewer.
#[derive(Args, Debug, Clone, Default)]
pub struct ViewerArgs {
    /// Open this scene file (TOML: objects, materials, camera, light, environment; see
    /// assets/scenes/README.md) instead of the remembered scene.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<std::path::PathBuf>,
    /// Open this environment (builtin:sky, builtin:debug, builtin:room, a folder, an image or a .ktx2).
    #[arg(long, value_name = "ENV")]
    pub env: Option<String>,
    /// Show this object: a built-in shape, none, or a glTF model file.
    #[arg(long, value_parser = parse_object, value_name = "sphere|cube|plane|none|PATH.gltf|PATH.glb")]
    pub object: Option<ObjectArg>,
    /// Start with this F0.
    #[arg(long, value_parser = parse_f0, value_name = "dielectric|moderate|metal|FLOAT")]
    pub f0: Option<F0>,
    #[command(flatten)]
    pub look: LookArgs,
    #[command(flatten)]
    pub material: MaterialArgs,
    #[command(flatten)]
    pub load: LoadArgs,
    /// Close the window after this many frames (for smoke tests).
    #[arg(long, value_name = "N")]
    pub quit_after_frames: Option<u64>,
    /// Ignore the settings remembered from the last run.
    #[arg(long)]
    pub fresh: bool,
    /// Append each frame's time to FILE (one line a frame: frame number, milliseconds
    /// since the previous frame, and the environment on screen).
    #[arg(long, value_name = "FILE")]
    pub frame_log: Option<std::path::PathBuf>,
    /// Switch between these environments (comma-separated specs) every
    /// --cycle-frames frames, redrawing continuously: for measuring frame times while
    /// environments change.
    #[arg(long, value_name = "SPEC,SPEC,...", value_delimiter = ',')]
    pub cycle_envs: Vec<String>,
    /// Frames between switches of --cycle-envs.
    #[arg(long, value_name = "N", default_value_t = 30, value_parser = clap::value_parser!(u64).range(1..))]
    pub cycle_frames: u64,
}

impl LookArgs {
    /// These flags as scene choices, with `env`'s default for the probe (see
    /// [`LookArgs::probe_choices`]).
    pub fn choices(&self, env: Option<&str>) -> SceneChoices {
        SceneChoices {
            roughness: self.roughness,
            exposure: self.exposure,
            tonemap: self.tonemap,
            env_rotation_deg: self.env_rotation,
            convention: self.convention,
            probe: self.probe_choices(env),
            dynamic: self.reflections.map(|r| matches!(r, Reflections::Dynamic | Reflections::Exact)),
            dynamic_method: self.reflections.and_then(|r| match r {
                Reflections::Dynamic => Some(envmap_core::DynamicMethod::Cube),
                Reflections::Exact => Some(envmap_core::DynamicMethod::Exact),
                _ => None,
            }),
            dynamic_size: self.dynamic_size,
            dynamic_faces: self.dynamic_faces,
            ..SceneChoices::default()
        }
    }
}

impl ViewerArgs {
    /// The viewer's start-up options (reading `--scene`, which can fail).
    pub fn options(&self) -> anyhow::Result<envmap_viewer::ViewerOptions> {
        let file = self.scene.as_deref().map(envmap_core::scene_file::load).transpose()?;
        let env = self.env.clone().or_else(|| file.as_ref().and_then(|f| f.environment.clone()));
        Ok(envmap_viewer::ViewerOptions {
            base_scene: file.as_ref().map(|f| f.scene.clone()),
            camera: file.as_ref().and_then(|f| f.camera),
            env: env.clone(),
            // A model shows once it has loaded; until then, the remembered object.
            scene: SceneChoices {
                object: self
                    .object
                    .as_ref()
                    .filter(|o| !matches!(o, ObjectArg::Model(_)))
                    .map(ObjectArg::shape),
                f0: self.f0,
                refraction: self.material.choices(),
                ..self.look.choices(env.as_deref())
            },
            model: match &self.object {
                Some(ObjectArg::Model(p)) => Some(p.display().to_string()),
                Some(_) => None,
                None => file.as_ref().and_then(|f| f.model.as_ref()).map(|p| p.display().to_string()),
            },
            // A scene file's other models, placed with its first (not with --object).
            more_models: match (&self.object, &file) {
                (None, Some(f)) => f.more_models.clone(),
                _ => Vec::new(),
            },
            quit_after_frames: self.quit_after_frames,
            fresh: self.fresh,
            // Native pipelines are made by the first frame (ViewerOptions::screen).
            screen: None,
            frame_log: self.frame_log.clone(),
            cycle_envs: self.cycle_envs.clone(),
            cycle_frames: self.cycle_frames,
            screenshot_dir: None,
            memory_budget: self.load.memory_budget,
            face_size: self.load.face_size,
        })
    }
}

/// How environments and models load: the viewer's and `render`/`bench`'s.
#[derive(Args, Debug, Clone, Default)]
pub struct LoadArgs {
    /// Face size of the cube: a panorama is converted to it, and six faces or a cross
    /// are resampled to it while they decode (to fit large inputs in --memory-budget).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub face_size: Option<u32>,
    /// Most memory decoded data may take while loading (the cube and the images being
    /// decoded; a model's buffers, vertices and textures), such as 512MiB or 2GiB.
    /// Default: 1GiB (the viewer: the last one set).
    #[arg(long, value_name = "SIZE", value_parser = envmap_core::load::parse_bytes)]
    pub memory_budget: Option<u64>,
}

impl LoadArgs {
    /// These flags as options for loading an environment.
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions { face_size: self.face_size, memory_budget: self.budget(), ..LoadOptions::default() }
    }

    /// These flags as limits for loading a model.
    pub fn model_limits(&self) -> envmap_core::model::ModelLimits {
        envmap_core::model::ModelLimits { memory_budget: self.budget(), ..Default::default() }
    }

    pub fn budget(&self) -> u64 {
        self.memory_budget.unwrap_or(envmap_core::load::DEFAULT_MEMORY_BUDGET)
    }
}

/// The scene, camera and image options common to `render` and `bench`.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// A scene file (TOML: objects, materials, camera, light, environment; see
    /// assets/scenes/README.md). The other flags change what it sets.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<std::path::PathBuf>,
    /// The scene file, once read ([`SceneArgs::read_scene_file`]).
    #[arg(skip)]
    pub file: Option<envmap_core::scene_file::SceneFile>,
    /// Environment: builtin:sky, builtin:debug, builtin:room, a folder of six faces, one image (cross,
    /// strip or 2:1 panorama), or a .ktx2 cube map. Default: the scene file's, else builtin:sky.
    #[arg(long, value_name = "ENV")]
    pub env: Option<String>,
    #[command(flatten)]
    pub load: LoadArgs,
    /// The (main) reflective object: a built-in shape, none, or a glTF model file.
    /// Default: the scene file's first object, else a sphere.
    #[arg(long, value_parser = parse_object, value_name = "sphere|cube|plane|none|PATH.gltf|PATH.glb")]
    pub object: Option<ObjectArg>,
    /// Reflectance at normal incidence: a preset or a number in [0, 1]. Default: moderate,
    /// or for a glTF model, 0.04 + 0.96 × its metallic factor.
    #[arg(long, value_parser = parse_f0, value_name = "dielectric|moderate|metal|FLOAT")]
    pub f0: Option<F0>,
    /// Base colour of the Phong term, linear R,G,B in [0, 1] (or #RRGGBB in sRGB).
    #[arg(long, value_parser = parse_color, value_name = "R,G,B")]
    pub base_color: Option<Vec3>,
    /// Phong exponent, in [1, 10000].
    #[arg(long, value_parser = parse_shininess, value_name = "N")]
    pub shininess: Option<f32>,
    /// Direction towards the light, X,Y,Z (any length but zero).
    #[arg(long, value_parser = parse_light_dir, allow_hyphen_values = true, value_name = "X,Y,Z")]
    pub light_dir: Option<Vec3>,
    #[command(flatten)]
    pub look: LookArgs,
    #[command(flatten)]
    pub material: MaterialArgs,
    /// Where the object stands, X,Y,Z (default: the origin).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, value_name = "X,Y,Z")]
    pub position: Option<Vec3>,
    /// Light the ambient term with the environment's irradiance (spherical harmonics).
    #[arg(long)]
    pub diffuse_ibl: bool,
    /// Turn environment mapping off: the object shows Phong shading alone.
    #[arg(long)]
    pub no_envmap: bool,
    /// Do not draw the environment behind the object.
    #[arg(long)]
    pub no_skybox: bool,
    /// Image size.
    #[arg(long, default_value = "1280x720", value_parser = parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Camera yaw in degrees (0 looks down -Z; positive swings the eye towards +X).
    #[arg(long, value_parser = parse_finite, allow_negative_numbers = true, value_name = "DEG")]
    pub yaw: Option<f32>,
    /// Camera pitch in degrees, in [-90, 90] (positive looks down from above).
    #[arg(long, value_parser = parse_pitch, allow_negative_numbers = true, value_name = "DEG")]
    pub pitch: Option<f32>,
    /// Camera distance from the target.
    #[arg(long, value_parser = parse_distance, value_name = "D")]
    pub distance: Option<f32>,
    /// Field of view in degrees across the image's shorter side, in [1, 179].
    #[arg(long, value_parser = parse_fov, value_name = "DEG")]
    pub fov: Option<f32>,
    /// Samples a pixel: 4 (MSAA pattern) or 1.
    #[arg(long, default_value_t = 4, value_parser = parse_msaa, value_name = "1|4")]
    pub msaa: u32,
    /// Renderer.
    #[arg(long, value_enum, default_value = "gpu")]
    pub backend: Backend,
    /// What the CPU backend computes: the environment-mapped picture (envmap, the GPU's
    /// oracle), or the ray-traced ground truth it approximates (raytrace: every object,
    /// reflections between them, builtin:room as geometry and any other environment as
    /// infinitely far; opaque objects).
    #[arg(long, value_enum, default_value = "envmap")]
    pub reference: Reference,
    /// Ray-traced samples a pixel side with --reference raytrace (N × N a pixel); in
    /// `compare`, the environment-mapped pictures' too.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=envmap_core::cpu::MAX_SAMPLES_A_SIDE as i64), value_name = "N")]
    pub rays: u32,
}

/// What the CPU backend renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Reference {
    /// Environment mapping, as the GPU does.
    Envmap,
    /// The ray-traced ground truth.
    Raytrace,
}

impl SceneArgs {
    /// `"gpu"` or `"cpu"`.
    pub fn backend_name(&self) -> &'static str {
        match self.backend {
            Backend::Gpu => "gpu",
            Backend::Cpu => "cpu",
        }
    }

    /// What surrounds the object as geometry, for the ray tracer (`render --reference
    /// raytrace` and `compare`): an error where `--env` has none.
    pub fn surroundings<'c>(
        &self,
        env: &'c envmap_core::CubeMap,
        scene: &Scene,
    ) -> envmap_core::trace::Surroundings<'c> {
        use envmap_core::trace::Surroundings;
        Surroundings::of_environment(self.env()).unwrap_or_else(|| Surroundings::distant(env, scene))
    }

    /// The environment spec: `--env`, else the scene file's, else builtin:sky.
    pub fn env(&self) -> &str {
        self.env
            .as_deref()
            .or(self.file.as_ref().and_then(|f| f.environment.as_deref()))
            .unwrap_or("builtin:sky")
    }

    /// Read `--scene`, if given, so that the scene, the camera and the environment start
    /// from it.
    pub fn read_scene_file(&mut self) -> anyhow::Result<()> {
        if let Some(path) = &self.scene {
            self.file = Some(envmap_core::scene_file::load(path)?);
        }
        Ok(())
    }

    /// The glTF model file: `--object`'s, else the scene file's main object's.
    fn model_path(&self) -> Option<&std::path::Path> {
        match &self.object {
            Some(ObjectArg::Model(p)) => Some(p),
            Some(_) => None,
            None => self.file.as_ref().and_then(|f| f.model.as_deref()),
        }
    }

    /// The glTF model `--object` names, loaded (with a progress indication).
    pub fn load_model(&self) -> anyhow::Result<Option<envmap_core::model::Model>> {
        let Some(path) = self.model_path() else { return Ok(None) };
        // A scene file's models together (its other models placed into the first's space),
        // unless --object names one.
        let file = self.file.as_ref().filter(|_| self.object.is_none());
        let limits = self.load.model_limits();
        let model = crate::progress::with_spinner(&format!("loading {}", path.display()), || {
            file.and_then(|f| f.load_model(&limits))
                .unwrap_or_else(|| envmap_core::model::load_model(path, &limits))
        })?;
        for w in &model.warnings {
            eprintln!("warning: {}: {w}", path.display());
        }
        eprintln!(
            "model {}: {} vertices, {} triangles, {} textures",
            path.display(),
            model.vertex_count(),
            model.triangle_count(),
            model.textures.len()
        );
        Ok(Some(model))
    }

    /// The scene the options describe.
    pub fn scene(&self) -> Scene {
        let choices = SceneChoices {
            object: self.object.as_ref().map(ObjectArg::shape),
            f0: self.f0,
            base_color: self.base_color,
            shininess: self.shininess,
            env_mapping: self.no_envmap.then_some(false),
            light_dir: self.light_dir,
            skybox: self.no_skybox.then_some(false),
            diffuse_ibl: self.diffuse_ibl.then_some(true),
            refraction: self.material.choices(),
            position: self.position,
            ..self.look.choices(Some(self.env()))
        };
        let mut scene = self.file.as_ref().map_or_else(Scene::default, |f| f.scene.clone());
        choices.apply(&mut scene);
        scene
    }

    /// The camera the options describe, framing `model` when there is one (its distance
    /// and clip planes scale with the model's size unless `--distance` is given).
    pub fn camera(&self, model: Option<&envmap_core::model::Model>) -> OrbitCamera {
        let d = self.file.as_ref().and_then(|f| f.camera).unwrap_or_default();
        let angles = OrbitCamera {
            yaw_deg: self.yaw.unwrap_or(d.yaw_deg),
            pitch_deg: self.pitch.unwrap_or(d.pitch_deg),
            fov_y_deg: self.fov.unwrap_or(d.fov_y_deg),
            ..d
        };
        // A scene file's camera is the view its author chose; otherwise frame the model
        // where the scene places it (a model scaled to 0.05 covered 0.04 % of the picture
        // framed as if untransformed, and one moved to x = 40 was out of view).
        // A built-in shape moved or scaled (`--position 2.5,0,-1` by the room's wall left
        // the sphere half out of the picture) is framed the same way, where the scene has
        // nothing else to frame.
        let scene = self.scene();
        let framed = match (model, self.file.as_ref().and_then(|f| f.camera)) {
            (Some(m), None) => {
                let placed = scene.object.filter(|o| o.shape == envmap_core::Shape::Model);
                let t = placed.map(|o| o.transform).unwrap_or_default();
                let centre = t.matrix().transform_point3(m.center());
                angles.framing(centre, m.radius() * t.scale.max_element())
            }
            (None, None) => match scene.object {
                Some(o) if scene.props.is_empty() && o.shape != envmap_core::Shape::Model => {
                    angles.framing(o.transform.translation, o.transform.scale.max_element())
                }
                _ => angles,
            },
            _ => angles,
        };
        OrbitCamera { distance: self.distance.unwrap_or(framed.distance), ..framed }
    }

    /// Image size and sampling.
    pub fn settings(&self) -> RenderSettings {
        RenderSettings { width: self.size.0, height: self.size.1, samples: self.msaa }
    }

    /// How to load the environment.
    pub fn load_options(&self) -> LoadOptions {
        self.load.load_options()
    }
}

pub fn parse_object(s: &str) -> Result<ObjectArg, String> {
    if s.eq_ignore_ascii_case("none") {
        return Ok(ObjectArg::None);
    }
    let lower = s.to_ascii_lowercase();
    if lower.ends_with(".gltf") || lower.ends_with(".glb") {
        return Ok(ObjectArg::Model(s.into()));
    }
    Shape::parse(s).map(ObjectArg::Shape).ok_or_else(|| {
        format!("{s:?} is not an object; use sphere, cube, plane, none, or a .gltf or .glb file")
    })
}

fn parse_reflections(s: &str) -> Result<Reflections, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "distant" => Ok(Reflections::Distant),
        "local" | "box" => Ok(Reflections::Local),
        "dynamic" | "cube" => Ok(Reflections::Dynamic),
        "exact" => Ok(Reflections::Exact),
        _ => Err(format!("{s:?} is not a kind of reflection; use distant, local, dynamic or exact")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_parser() {
        assert_eq!(parse_object("none"), Ok(ObjectArg::None));
        assert_eq!(parse_object("Cube"), Ok(ObjectArg::Shape(Shape::Cube)));
    }
}
