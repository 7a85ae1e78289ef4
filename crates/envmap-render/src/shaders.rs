//! The WGSL sources, compiled into the binary, and checked module creation.

use crate::RenderError;

/// One WGSL file of `shaders/`.
#[derive(Clone, Copy, Debug)]
pub struct Shader {
    /// Path from the repository root, for messages.
    pub path: &'static str,
    /// The WGSL text.
    pub source: &'static str,
}

/// The skybox: a full-screen triangle at the far plane.
pub const SKYBOX: Shader =
    Shader { path: "shaders/skybox.wgsl", source: include_str!("../../../shaders/skybox.wgsl") };
/// The reflective object: Phong, Schlick and the mirror term.
pub const REFLECT: Shader =
    Shader { path: "shaders/reflect.wgsl", source: include_str!("../../../shaders/reflect.wgsl") };
/// Cube-map mip generation by render passes.
pub const MIPMAP: Shader =
    Shader { path: "shaders/mipmap.wgsl", source: include_str!("../../../shaders/mipmap.wgsl") };

/// Copying a rendered frame into another render pass.
pub const BLIT: Shader =
    Shader { path: "shaders/blit.wgsl", source: include_str!("../../../shaders/blit.wgsl") };

/// Every shader the renderer uses.
pub const ALL: [Shader; 4] = [SKYBOX, REFLECT, MIPMAP, BLIT];

/// Create a shader module, turning a compile error into [`RenderError::Shader`] with its
/// WGSL location. (On the web, errors go to the device's uncaptured-error handler.)
pub fn create_module(device: &wgpu::Device, shader: Shader) -> Result<wgpu::ShaderModule, RenderError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(shader.path),
        source: wgpu::ShaderSource::Wgsl(shader.source.into()),
    });
    #[cfg(not(target_arch = "wasm32"))]
    {
        let info = pollster::block_on(module.get_compilation_info());
        let scoped = pollster::block_on(scope.pop());
        if let Some(m) = info.messages.iter().find(|m| m.message_type == wgpu::CompilationMessageType::Error)
        {
            let (line, column) = m.location.map_or((0, 0), |l| (l.line_number, l.line_position));
            return Err(RenderError::Shader {
                path: shader.path.to_string(),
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
