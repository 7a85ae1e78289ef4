//! Why an environment could not be loaded: one variant a cause, each naming the file.

use super::*;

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
    /// An image with no pixels.
    #[error("{path}: the image has no pixels (0x0)")]
    Empty {
        /// The file (or the set of files).
        path: PathBuf,
    },
    /// Decoding this would take more memory than the budget allows.
    #[error("{path}: needs {need} of memory decoded, over the memory budget of {budget}; {hint}")]
    OverBudget {
        /// The file or folder.
        path: PathBuf,
        /// What it needs, for people.
        need: String,
        /// The budget, for people.
        budget: String,
        /// How to go on.
        hint: String,
    },
    /// A KTX2 file that is malformed or holds what envmap cannot read.
    #[error("{path}: {message}")]
    Ktx2 {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A newer request replaced this load.
    #[error("cancelled by a newer request")]
    Cancelled,
    /// No file was given.
    #[error("no files: choose one image (a cross, a strip or a 2:1 panorama) or six faces named posx…negz")]
    NoFiles,
    /// `builtin:NAME` with an unknown name.
    #[error("unknown built-in environment {0:?}; available: builtin:sky, builtin:debug, builtin:room")]
    UnknownBuiltin(String),
    /// The path names neither a file nor a folder.
    #[error("{0}: no such file or folder")]
    NotFound(PathBuf),
}
