//! The WGSL sources, compiled into the binary, and checked module creation.
//!
//! WGSL has no imports, so each shader lists the WGSL modules it uses ([`Module`]): the
//! twins of envmap-core's maths (colour, cube, tone mapping, GGX, Fresnel, refraction),
//! what every picture's pixels go through last (output), the layered frame's layer, and
//! the named parts of the object's shader (its bindings, IBL, dynamic reflections,
//! transmission). A module names the modules it needs before it ([`Module::needs`]);
//! constants both sides share are written in from Rust ([`Shader::constants`]: the
//! prefilter's sample count). The text compiled is the modules, then the constants, then
//! the shader's own file; error locations map back to the file and line they came from
//! ([`Shader::locate`]).

use crate::RenderError;

/// A WGSL file of functions and declarations (no entry points) that shaders include.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Module {
    /// Path from the repository root, for messages.
    pub path: &'static str,
    /// The WGSL text.
    pub source: &'static str,
    /// The modules it uses, which every shader that includes it lists before it (its
    /// header's "Needs:" line).
    pub needs: &'static [Module],
}

macro_rules! wgsl {
    ($file:literal) => {
        (concat!("shaders/", $file), include_str!(concat!("../../../shaders/", $file)))
    };
}

const fn module(file: (&'static str, &'static str), needs: &'static [Module]) -> Module {
    Module { path: file.0, source: file.1, needs }
}

/// sRGB encoding (`envmap_core::color`).
pub const COLOUR: Module = module(wgsl!("colour.wgsl"), &[]);
/// Cube-map directions (`envmap_core::cube`).
pub const CUBE: Module = module(wgsl!("cube.wgsl"), &[]);
/// Exposure and tone mapping (`envmap_core::tonemap`).
pub const TONEMAP: Module = module(wgsl!("tonemap.wgsl"), &[]);
/// The full-screen triangle.
pub const FULLSCREEN: Module = module(wgsl!("fullscreen.wgsl"), &[]);
/// The steps of GGX importance sampling (`envmap_core::ibl::ggx`).
pub const GGX: Module = module(wgsl!("ggx.wgsl"), &[]);
/// Schlick's Fresnel (`envmap_core::material`).
pub const MATERIAL: Module = module(wgsl!("material.wgsl"), &[]);
/// Snell's law, dielectric Fresnel and the inner hits of the built-in shapes
/// (`envmap_core::refract`).
pub const REFRACT: Module = module(wgsl!("refract.wgsl"), &[]);
/// What every pixel of a picture goes through last: exposure, tone mapping, the target's
/// encoding, or a capture's linear radiance (`TONEMAP`, `ENCODE_SRGB`, `CAPTURE`).
pub const OUTPUT: Module = module(wgsl!("output.wgsl"), &[TONEMAP, COLOUR]);
/// A layered frame's layer as the composite and the layer over the sky read it.
pub const LAYER: Module = module(wgsl!("layer.wgsl"), &[COLOUR]);
/// The object's uniforms, bindings, pipeline constants and environment lookup.
pub const OBJECT: Module = module(wgsl!("object.wgsl"), &[CUBE]);
/// The split-sum Fresnel and the SH irradiance (`envmap_core::ibl`).
pub const IBL: Module = module(wgsl!("ibl.wgsl"), &[MATERIAL]);
/// Exact reflections of the scene's other objects (`envmap_core::interreflect`).
pub const INTERREFLECT: Module = module(wgsl!("interreflect.wgsl"), &[CUBE, MATERIAL, OBJECT, IBL]);
/// Depth-corrected lookups in a dynamic cube (`envmap_core::probe::depth_corrected`).
pub const DYNAMIC: Module = module(wgsl!("dynamic.wgsl"), &[CUBE, OBJECT]);
/// Light through the object (`envmap_core::refract::trace`).
pub const TRANSMISSION: Module = module(wgsl!("transmission.wgsl"), &[CUBE, REFRACT, OBJECT]);

/// Reflection probes blended per pixel (`envmap_core::probes`).
pub const PROBES: Module = module(wgsl!("probes.wgsl"), &[CUBE, OBJECT, DYNAMIC]);

/// Every module.
pub const MODULES: [Module; 15] = [
    COLOUR,
    CUBE,
    TONEMAP,
    FULLSCREEN,
    GGX,
    MATERIAL,
    REFRACT,
    OUTPUT,
    LAYER,
    OBJECT,
    IBL,
    INTERREFLECT,
    DYNAMIC,
    TRANSMISSION,
    PROBES,
];

/// Where the constants written from Rust appear in locations.
pub const CONSTANTS_PATH: &str = "<constants from envmap-render>";

/// One shader of `shaders/`: its file, the modules it uses, and the constants it takes.
#[derive(Clone, Copy, Debug)]
pub struct Shader {
    /// Path from the repository root, for messages.
    pub path: &'static str,
    /// The WGSL text of the file itself.
    pub source: &'static str,
    /// The modules compiled before it, in order.
    pub modules: &'static [Module],
    /// `const NAME: u32` values written before it, from their Rust originals.
    pub constants: &'static [(&'static str, u32)],
}

