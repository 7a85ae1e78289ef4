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

use crate::builtin;
use crate::color::{linear_to_srgb8, srgb8_lut};
use crate::cube::Face;
use crate::cubemap::CubeMap;
use glam::{Vec2, Vec3};
use image::{DynamicImage, ImageError, ImageReader, Limits};
use std::path::{Path, PathBuf};

/// Why an environment could not be loaded. Every variant names the file or folder.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// Reading failed at the OS level.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The decoder rejected the file.
    #[error("{path}: cannot decode image: {message}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
    /// The image is larger than the configured limits.
    #[error("{path}: image too large: {message}")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What limit it exceeds.
        message: String,
    },
    /// No file in the folder is named like a cube face.
    #[error(
        "{dir}: no cube faces found: expected six files named posx/negx/posy/negy/posz/negz, \
         px/nx/py/ny/pz/nz or right/left/top/bottom/front/back, as png, jpg, hdr or exr"
    )]
    NoFaces {
        /// The folder.
        dir: PathBuf,
    },
    /// One face of a six-face folder is missing.
    #[error("{dir}: missing cube face {face} (expected a file named {expected}.png, .jpg, .hdr or .exr)")]
    MissingFace {
        /// The folder.
        dir: PathBuf,
        /// Which face.
        face: Face,
        /// Its expected stem, such as `posy`.
        expected: &'static str,
    },
    /// Two files claim the same face.
    #[error("{dir}: more than one file for cube face {face}: {files}")]
    AmbiguousFace {
        /// The folder.
        dir: PathBuf,
        /// Which face.
        face: Face,
        /// The competing names.
        files: String,
    },
    /// A face image is not square.
    #[error("{path}: cube face is not square: {width}x{height}")]
    NotSquare {
        /// The file.
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// Faces of one cube map differ in size.
    #[error(
        "{path}: cube faces differ in size: {path} is {size}x{size} but {other} is {other_size}x{other_size}"
    )]
    FaceSizeMismatch {
        /// The face that differs.
        path: PathBuf,
        /// Its size.
        size: u32,
        /// The first face read.
        other: PathBuf,
        /// The first face's size.
        other_size: u32,
    },
    /// A single image whose aspect ratio fits no layout.
    #[error(
        "{path}: a {width}x{height} image fits no cube-map layout; accepted: horizontal cross 4:3, \
         vertical cross 3:4, horizontal strip 6:1, vertical strip 1:6, equirectangular panorama 2:1"
    )]
    BadAspect {
        /// The file.
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// An image does not match the layout that was asked for.
    #[error("{path}: a {width}x{height} image is not a {layout} (which needs {needs})")]
    LayoutMismatch {
        /// The file.
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// The layout asked for.
        layout: Layout,
        /// The aspect ratio it needs.
        needs: &'static str,
    },
    /// The requested face size is out of range.
    #[error("{what}: face size {size} is out of range (1 to {max})")]
    BadFaceSize {
        /// The environment.
        what: String,
        /// The size asked for.
        size: u32,
        /// The largest allowed.
        max: u32,
    },
    /// No file was given.
    #[error("no files: choose one image (a cross, a strip or a 2:1 panorama) or six faces named posx…negz")]
    NoFiles,
    /// `builtin:NAME` with an unknown name.
    #[error("unknown built-in environment {0:?}; available: builtin:sky, builtin:debug")]
    UnknownBuiltin(String),
    /// The path names neither a file nor a folder.
    #[error("{0}: no such file or folder")]
    NotFound(PathBuf),
}

/// How a single image holds the six faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Layout {
    /// 4 × 3 faces: `+Y` above `+Z`; the middle row `−X +Z +X −Z`; `−Y` below `+Z`.
    HorizontalCross,
    /// 3 × 4 faces: as the horizontal cross, with `−Z` under `−Y`, turned 180°.
    VerticalCross,
    /// 6 × 1 faces in layer order `+X −X +Y −Y +Z −Z`.
    HorizontalStrip,
    /// 1 × 6 faces in layer order, top to bottom.
    VerticalStrip,
    /// A 2:1 latitude-longitude panorama; its centre column faces world −Z.
    Equirect,
}

