//! envmap-core: the GPU-free heart of envmap.
//!
//! Environment mapping shades a shiny object with a picture of its surroundings, a
//! *cube map*, captured once and looked up by direction. This crate holds everything that
//! does not need a GPU:
//!
//! - [`cube`]: the maths. Direction ↔ (face, u, v) by the Vulkan/WebGPU face table, the
//!   world ↔ cube-space mirror.
//! - [`material`]: F0 and the material presets, a material's transmission, Phong shading
//!   and the blend `L_o = F·L_m + (1 − F)·L_d`; [`refract`]: the paths light takes through
//!   a clear object.
//! - [`camera`]: the orbit camera and per-pixel rays.
//! - [`params`], [`optics`]: the leaves everything else stands on: the one parameter error,
//!   and reflection, Snell's law and the Fresnel terms.
//! - [`geometry`]: the built-in shapes (sphere, cube, plane), as an analytic shape for the
//!   CPU and a triangle mesh for the GPU, from one definition, and where they stand.
//! - [`scene`]: the reflective object, the other objects, the light and the probe;
//!   [`choices`]: what a user chose of one; [`scene_file`]: scenes written down.
//! - [`cubemap`], [`mips`], [`load`], [`builtin`]: cube maps in memory (pure texels),
//!   their mip chains, loaded from files (six faces, crosses, strips, panoramas, KTX2) or
//!   generated.
//! - [`model`]: glTF 2.0 models as the reflective object, loaded defensively.
//! - [`ibl`]: the prepared environment both renderers take
//!   ([`ibl::PreparedEnvironment`]), glossy reflections from a GGX-prefiltered chain, the
//!   split-sum Fresnel, and diffuse irradiance from spherical harmonics; [`tonemap`]: exposure and tone
//!   mapping.
//! - [`cpu`]: the multi-threaded CPU reference renderer, the oracle for the GPU tests;
//!   [`inspect`]: what the method computes along one pixel's ray, for the viewer's readout.
//! - [`probe`]: local probes, box-projected (parallax-corrected) lookups of a cube map
//!   captured inside a room; [`probes`]: several probes of a scene, blended per pixel;
//!   [`trace`]: the ray-traced ground truth they approximate;
//!   `flip` (feature `flip`): the ꟻLIP error between two pictures.
//! - [`ktx`], [`bake`]: KTX2 cube maps out, and the maps engines load for image-based
//!   lighting.
//! - [`output`]: writing PNGs atomically, never over a user's file.
//!
//! Conventions: a right-handed world with +Y up; the default camera looks down −Z;
//! colours are linear RGB unless a name says sRGB.

pub mod bake;
pub mod builtin;
pub mod bvh;
pub mod camera;
pub mod choices;
pub mod color;
pub mod cpu;
pub mod cube;
pub mod cubemap;
pub mod flip;
pub mod footprint;
pub mod geometry;
pub mod ibl;
pub mod inspect;
pub mod interreflect;
pub mod ktx;
pub mod load;
pub mod material;
pub mod mips;
pub mod model;
pub mod optics;
#[cfg(not(target_arch = "wasm32"))]
pub mod output;
pub mod params;
pub mod probe;
pub mod probes;
pub mod refract;
pub mod scene;
pub mod scene_file;
pub mod tonemap;
pub mod trace;

pub use camera::OrbitCamera;
pub use choices::{ProbeChoices, RefractionChoices, SceneChoices};
pub use cube::{Convention, Face};
pub use cubemap::CubeMap;
pub use geometry::{Builtin, Mesh, SceneObject, Shape, Transform};
pub use ibl::{Needs, PreparedEnvironment};
pub use load::{EnvError, Layout, LoadOptions, LoadedEnv, load_environment};
pub use material::{DirectionalLight, F0, F0Preset, Material, MaterialPreset, Transmission};
pub use params::ParamError;
pub use probe::LocalProbe;
pub use probes::{Parallax, ReflectionProbe};
pub use scene::{DynamicMethod, DynamicReflections, Prop, Scene};
