//! The WGSL sources, compiled into the binary, and checked module creation.
//!
//! WGSL has no includes, so `shaders/common.wgsl` (functions shared with envmap-core's
//! maths) is prepended to the shaders that use it; error locations are mapped back to
//! the file and line they came from.

use crate::RenderError;
use std::borrow::Cow;

/// One WGSL file of `shaders/`.
#[derive(Clone, Copy, Debug)]
pub struct Shader {
    /// Path from the repository root, for messages.
    pub path: &'static str,
    /// The WGSL text of the file itself.
    pub source: &'static str,
    /// Whether [`COMMON`] is prepended.
    pub uses_common: bool,
}

impl Shader {
    /// The text compiled: [`COMMON`] (if used) followed by this file.
    pub fn full_source(&self) -> Cow<'static, str> {
        if self.uses_common {
            Cow::Owned(format!("{}\n{}", COMMON.source, self.source))
        } else {
            Cow::Borrowed(self.source)
        }
    }

    /// Map a 1-based line of [`Shader::full_source`] to `(file, line)`.
    pub fn locate(&self, line: u32) -> (&'static str, u32) {
        let common_lines = COMMON.source.lines().count() as u32 + 1;
        if self.uses_common && line > 0 {
            if line <= common_lines { (COMMON.path, line) } else { (self.path, line - common_lines) }
        } else {
            (self.path, line)
        }
    }
}

/// Functions shared by the shaders (prepended, never compiled alone).
pub const COMMON: Shader = Shader {
    path: "shaders/common.wgsl",
    source: include_str!("../../../shaders/common.wgsl"),
    uses_common: false,
};
/// The skybox: a full-screen triangle at the far plane.
pub const SKYBOX: Shader = Shader {
    path: "shaders/skybox.wgsl",
    source: include_str!("../../../shaders/skybox.wgsl"),
    uses_common: true,
};
/// The reflective object: Phong, Schlick, the mirror term, and the rough paths.
pub const REFLECT: Shader = Shader {
    path: "shaders/reflect.wgsl",
    source: include_str!("../../../shaders/reflect.wgsl"),
    uses_common: true,
};
/// Cube-map mip generation by render passes.
pub const MIPMAP: Shader = Shader {
    path: "shaders/mipmap.wgsl",
    source: include_str!("../../../shaders/mipmap.wgsl"),
    uses_common: true,
};
/// GGX prefiltering by render passes.
pub const PREFILTER: Shader = Shader {
    path: "shaders/prefilter.wgsl",
    source: include_str!("../../../shaders/prefilter.wgsl"),
    uses_common: true,
};
/// Copying a rendered frame into another render pass.
pub const BLIT: Shader = Shader {
    path: "shaders/blit.wgsl",
    source: include_str!("../../../shaders/blit.wgsl"),
    uses_common: false,
};

/// Every shader the renderer compiles.
pub const ALL: [Shader; 5] = [SKYBOX, REFLECT, MIPMAP, PREFILTER, BLIT];

/// Create a shader module, turning a compile error into [`RenderError::Shader`] with its
/// WGSL location. (On the web, errors go to the device's uncaptured-error handler.)
pub fn create_module(device: &wgpu::Device, shader: Shader) -> Result<wgpu::ShaderModule, RenderError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(shader.path),
        source: wgpu::ShaderSource::Wgsl(shader.full_source()),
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