impl Layout {
    /// All layouts.
    pub const ALL: [Layout; 5] = [
        Layout::HorizontalCross,
        Layout::VerticalCross,
        Layout::HorizontalStrip,
        Layout::VerticalStrip,
        Layout::Equirect,
    ];

    /// The layout whose aspect ratio `width:height` matches exactly.
    pub fn detect(width: u32, height: u32) -> Option<Layout> {
        Layout::ALL.into_iter().find(|l| l.face_size(width, height).is_some())
    }

    /// The face size a `width × height` image of this layout has, if it fits. For a
    /// panorama this is the default face size of the converted cube, `width / 4`.
    pub fn face_size(self, width: u32, height: u32) -> Option<u32> {
        let (w, h) = (width as u64, height as u64);
        if w == 0 || h == 0 {
            return None;
        }
        let (gw, gh) = self.grid();
        let fits = w * gh == h * gw && w % gw == 0;
        match self {
            Layout::Equirect if fits => Some((width / 4).max(1)),
            Layout::Equirect => None,
            _ if fits => Some(width / gw as u32),
            _ => None,
        }
    }

    /// Width and height in faces (2 × 1 for a panorama, its aspect ratio).
    fn grid(self) -> (u64, u64) {
        match self {
            Layout::HorizontalCross => (4, 3),
            Layout::VerticalCross => (3, 4),
            Layout::HorizontalStrip => (6, 1),
            Layout::VerticalStrip => (1, 6),
            Layout::Equirect => (2, 1),
        }
    }

    fn aspect(self) -> &'static str {
        match self {
            Layout::HorizontalCross => "4:3",
            Layout::VerticalCross => "3:4",
            Layout::HorizontalStrip => "6:1",
            Layout::VerticalStrip => "1:6",
            Layout::Equirect => "2:1",
        }
    }

    /// Where each face sits, in face units, and whether it is turned 180°. `None` for a
    /// panorama.
    pub fn cells(self) -> Option<[(u32, u32, bool); 6]> {
        // Indexed by layer: +X, −X, +Y, −Y, +Z, −Z.
        match self {
            Layout::HorizontalCross => Some([
                (2, 1, false),
                (0, 1, false),
                (1, 0, false),
                (1, 2, false),
                (1, 1, false),
                (3, 1, false),
            ]),
            Layout::VerticalCross => Some([
                (2, 1, false),
                (0, 1, false),
                (1, 0, false),
                (1, 2, false),
                (1, 1, false),
                (1, 3, true),
            ]),
            Layout::HorizontalStrip => Some(std::array::from_fn(|i| (i as u32, 0, false))),
            Layout::VerticalStrip => Some(std::array::from_fn(|i| (0, i as u32, false))),
            Layout::Equirect => None,
        }
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Layout::HorizontalCross => "horizontal cross",
            Layout::VerticalCross => "vertical cross",
            Layout::HorizontalStrip => "horizontal strip",
            Layout::VerticalStrip => "vertical strip",
            Layout::Equirect => "equirectangular panorama",
        })
    }
}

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

/// A decoded image: 8-bit sRGB, or linear float.
#[derive(Debug, Clone)]
pub enum Decoded {
    /// 8-bit sRGB RGBA.
    Ldr(image::RgbaImage),
    /// Linear RGBA.
    Hdr(image::Rgba32FImage),
}

impl Decoded {
    /// `(width, height)`.
    pub fn dimensions(&self) -> (u32, u32) {
        match self {
            Decoded::Ldr(i) => i.dimensions(),
            Decoded::Hdr(i) => i.dimensions(),
        }
    }