impl Shader {
    const fn new(file: (&'static str, &'static str), modules: &'static [Module]) -> Self {
        Shader { path: file.0, source: file.1, modules, constants: &[] }
    }

    /// The WGSL declaring [`Shader::constants`].
    pub fn constants_source(&self) -> String {
        self.constants.iter().map(|(name, v)| format!("const {name}: u32 = {v}u;\n")).collect()
    }

    /// The pieces compiled, in order: `(path, text)`, each text ending in a newline.
    fn segments(&self) -> Vec<(&'static str, String)> {
        let with_newline = |s: &str| if s.ends_with('\n') { s.to_string() } else { format!("{s}\n") };
        let mut v: Vec<(&'static str, String)> =
            self.modules.iter().map(|m| (m.path, with_newline(m.source))).collect();
        if !self.constants.is_empty() {
            v.push((CONSTANTS_PATH, self.constants_source()));
        }
        v.push((self.path, with_newline(self.source)));
        v
    }

    /// The text compiled: the modules, the constants, then this file.
    pub fn full_source(&self) -> String {
        self.segments().into_iter().map(|(_, text)| text).collect()
    }

    /// Map a 1-based line of [`Shader::full_source`] to `(file, line)`.
    pub fn locate(&self, line: u32) -> (&'static str, u32) {
        if line == 0 {
            return (self.path, 0);
        }
        let mut first = 1;
        for (path, text) in self.segments() {
            let n = text.lines().count() as u32;
            if line < first + n {
                return (path, line.saturating_sub(first) + 1);
            }
            first += n;
        }
        (self.path, line)
    }
}

/// The skybox: a full-screen triangle at the far plane; and the layer laid over it in a
/// caller's pass.
pub const SKYBOX: Shader = Shader::new(wgsl!("skybox.wgsl"), &[CUBE, TONEMAP, COLOUR, OUTPUT, LAYER]);
/// The reflective object: Phong, Schlick, the mirror term, and the named parts: the rough
/// paths, dynamic reflections, refraction and reflection probes.
pub const REFLECT: Shader = Shader::new(
    wgsl!("reflect.wgsl"),
    &[
        CUBE,
        TONEMAP,
        COLOUR,
        OUTPUT,
        MATERIAL,
        REFRACT,
        OBJECT,
        IBL,
        INTERREFLECT,
        DYNAMIC,
        TRANSMISSION,
        PROBES,
    ],
);
/// Cube-map mip generation by render passes.
pub const MIPMAP: Shader = Shader::new(wgsl!("mipmap.wgsl"), &[CUBE, FULLSCREEN]);
/// GGX prefiltering by render passes.
pub const PREFILTER: Shader = Shader {
    constants: &[("PREFILTER_SAMPLES", envmap_core::ibl::PREFILTER_SAMPLES)],
    ..Shader::new(wgsl!("prefilter.wgsl"), &[CUBE, FULLSCREEN, GGX])
};
/// Copying a rendered frame into another render pass.
pub const BLIT: Shader = Shader::new(wgsl!("blit.wgsl"), &[COLOUR, FULLSCREEN]);

/// Laying the object's multisampled layer over the sky.
pub const COMPOSITE: Shader = Shader::new(wgsl!("composite.wgsl"), &[COLOUR, FULLSCREEN, LAYER]);

/// Every shader the renderer compiles.
pub const ALL: [Shader; 6] = [SKYBOX, REFLECT, MIPMAP, PREFILTER, BLIT, COMPOSITE];

/// Create a shader module, turning a compile error into [`RenderError::Shader`] with its
/// WGSL location. (On the web, errors go to the device's uncaptured-error handler.)
pub fn create_module(device: &wgpu::Device, shader: Shader) -> Result<wgpu::ShaderModule, RenderError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(shader.path),
        source: wgpu::ShaderSource::Wgsl(shader.full_source().into()),
    });
    #[cfg(not(target_arch = "wasm32"))]
    {
        let info = pollster::block_on(module.get_compilation_info());
        let scoped = pollster::block_on(scope.pop());
        if let Some(m) = info.messages.iter().find(|m| m.message_type == wgpu::CompilationMessageType::Error)
        {
            let (line, column) = m.location.map_or((0, 0), |l| (l.line_number, l.line_position));
            let (path, line) = shader.locate(line);
            return Err(RenderError::Shader {
                path: path.to_string(),
                line,
                column,
                message: first_line(&m.message),
            });
        }
        if let Some(e) = scoped {
            return Err(RenderError::Shader {
                path: shader.path.to_string(),
                line: 0,
                column: 0,
                message: first_line(&e.to_string()),
            });
        }
    }
    #[cfg(target_arch = "wasm32")]
    drop(scope);
    Ok(module)
}

#[cfg(not(target_arch = "wasm32"))]
fn first_line(s: &str) -> String {
    s.lines().map(str::trim).find(|l| !l.is_empty()).unwrap_or("unknown error").to_string()
}
