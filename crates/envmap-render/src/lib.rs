//! envmap-render: the wgpu renderer of envmap.
//!
//! Two pipelines draw a frame: `shaders/reflect.wgsl` shades the reflective object, and
//! `shaders/skybox.wgsl` fills every pixel the object leaves free with the environment
//! along that pixel's ray. Both implement, line for line, the maths of
//! [`envmap_core::material`] and [`envmap_core::cpu`], and the tests compare them against
//! that CPU reference. With multisampling, a small object is drawn in a layer of its own
//! and laid over the sky by `shaders/composite.wgsl` ([`renderer`] says why). The
//! environment is a cube texture with a mip chain rendered on the GPU ([`environment`]).
//! Where the device has timestamp queries, [`timing`] measures each pass.
//!
//! [`Renderer`] draws into any `wgpu::TextureView`, so the window, the browser and
//! headless snapshots ([`headless`]) share one code path. Nothing here needs more than
//! WebGL2 offers: no compute, no storage textures, WebGL2 limits.

pub mod blit;
pub mod environment;
pub mod gpu;
pub mod headless;
pub mod model;
pub mod passes;
pub mod prefilter;
pub mod readback;
pub mod renderer;
pub mod shaders;
pub mod timing;
pub mod uniforms;

pub use blit::Blitter;
pub use gpu::Gpu;
pub use headless::Headless;
pub use renderer::{FrameKind, FramePlan, LayerFormat, Picture, Renderer, RendererConfig, Step, Steps};
pub use timing::{PassTime, PassTimer};

/// What can go wrong on the GPU path. Every message is one line.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// A scene's reflection probes cannot be drawn as given.
    #[error("reflection probes: {0}")]
    Probes(String),
    /// No adapter.
    #[error("{}", gpu::NO_ADAPTER)]
    NoAdapter,
    /// The adapter refused the device.
    #[error("cannot open the GPU device: {0}")]
    RequestDevice(String),
    /// A face is larger than textures may be.
    #[error(
        "{label}: cube faces of {size}x{size} exceed this GPU's largest texture, {max}x{max}; use a smaller environment or --backend cpu"
    )]
    EnvironmentTooLarge {
        /// The environment.
        label: String,
        /// Its face size.
        size: u32,
        /// The device's `max_texture_dimension_2d`.
        max: u32,
    },
    /// The output is larger than render targets may be.
    #[error("an image of {width}x{height} exceeds this GPU's largest render target, {max}x{max}")]
    TargetTooLarge {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
        /// The device's `max_texture_dimension_2d`.
        max: u32,
    },
    /// A shader failed to compile.
    #[error("{path}:{line}:{column}: shader error: {message}")]
    Shader {
        /// The WGSL file.
        path: String,
        /// 1-based line, 0 if unknown.
        line: u32,
        /// 1-based column, 0 if unknown.
        column: u32,
        /// The compiler's message.
        message: String,
    },
    /// The device was lost.
    #[error("the GPU device was lost ({0})")]
    DeviceLost(String),
    /// Another GPU error.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Reading the frame back failed.
    #[error("cannot read the frame back: {0}")]
    Readback(String),
    /// A scene or camera parameter is invalid.
    #[error(transparent)]
    Param(#[from] envmap_core::ParamError),
    /// `prepare` was called before an environment was set.
    #[error("no environment has been set")]
    NoEnvironment,
    /// `encode` was called before `prepare`.
    #[error("encode called before prepare")]
    NotPrepared,
    /// The scene needs a part of the environment that was not prepared on the CPU
    /// ([`envmap_core::ibl::PreparedEnvironment::prepare`] with [`environment::cpu_needs`]).
    #[error("the environment was not prepared with {0}, which this scene needs on this GPU")]
    NotPreparedPart(&'static str),
    /// The GPU lacks something the scene needs.
    #[error("{0}")]
    Unsupported(&'static str),
    /// The scene shows the model, but none has been set.
    #[error("the scene shows a glTF model, but none has been loaded")]
    NoModel,
}