    /// Linear RGB at `(x, y)`.
    #[inline]
    fn linear(&self, x: u32, y: u32) -> Vec3 {
        match self {
            Decoded::Ldr(i) => {
                let p = i.get_pixel(x, y).0;
                let lut = srgb8_lut();
                Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize])
            }
            Decoded::Hdr(i) => {
                let p = i.get_pixel(x, y).0;
                Vec3::new(p[0], p[1], p[2])
            }
        }
    }
}

/// Decode one image file under the limits in `opts`.
pub fn decode_image(path: &Path, opts: &LoadOptions) -> Result<Decoded, EnvError> {
    let io = |source| EnvError::Io { path: path.to_path_buf(), source };
    let reader = ImageReader::open(path).map_err(io)?;
    decode_reader(reader, path, opts)
}

/// Decode an image held in memory (a dropped or picked file in the browser); `name`
/// stands for its path in messages and picks nothing else: the format is sniffed.
pub fn decode_image_bytes(name: &str, bytes: &[u8], opts: &LoadOptions) -> Result<Decoded, EnvError> {
    decode_reader(ImageReader::new(std::io::Cursor::new(bytes)), Path::new(name), opts)
}

fn decode_reader<R: std::io::BufRead + std::io::Seek>(
    reader: ImageReader<R>,
    path: &Path,
    opts: &LoadOptions,
) -> Result<Decoded, EnvError> {
    let io = |source| EnvError::Io { path: path.to_path_buf(), source };
    let mut reader = reader.with_guessed_format().map_err(io)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(opts.max_dimension);
    limits.max_image_height = Some(opts.max_dimension);
    limits.max_alloc = Some(opts.max_alloc);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| match e {
        ImageError::Limits(l) => EnvError::TooLarge {
            path: path.to_path_buf(),
            message: format!(
                "{} (limits: {}x{} pixels, {} MiB)",
                one_line(&l.to_string()),
                opts.max_dimension,
                opts.max_dimension,
                opts.max_alloc >> 20
            ),
        },
        ImageError::IoError(source) => io(source),
        other => EnvError::Decode { path: path.to_path_buf(), message: one_line(&other.to_string()) },
    })?;
    Ok(match img {
        DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_) => Decoded::Hdr(img.into_rgba32f()),
        other => Decoded::Ldr(other.into_rgba8()),
    })
}

/// Decoder messages can span lines; ours are one line each.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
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

/// The accepted face names, in layer order, for each naming scheme.
const SCHEMES: [[&str; 6]; 3] = [
    ["posx", "negx", "posy", "negy", "posz", "negz"],
    ["px", "nx", "py", "ny", "pz", "nz"],
    ["right", "left", "top", "bottom", "front", "back"],
];
const EXTENSIONS: [&str; 5] = ["png", "jpg", "jpeg", "hdr", "exr"];

/// Find the six face files of a folder: the naming scheme with the most matches wins.
pub fn find_faces(dir: &Path) -> Result<[PathBuf; 6], EnvError> {
    let io = |source| EnvError::Io { path: dir.to_path_buf(), source };
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        names.push(entry.map_err(io)?.path());
    }
    select_faces(dir, names)
}

