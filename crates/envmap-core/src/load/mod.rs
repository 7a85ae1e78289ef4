//! Loading environments: six-face folders, single-image layouts, panoramas, built-ins.
//!
//! What `--env` accepts:
//!
//! - `builtin:sky`, `builtin:debug` or `builtin:room` ([`crate::builtin`]), generated in code;
//! - a **folder** of six faces named `posx negx posy negy posz negz`, or
//!   `px nx py ny pz nz`, or `right left top bottom front back` (front is +Z, see
//!   [`crate::cube`]), each `.png`, `.jpg`/`.jpeg`, `.hdr` or `.exr`;
//! - one **image** whose aspect ratio picks its [`Layout`]: a horizontal cross (4:3), a
//!   vertical cross (3:4), a strip (6:1 or 1:6, faces in layer order), or an
//!   equirectangular panorama (2:1);
//! - a **KTX2** cube map (`.ktx2`, [`crate::ktx`]): level 0, or the stored level
//!   `--face-size` names.
//!
//! 8-bit images are sRGB and stay as their codes (see [`crate::cubemap`]); `.hdr` and
//! `.exr` are linear floats, with values out of range replaced (and counted in a note):
//! NaN, infinite and negative values by 0, values over the largest half float by it.
//!
//! **Memory.** Headers are read first; sizes, layout and the memory budget
//! ([`LoadOptions::memory_budget`]) are checked before any pixel is decoded, and the
//! image crate's [`Limits`] hold each decoder to the same budget, so a crafted header
//! cannot make a loader allocate without bound. `--face-size` reduces faces and crosses
//! while they decode. A [`Cancel`] flag stops a load at its next checkpoint.

//! The rooms: `error` (what can go wrong, naming the file), `budget` (the memory
//! budget, sizes, cancelling), `decode` (headers, then pixels), `faces` (six-face
//! folders and six files in memory), `resample` (one face, copied or area-averaged),
//! `layout` (crosses and strips, in and out), `equirect` (panoramas).

mod budget;
mod decode;
mod equirect;
mod error;
mod faces;
pub mod ktx2;
mod layout;
mod resample;

pub use budget::{Cancel, DEFAULT_MEMORY_BUDGET, format_bytes, parse_bytes};
pub use decode::{
    Decoded, Header, MAX_TEXEL, decode_image, decode_image_bytes, in_decoder, open_regular, panic_message,
    read_header, read_header_bytes, sanitized,
};
pub use equirect::{equirect_dir, equirect_to_cube, equirect_uv};
pub use error::EnvError;
pub use faces::{find_faces, load_face_folder, load_files};
pub use layout::{Layout, load_single_image};

pub(crate) use budget::over_budget_error;
use budget::{checkpoint, over_budget};
pub(crate) use decode::guarded;

use crate::builtin;
use crate::color::{linear_to_srgb8, srgb8_lut};
use crate::cube::Face;
use crate::cubemap::CubeMap;
use glam::{Vec2, Vec3};
use image::{DynamicImage, ImageError, ImageReader, Limits};
use layout::cube_from_header;
use std::path::{Path, PathBuf};

/// Knobs for loading.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Face size of a converted panorama or a built-in; `None` picks the default
    /// (panorama width / 4; 512 for `builtin:sky` and `builtin:room`, 256 for `builtin:debug`).
    pub face_size: Option<u32>,
    /// Force a layout for a single image instead of detecting it from the aspect ratio.
    pub layout: Option<Layout>,
    /// Largest accepted image width or height, and largest face size.
    pub max_dimension: u32,
    /// Most bytes of decoded data a load may hold at once: the cube's texels plus the
    /// images being decoded ([`DEFAULT_MEMORY_BUDGET`] unless set).
    pub memory_budget: u64,
    /// Raised by a newer request to stop this load at its next checkpoint.
    pub cancel: Option<Cancel>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            face_size: None,
            layout: None,
            max_dimension: 16384,
            memory_budget: DEFAULT_MEMORY_BUDGET,
            cancel: None,
        }
    }
}

/// A loaded environment and what loading changed on the way, one line each (faces
/// resampled, non-finite texels replaced), for the log.
#[derive(Clone, Debug)]
pub struct LoadedEnv {
    /// The cube map.
    pub cube: CubeMap,
    /// Notes for the user.
    pub notes: Vec<String>,
}

/// Load what an `--env` argument names (see [`load`]), without the notes.
pub fn load_environment(spec: &str, opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    load(spec, opts).map(|l| l.cube)
}

/// Load what an `--env` argument names: `builtin:NAME`, a folder of faces, or an image.
pub fn load(spec: &str, opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    if let Some(name) = spec.strip_prefix("builtin:") {
        let check = |default: u32| -> Result<u32, EnvError> {
            let size = opts.face_size.unwrap_or(default);
            check_face_size(spec, size, opts)?;
            // Built-ins are generated in floats before they are stored.
            faces::Plan::new(Path::new(spec), size, true, 0, opts)?;
            Ok(size)
        };
        let cube = match name {
            "sky" => builtin::sky(check(512)?),
            "debug" => builtin::debug(check(256)?),
            "room" => builtin::room(check(512)?),
            other => return Err(EnvError::UnknownBuiltin(other.to_string())),
        };
        return Ok(LoadedEnv { cube, notes: Vec::new() });
    }
    load_path(Path::new(spec), opts)
}

/// Load a folder of six faces or a single image.
pub fn load_path(path: &Path, opts: &LoadOptions) -> Result<LoadedEnv, EnvError> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => load_face_folder(path, opts),
        #[cfg(not(target_arch = "wasm32"))]
        Ok(_) if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("ktx2")) => {
            crate::load::ktx2::load_file(path, opts)
        }
        Ok(_) => load_single_image(path, opts),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(EnvError::NotFound(path.to_path_buf())),
        Err(source) => Err(EnvError::Io { path: path.to_path_buf(), source }),
    }
}

/// A face size in range; whether the cube fits the budget is [`faces::Plan`]'s to say.
fn check_face_size(what: &str, size: u32, opts: &LoadOptions) -> Result<(), EnvError> {
    if size == 0 || size > opts.max_dimension {
        return Err(EnvError::BadFaceSize { what: what.to_string(), size, max: opts.max_dimension });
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
        let tight = LoadOptions { face_size: Some(4096), memory_budget: 64 << 20, ..LoadOptions::default() };
        let e = load_environment("builtin:sky", &tight).unwrap_err().to_string();
        assert!(e.contains("over the memory budget of 64 MiB") && e.contains("--face-size 512"), "{e}");
        let e = load_environment("/definitely/not/here.png", &opts).unwrap_err();
        assert_eq!(e.to_string(), "/definitely/not/here.png: no such file or folder");
    }
}
