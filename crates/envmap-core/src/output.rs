//! Writing files (PNGs, converted and baked environments) without ever clobbering or
//! half-writing a user's file.
//!
//! The file is written into a temporary file in the destination folder, then moved into
//! place in one step: without `force` the move refuses to replace an existing file (even
//! one created meanwhile); with it, the old file is replaced atomically. Numbered names
//! (`envmap-0001.png`, …) take the first free number, again without a race.

use std::path::{Path, PathBuf};

/// Why a PNG could not be written. Each message names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The name does not end in `.png`.
    #[error("{0}: the output must be a .png file")]
    NotPng(PathBuf),
    /// The path is a folder.
    #[error("{0}: is a folder, not a file")]
    IsFolder(PathBuf),
    /// The file exists and `force` was not given.
    #[error("{0}: already exists; use --force to overwrite it")]
    Exists(PathBuf),
    /// The destination folder does not exist.
    #[error("{path}: folder {dir} does not exist")]
    NoFolder {
        /// The file.
        path: PathBuf,
        /// Its folder.
        dir: PathBuf,
    },
    /// The OS refused.
    #[error("{path}: cannot write: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Encoding failed.
    #[error("{path}: cannot encode: {message}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Fail early, before any work, if `path` cannot become a new PNG.
pub fn check_png_path(path: &Path, force: bool) -> Result<(), OutputError> {
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
        return Err(OutputError::NotPng(path.to_path_buf()));
    }
    check_new_file(path, force)
}

/// Encode `img` as PNG at `path`, atomically; replace an existing file only with `force`.
pub fn write_png(img: &image::RgbaImage, path: &Path, force: bool) -> Result<(), OutputError> {
    write_atomic(path, force, |w| img.write_to(w, image::ImageFormat::Png).map_err(|e| e.to_string()))
}

/// Write a file at `path` atomically with what `fill` writes (its error becomes
/// [`OutputError::Encode`]); replace an existing file only with `force`.
pub fn write_atomic(
    path: &Path,
    force: bool,
    fill: impl FnOnce(&mut std::io::BufWriter<&mut std::fs::File>) -> Result<(), String>,
) -> Result<(), OutputError> {
    let io = |source| OutputError::Io { path: path.to_path_buf(), source };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let mut builder = tempfile::Builder::new();
    let prefix = format!(".{name}-");
    builder.prefix(&prefix).suffix(".tmp");
    // Like any other tool's output: read-write for all, less the user's umask (tempfile's
    // default, 0600, would hide a render from everyone else).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(parent_dir(path)).map_err(io)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w).map_err(|message| OutputError::Encode { path: path.to_path_buf(), message })?;
        std::io::Write::flush(&mut w).map_err(io)?;
    }
    let result = if force { tmp.persist(path) } else { tmp.persist_noclobber(path) };
    result.map_err(|e| {
        if e.error.kind() == std::io::ErrorKind::AlreadyExists {
            OutputError::Exists(path.to_path_buf())
        } else {
            io(e.error)
        }
    })?;
    Ok(())
}

/// Fail early, before any work, if `path` cannot become a new file (any extension).
pub fn check_new_file(path: &Path, force: bool) -> Result<(), OutputError> {
    if path.is_dir() {
        return Err(OutputError::IsFolder(path.to_path_buf()));
    }
    if path.exists() && !force {
        return Err(OutputError::Exists(path.to_path_buf()));
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(OutputError::NoFolder { path: path.to_path_buf(), dir: dir.to_path_buf() });
    }
    Ok(())
}

/// Write `img` as `dir/PREFIX-NNNN.png` with the first free number, never overwriting.
pub fn write_png_numbered(img: &image::RgbaImage, dir: &Path, prefix: &str) -> Result<PathBuf, OutputError> {
    for n in 1..=99_999u32 {
        let path = dir.join(format!("{prefix}-{n:04}.png"));
        if path.exists() {
            continue;
        }
        match write_png(img, &path, false) {
            // Someone took the name meanwhile: try the next one.
            Err(OutputError::Exists(_)) => continue,
            other => return other.map(|()| path),
        }
    }
    Err(OutputError::Exists(dir.join(format!("{prefix}-99999.png"))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn never_clobbers_and_numbers_in_order() {
        let tmp = tempfile::tempdir().unwrap();
        let img = image::RgbaImage::new(2, 2);
        let p = tmp.path().join("a.png");
        std::fs::write(&p, b"mine").unwrap();
        assert!(matches!(check_png_path(&p, false), Err(OutputError::Exists(_))));
        assert!(matches!(write_png(&img, &p, false), Err(OutputError::Exists(_))));
        assert_eq!(std::fs::read(&p).unwrap(), b"mine");
        write_png(&img, &p, true).unwrap();
        assert_eq!(image::open(&p).unwrap().width(), 2);
        let first = write_png_numbered(&img, tmp.path(), "shot").unwrap();
        let second = write_png_numbered(&img, tmp.path(), "shot").unwrap();
        assert!(first.ends_with("shot-0001.png") && second.ends_with("shot-0002.png"));
        assert!(matches!(check_png_path(&tmp.path().join("x.jpg"), false), Err(OutputError::NotPng(_))));
        assert!(matches!(
            check_png_path(&tmp.path().join("no/x.png"), false),
            Err(OutputError::NoFolder { .. })
        ));
        // Only the files written remain: no temporaries.
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 3);
    }
}