/// Pick the six faces among `candidates` by their names (`dir` names the set in errors).
fn select_faces(dir: &Path, candidates: Vec<PathBuf>) -> Result<[PathBuf; 6], EnvError> {
    let mut found: [[Vec<PathBuf>; 6]; 3] = Default::default();
    for path in candidates {
        let (Some(stem), Some(ext)) = (path.file_stem(), path.extension()) else {
            continue;
        };
        let (stem, ext) =
            (stem.to_string_lossy().to_ascii_lowercase(), ext.to_string_lossy().to_ascii_lowercase());
        if !EXTENSIONS.contains(&ext.as_str()) {
            continue;
        }
        for (scheme, names) in SCHEMES.iter().enumerate() {
            if let Some(layer) = names.iter().position(|n| *n == stem) {
                found[scheme][layer].push(path.clone());
            }
        }
    }
    let (scheme, faces) = found
        .into_iter()
        .enumerate()
        .max_by_key(|(i, f)| (f.iter().filter(|v| !v.is_empty()).count(), std::cmp::Reverse(*i)))
        .expect("three schemes");
    if faces.iter().all(|v| v.is_empty()) {
        return Err(EnvError::NoFaces { dir: dir.to_path_buf() });
    }
    let mut out: [PathBuf; 6] = Default::default();
    for (layer, mut files) in faces.into_iter().enumerate() {
        let face = Face::ALL[layer];
        match files.len() {
            0 => {
                return Err(EnvError::MissingFace {
                    dir: dir.to_path_buf(),
                    face,
                    expected: SCHEMES[scheme][layer],
                });
            }
            1 => out[layer] = files.remove(0),
            _ => {
                files.sort();
                let names: Vec<String> = files
                    .iter()
                    .map(|p| p.file_name().unwrap_or_default().to_string_lossy().into_owned())
                    .collect();
                return Err(EnvError::AmbiguousFace {
                    dir: dir.to_path_buf(),
                    face,
                    files: names.join(", "),
                });
            }
        }
    }
    Ok(out)
}

/// Load a folder of six face images.
pub fn load_face_folder(dir: &Path, opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    let paths = find_faces(dir)?;
    let mut faces = Vec::with_capacity(6);
    for path in &paths {
        faces.push(decode_image(path, opts)?);
    }
    faces_to_cube(&paths, faces, dir.display().to_string())
}

/// Check six decoded faces (square, all one size) and build the cube.
fn faces_to_cube(paths: &[PathBuf; 6], faces: Vec<Decoded>, label: String) -> Result<CubeMap, EnvError> {
    let first_size = faces[0].dimensions().0;
    for (path, img) in paths.iter().zip(&faces) {
        let (w, h) = img.dimensions();
        if w != h {
            return Err(EnvError::NotSquare { path: path.clone(), width: w, height: h });
        }
        if w != first_size {
            return Err(EnvError::FaceSizeMismatch {
                path: path.clone(),
                size: w,
                other: paths[0].clone(),
                other_size: first_size,
            });
        }
    }
    Ok(assemble(first_size, label, |layer, x, y| (&faces[layer], x, y)))
}

/// Load an environment from files held in memory (picked or dropped in a browser): one
/// image (a cross, a strip or a panorama) or six faces named as in a folder.
pub fn load_files(files: &[(String, Vec<u8>)], opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    match files {
        [] => Err(EnvError::NoFiles),
        [(name, bytes)] => cube_from_image(decode_image_bytes(name, bytes, opts)?, Path::new(name), opts),
        _ => {
            let set = Path::new("the chosen files");
            let paths = select_faces(set, files.iter().map(|(n, _)| PathBuf::from(n)).collect())?;
            let mut faces = Vec::with_capacity(6);
            for path in &paths {
                let name = path.to_string_lossy();
                let (_, bytes) = files.iter().find(|(n, _)| *n == name).expect("selected from these names");
                faces.push(decode_image_bytes(&name, bytes, opts)?);
            }
            let label = paths.iter().map(|p| p.to_string_lossy()).collect::<Vec<_>>().join(", ");
            faces_to_cube(&paths, faces, label)
        }
    }
}

