//! Loading environments: six-face folders, single-image layouts, panoramas, built-ins.
//!
//! What `--env` accepts:
//!
//! - `builtin:sky` or `builtin:debug` ([`crate::builtin`]), generated in code;
//! - a **folder** of six faces named `posx negx posy negy posz negz`, or
//!   `px nx py ny pz nz`, or `right left top bottom front back` (front is +Z, see
//!   [`crate::cube`]), each `.png`, `.jpg`/`.jpeg`, `.hdr` or `.exr`;
//! - one **image** whose aspect ratio picks its [`Layout`]: a horizontal cross (4:3), a
//!   vertical cross (3:4), a strip (6:1 or 1:6, faces in layer order), or an
//!   equirectangular panorama (2:1).
//!
//! 8-bit images are sRGB and stay as their codes (see [`crate::cubemap`]); `.hdr` and
//! `.exr` are linear floats. Every decode goes through the image crate's [`Limits`], so a
//! crafted header cannot make it allocate without bound.

//! The rooms: `error` (what can go wrong, naming the file), `decode` (images under
//! the image crate's limits), `faces` (six-face folders and six files in memory),
//! `layout` (crosses and strips, in and out), `equirect` (panoramas).

mod decode;
mod equirect;
mod error;
mod faces;
mod layout;

pub use decode::{Decoded, decode_image, decode_image_bytes};
pub use equirect::{equirect_to_cube, equirect_uv};
pub use error::EnvError;
pub use faces::{find_faces, load_face_folder, load_files};
pub use layout::{Layout, load_single_image};

use crate::builtin;
use crate::color::{linear_to_srgb8, srgb8_lut};
use crate::cube::Face;
use crate::cubemap::CubeMap;
use faces::assemble;
use glam::{Vec2, Vec3};
use image::{DynamicImage, ImageError, ImageReader, Limits};
use layout::cube_from_image;
use std::path::{Path, PathBuf};

/// Knobs for loading.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Face size of a converted panorama or a built-in; `None` picks the default
    /// (panorama width / 4; 512 for `builtin:sky`, 256 for `builtin:debug`).
    pub face_size: Option<u32>,
    /// Force a layout for a single image instead of detecting it from the aspect ratio.
    pub layout: Option<Layout>,
    /// Largest accepted image width or height, and largest face size.
    pub max_dimension: u32,
    /// Largest number of bytes a decoder may allocate for one image.
    pub max_alloc: u64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions { face_size: None, layout: None, max_dimension: 16384, max_alloc: 1 << 30 }
    }
}

/// Load what an `--env` argument names: `builtin:NAME`, a folder of faces, or an image.
pub fn load_environment(spec: &str, opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        let check = |default: u32| -> Result<u32, EnvError> {
            let size = opts.face_size.unwrap_or(default);
            check_face_size(spec, size, opts, false)?;
            Ok(size)
        };
        return match name {
            "sky" => Ok(builtin::sky(check(512)?)),
            "debug" => Ok(builtin::debug(check(256)?)),
            other => Err(EnvError::UnknownBuiltin(other.to_string())),
        };
    }
    load_path(Path::new(spec), opts)
}

/// Load a folder of six faces or a single image.
pub fn load_path(path: &Path, opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => load_face_folder(path, opts),
        Ok(_) => load_single_image(path, opts),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(EnvError::NotFound(path.to_path_buf())),
        Err(source) => Err(EnvError::Io { path: path.to_path_buf(), source }),
    }
}

fn check_face_size(what: &str, size: u32, opts: &LoadOptions, hdr: bool) -> Result<(), EnvError> {
    // Six faces of RGBA: 4 bytes a texel for LDR, 16 for HDR.
    let bytes_per_texel: u64 = if hdr { 16 } else { 4 };
    let by_alloc = ((opts.max_alloc / (6 * bytes_per_texel)) as f64).sqrt() as u32;
    let max = opts.max_dimension.min(by_alloc);
    if size == 0 || size > max {
        return Err(EnvError::BadFaceSize { what: what.to_string(), size, max });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_names() {
        let opts = LoadOptions { face_size: Some(8), ..LoadOptions::default() };
        assert_eq!(load_environment("builtin:sky", &opts).unwrap().size(), 8);
        assert_eq!(load_environment("builtin:debug", &opts).unwrap().size(), 8);
        let e = load_environment("builtin:moon", &opts).unwrap_err();
        assert!(e.to_string().contains("builtin:sky"));
        let big = LoadOptions { face_size: Some(100_000), ..LoadOptions::default() };
        assert!(matches!(load_environment("builtin:sky", &big), Err(EnvError::BadFaceSize { .. })));
        let e = load_environment("/definitely/not/here.png", &opts).unwrap_err();
        assert_eq!(e.to_string(), "/definitely/not/here.png: no such file or folder");
    }
}
