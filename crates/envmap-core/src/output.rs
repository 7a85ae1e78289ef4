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
    /// Encoding or writing the contents failed.
    #[error("{path}: {message}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// What failed ([`write_error`], [`image_write_error`]).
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
    write_atomic(path, force, |w| img.write_to(w, image::ImageFormat::Png).map_err(|e| image_write_error(&e)))
}

/// Write a file at `path` atomically with what `fill` writes (its error becomes
/// [`OutputError::Encode`]); replace an existing file only with `force`.
pub fn write_atomic(
    path: &Path,
    force: bool,
    fill: impl FnOnce(&mut std::io::BufWriter<&mut std::fs::File>) -> Result<(), String>,
) -> Result<(), OutputError> {
    stage(path, force, fill)?.commit()
}

/// A file written whole to its temporary beside `path`, not yet moved into place: a
/// command that writes several files stages them all, then commits them, so that a
/// failure (a full disk, an encoder's error) leaves none of them, and every file that was
/// there before as it was. Dropped uncommitted, the temporary is removed.
pub struct Staged {
    tmp: tempfile::NamedTempFile,
    path: PathBuf,
    force: bool,
}

impl Staged {
    /// Move the file into place (refusing to replace one without `force`).
    pub fn commit(self) -> Result<(), OutputError> {
        let Staged { tmp, path, force } = self;
        let result = if force { tmp.persist(&path) } else { tmp.persist_noclobber(&path) };
        result.map_err(|e| {
            if e.error.kind() == std::io::ErrorKind::AlreadyExists {
                OutputError::Exists(path.clone())
            } else {
                OutputError::Io { path: path.clone(), source: e.error }
            }
        })?;
        Ok(())
    }
}

/// Commit every staged file, in order.
pub fn commit_all(files: Vec<Staged>) -> Result<(), OutputError> {
    files.into_iter().try_for_each(Staged::commit)
}

/// Write what `fill` writes to a temporary beside `path` and flush it, ready to be
/// [committed](Staged::commit) there.
pub fn stage(
    path: &Path,
    force: bool,
    fill: impl FnOnce(&mut std::io::BufWriter<&mut std::fs::File>) -> Result<(), String>,
) -> Result<Staged, OutputError> {
    let io = |source| OutputError::Io { path: path.to_path_buf(), source };
    let prefix = temporary_prefix(path);
    remove_stale_temporaries(parent_dir(path), &prefix);
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp").rand_bytes(RANDOM_LEN);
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
    Ok(Staged { tmp, path: path.to_path_buf(), force })
}

/// Stage a PNG of `img` at `path` ([`stage`]).
pub fn stage_png(img: &image::RgbaImage, path: &Path, force: bool) -> Result<Staged, OutputError> {
    stage(path, force, |w| img.write_to(w, image::ImageFormat::Png).map_err(|e| image_write_error(&e)))
}

/// What a failed write of a file's contents says.
pub fn write_error(e: &std::io::Error) -> String {
    format!("cannot write it: {e}")
}

/// What an image encoder's failure says: a write that failed (a full disk, a file-size
/// limit) as such, wherever the encoder put the OS's error; anything else as the
/// encoder's own. (The EXR encoder wrapped a full disk as "Format error decoding".)
pub fn image_write_error(e: &image::ImageError) -> String {
    let mut source: Option<&dyn std::error::Error> = Some(e);
    while let Some(s) = source {
        if let Some(io) = s.downcast_ref::<std::io::Error>() {
            return write_error(io);
        }
        source = s.source();
    }
    let text = e.to_string();
    match text.rfind(" (os error ") {
        // The OS's message is the last part, after the encoder's own words.
        Some(_) => format!("cannot write it: {}", text.rsplit(": ").next().unwrap_or(&text)),
        None => format!("cannot encode it: {text}"),
    }
}

/// Random characters in a temporary's name.
const RANDOM_LEN: usize = 6;
/// The longest file name most file systems take, in bytes.
const MAX_NAME: usize = 255;
/// A temporary older than this, of a write that never finished (the process killed), is
/// removed by the next write of the same file; a younger one may be another process's.
const STALE: std::time::Duration = std::time::Duration::from_secs(600);

/// The start of the name of `path`'s temporaries, `.NAME-`: with the random part and
/// `.tmp` within [`MAX_NAME`] bytes (a legal 251-byte name was refused), the name cut at
/// a character boundary where it must be.
fn temporary_prefix(path: &Path) -> String {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let room = MAX_NAME - (2 + RANDOM_LEN + ".tmp".len());
    let mut cut = name.len().min(room);
    while !name.is_char_boundary(cut) {
        cut -= 1;
    }
    format!(".{}-", &name[..cut])
}

/// Remove temporaries named like `prefix` in `dir` that are older than [`STALE`]: what a
/// write killed part-way left. Errors are ignored: this only tidies.
fn remove_stale_temporaries(dir: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let now = std::time::SystemTime::now();
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let ours =
            name.len() == prefix.len() + RANDOM_LEN + 4 && name.starts_with(prefix) && name.ends_with(".tmp");
        if !ours {
            continue;
        }
        let old = e
            .metadata()
            .ok()
            .filter(|m| m.is_file())
            .and_then(|m| m.modified().ok())
            .and_then(|t| now.duration_since(t).ok())
            .is_some_and(|age| age > STALE);
        if old {
            let _ = std::fs::remove_file(e.path());
        }
    }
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

    #[test]
    fn the_longest_legal_name_is_written() {
        let tmp = tempfile::tempdir().unwrap();
        let img = image::RgbaImage::new(2, 2);
        let name = format!("{}.png", "é".repeat(123)); // 250 bytes, and a character cut in two at 243
        let p = tmp.path().join(&name);
        write_png(&img, &p, false).unwrap();
        assert!(p.exists());
        let longest = tmp.path().join(format!("{}.png", "a".repeat(251)));
        write_png(&img, &longest, false).unwrap();
        assert!(longest.exists());
    }

    #[test]
    fn a_killed_writes_old_temporary_is_removed_by_the_next_write() {
        let tmp = tempfile::tempdir().unwrap();
        let p = tmp.path().join("a.png");
        let stale = tmp.path().join(".a.png-AbC123.tmp");
        let fresh = tmp.path().join(".a.png-XyZ789.tmp");
        let other = tmp.path().join(".b.png-AbC123.tmp");
        for f in [&stale, &fresh, &other] {
            std::fs::write(f, b"").unwrap();
        }
        let hour_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
        for f in [&stale, &other] {
            std::fs::File::options().write(true).open(f).unwrap().set_modified(hour_ago).unwrap();
        }
        write_png(&image::RgbaImage::new(2, 2), &p, false).unwrap();
        assert!(p.exists() && !stale.exists());
        // Another file's temporary, and one young enough to be another process's, stay.
        assert!(fresh.exists() && other.exists());
    }
}