/// Build a cube map from a texel source: `src(layer, x, y)` names the image and pixel
/// holding that face texel. The result is HDR if any source image is.
fn assemble<'a>(
    size: u32,
    label: String,
    src: impl Fn(usize, u32, u32) -> (&'a Decoded, u32, u32),
) -> CubeMap {
    let hdr = (0..6).any(|l| matches!(src(l, 0, 0).0, Decoded::Hdr(_)));
    let n = size as usize;
    if hdr {
        let mut data = Vec::with_capacity(6 * n * n * 4);
        for layer in 0..6 {
            for y in 0..size {
                for x in 0..size {
                    let (img, sx, sy) = src(layer, x, y);
                    data.extend_from_slice(&img.linear(sx, sy).extend(1.0).to_array());
                }
            }
        }
        CubeMap::from_linear_f32(size, data, label).expect("six faces assembled")
    } else {
        let mut data = Vec::with_capacity(6 * n * n * 4);
        for layer in 0..6 {
            for y in 0..size {
                for x in 0..size {
                    let (img, sx, sy) = src(layer, x, y);
                    let Decoded::Ldr(i) = img else { unreachable!("checked above") };
                    let p = i.get_pixel(sx, sy).0;
                    data.extend_from_slice(&[p[0], p[1], p[2], 255]);
                }
            }
        }
        CubeMap::from_srgb8(size, data, label).expect("six faces assembled")
    }
}

/// Load one image holding all six faces, or a panorama.
pub fn load_single_image(path: &Path, opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    cube_from_image(decode_image(path, opts)?, path, opts)
}

/// Split a decoded single image by its layout (detected, or forced in `opts`).
fn cube_from_image(img: Decoded, path: &Path, opts: &LoadOptions) -> Result<CubeMap, EnvError> {
    let (w, h) = img.dimensions();
    let layout = match opts.layout {
        Some(l) => {
            if l.face_size(w, h).is_none() {
                return Err(EnvError::LayoutMismatch {
                    path: path.to_path_buf(),
                    width: w,
                    height: h,
                    layout: l,
                    needs: l.aspect(),
                });
            }
            l
        }
        None => Layout::detect(w, h).ok_or_else(|| EnvError::BadAspect {
            path: path.to_path_buf(),
            width: w,
            height: h,
        })?,
    };
    let label = path.display().to_string();
    let Some(cells) = layout.cells() else {
        let size = opts.face_size.unwrap_or_else(|| (w / 4).max(1));
        check_face_size(&label, size, opts, matches!(img, Decoded::Hdr(_)))?;
        return Ok(equirect_to_cube(&img, size, label));
    };
    let size = layout.face_size(w, h).expect("layout fits");
    Ok(assemble(size, label, |layer, x, y| {
        let (cx, cy, turned) = cells[layer];
        let (x, y) = if turned { (size - 1 - x, size - 1 - y) } else { (x, y) };
        (&img, cx * size + x, cy * size + y)
    }))
}

/// Convert an equirectangular panorama to a cube map with bilinear filtering.
///
/// Direction `d` reads the panorama at `u = 1/2 + atan2(d.x, −d.z) / 2π` (wrapping) and
/// `v = acos(d.y) / π` (row 0 is straight up). So the centre column faces world −Z, what
/// the default camera looks at, and east (+X) is to its right: the panorama is seen
/// unmirrored.
pub fn equirect_to_cube(img: &Decoded, face_size: u32, label: String) -> CubeMap {
    let (w, h) = img.dimensions();
    let hdr = matches!(img, Decoded::Hdr(_));
    // At the default face size (width / 4) a texel spans about one panorama pixel and one
    // bilinear tap is right. A smaller cube averages k × k taps a texel, so that small
    // bright spots (the sun) neither vanish nor flicker in and out.
    let k = (w / 4).div_ceil(face_size).clamp(1, 8);
    CubeMap::from_fn_linear_supersampled(face_size, k, label, hdr, |d| {
        let uv = equirect_uv(d);
        let x = uv.x * w as f32 - 0.5;
        let y = (uv.y * h as f32 - 0.5).clamp(0.0, h as f32 - 1.0);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let wrap = |i: f32| (i as i64).rem_euclid(w as i64) as u32;
        let (xa, xb) = (wrap(x0), wrap(x0 + 1.0));
        let (ya, yb) = (y0 as u32, (y0 as u32 + 1).min(h - 1));
        let top = img.linear(xa, ya).lerp(img.linear(xb, ya), fx);
        let bottom = img.linear(xa, yb).lerp(img.linear(xb, yb), fx);
        top.lerp(bottom, fy)
    })
}

/// The panorama coordinates of unit world direction `d` (see [`equirect_to_cube`]).
pub fn equirect_uv(d: Vec3) -> Vec2 {
    let u = 0.5 + d.x.atan2(-d.z) / std::f32::consts::TAU;
    let v = d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    Vec2::new(u, v)
}

impl CubeMap {
    /// Write this cube map into one image of `layout` (cells outside the cross are
    /// transparent black). LDR maps give an 8-bit RGBA image of the sRGB codes, HDR maps
    /// a linear float one. A panorama layout is not supported: `None`.
    pub fn to_layout_image(&self, layout: Layout) -> Option<DynamicImage> {
        let cells = layout.cells()?;
        let size = self.size();
        let (gw, gh) = layout.grid();
        let (w, h) = (gw as u32 * size, gh as u32 * size);
        let place = |layer: usize, x: u32, y: u32| {
            let (cx, cy, turned) = cells[layer];
            let (x, y) = if turned { (size - 1 - x, size - 1 - y) } else { (x, y) };
            (cx * size + x, cy * size + y)
        };
        let n = size as usize;
        Some(if !self.is_hdr() {
            let mut out = image::RgbaImage::new(w, h);
            for face in Face::ALL {
                let data = self.face_srgb8(face).expect("ldr");
                for y in 0..size {
                    for x in 0..size {
                        let i = (y as usize * n + x as usize) * 4;
                        let (px, py) = place(face.layer(), x, y);
                        out.put_pixel(px, py, image::Rgba([data[i], data[i + 1], data[i + 2], data[i + 3]]));
                    }
                }
            }
            DynamicImage::ImageRgba8(out)
        } else {
            let mut out = image::Rgba32FImage::new(w, h);
            for face in Face::ALL {
                for y in 0..size {
                    for x in 0..size {
                        let c = self.texel(face, x, y);
                        let (px, py) = place(face.layer(), x, y);
                        out.put_pixel(px, py, image::Rgba([c.x, c.y, c.z, 1.0]));
                    }
                }
            }
            DynamicImage::ImageRgba32F(out)
        })
    }

    /// One face as an 8-bit sRGB image (HDR faces are clamped), for looking at.
    pub fn face_image(&self, face: Face) -> image::RgbaImage {
        let size = self.size();
        image::RgbaImage::from_fn(size, size, |x, y| {
            let [r, g, b] = linear_to_srgb8(self.texel(face, x, y));
            image::Rgba([r, g, b, 255])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_detection() {
        assert_eq!(Layout::detect(1024, 768), Some(Layout::HorizontalCross));
        assert_eq!(Layout::detect(768, 1024), Some(Layout::VerticalCross));
        assert_eq!(Layout::detect(1536, 256), Some(Layout::HorizontalStrip));
        assert_eq!(Layout::detect(256, 1536), Some(Layout::VerticalStrip));
        assert_eq!(Layout::detect(1024, 512), Some(Layout::Equirect));
        assert_eq!(Layout::detect(1000, 512), None);
        assert_eq!(Layout::detect(0, 0), None);
        assert_eq!(Layout::HorizontalCross.face_size(1024, 768), Some(256));
        assert_eq!(Layout::Equirect.face_size(1024, 512), Some(256));
    }

    #[test]
    fn panorama_mapping_is_unmirrored() {
        let c = equirect_uv(Vec3::NEG_Z);
        assert!((c - Vec2::new(0.5, 0.5)).length() < 1e-6);
        // East (+X) is to the right of the centre, up is the top row.
        assert!(equirect_uv(Vec3::X).x > 0.5);
        assert!(equirect_uv(Vec3::Y).y < 1e-6);
        assert!((equirect_uv(Vec3::NEG_Y).y - 1.0).abs() < 1e-6);
    }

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
