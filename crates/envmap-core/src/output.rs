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
    _pending: Pending,
}

impl Staged {
    /// Move the file into place (refusing to replace one without `force`).
    pub fn commit(self) -> Result<(), OutputError> {
        let _whole = committing();
        self.commit_held()
    }

    fn commit_held(self) -> Result<(), OutputError> {
        let Staged { tmp, path, force, _pending } = self;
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
    // Held through the renames: an interrupt waits, so it never lands between two files.
    let _whole = committing();
    files.into_iter().try_for_each(Staged::commit_held)
}

/// A new output folder made whole under a temporary name beside `path`, then renamed to
/// it: killed part-way (a full disk, SIGKILL), a command leaves no folder under the final
/// name, only a hidden temporary the next write there removes once it is stale. Dropped
/// uncommitted, the temporary folder is removed.
pub struct StagedFolder {
    tmp: tempfile::TempDir,
    path: PathBuf,
    _pending: Pending,
}

impl StagedFolder {
    /// Stage a folder that will become `path` (which must not exist yet).
    pub fn new(path: &Path) -> Result<StagedFolder, OutputError> {
        let io = |source| OutputError::Io { path: path.to_path_buf(), source };
        let tmp = beside(path, 0o777, |b| b.tempdir_in(parent_dir(path))).map_err(io)?;
        let _pending = Pending::new(tmp.path());
        Ok(StagedFolder { tmp, path: path.to_path_buf(), _pending })
    }

    /// Where the folder's files are written until it is committed.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// Move the folder into place.
    pub fn commit(self) -> Result<(), OutputError> {
        let _whole = committing();
        let StagedFolder { tmp, path, _pending } = self;
        if path.exists() {
            return Err(OutputError::Exists(path));
        }
        let kept = tmp.keep();
        std::fs::rename(&kept, &path).map_err(|source| {
            let _ = std::fs::remove_dir_all(&kept);
            OutputError::Io { path: path.clone(), source }
        })
    }
}

/// What an interrupted command must remove: the temporary files and folders it has
/// staged (newest last).
static PENDING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Held while staged files are moved into place.
static COMMITTING: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn committing() -> std::sync::MutexGuard<'static, ()> {
    COMMITTING.lock().unwrap_or_else(|e| e.into_inner())
}

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

/// A path on the list [`remove_pending`] clears, for as long as this lives.
pub struct Pending(PathBuf);

impl Pending {
    /// Put `path` (a temporary file or folder) on the list.
    pub fn new(path: &Path) -> Pending {
        pending().push(path.to_path_buf());
        Pending(path.to_path_buf())
    }
}

impl Drop for Pending {
    fn drop(&mut self) {
        let mut list = pending();
        if let Some(i) = list.iter().rposition(|p| *p == self.0) {
            list.remove(i);
        }
    }
}

/// For a command that is being interrupted (Ctrl-C): wait for files being moved into
/// place, then remove every staged temporary file and folder, so that what is left is
/// what was there before, or a whole output. The caller exits next: what is removed stays
/// on the list, and the commit lock stays held, so that nothing is written after. Returns
/// how many paths were removed.
pub fn remove_pending() -> usize {
    std::mem::forget(committing());
    let list = pending();
    list.iter()
        .rev()
        .filter(
            |p| if p.is_dir() { std::fs::remove_dir_all(p).is_ok() } else { std::fs::remove_file(p).is_ok() },
        )
        .count()
}

/// Write what `fill` writes to a temporary beside `path` and flush it, ready to be
/// [committed](Staged::commit) there.
pub fn stage(
    path: &Path,
    force: bool,
    fill: impl FnOnce(&mut std::io::BufWriter<&mut std::fs::File>) -> Result<(), String>,
) -> Result<Staged, OutputError> {
    let io = |source| OutputError::Io { path: path.to_path_buf(), source };
    let mut tmp = beside(path, 0o666, |b| b.tempfile_in(parent_dir(path))).map_err(io)?;
    let _pending = Pending::new(tmp.path());
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w).map_err(|message| OutputError::Encode { path: path.to_path_buf(), message })?;
        std::io::Write::flush(&mut w).map_err(io)?;
    }
    Ok(Staged { tmp, path: path.to_path_buf(), force, _pending })
}

/// Make a hidden temporary beside `path` (`.NAME-XXXXXXXX.tmp`) with `make`, after removing
/// stale ones of that name. Its mode is `mode` less the user's umask, like any other tool's
/// output (tempfile's default, 0600, would hide a render from everyone else).
fn beside<T>(
    path: &Path,
    #[cfg_attr(not(unix), allow(unused_variables))] mode: u32,
    make: impl FnOnce(&tempfile::Builder<'_, '_>) -> std::io::Result<T>,
) -> std::io::Result<T> {
    let prefix = temporary_prefix(path);
    remove_stale_temporaries(parent_dir(path), &prefix);
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp").rand_bytes(RANDOM_LEN);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(mode));
    }
    make(&builder)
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
            .and_then(|m| m.modified().ok())
            .and_then(|t| now.duration_since(t).ok())
            .is_some_and(|age| age > STALE);
        // A file, or a staged folder ([`StagedFolder`]); never through a link.
        match e.file_type() {
            Ok(t) if old && t.is_file() => {
                let _ = std::fs::remove_file(e.path());
            }
            Ok(t) if old && t.is_dir() => {
                let _ = std::fs::remove_dir_all(e.path());
            }
            _ => {}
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

    #[test]
    fn a_staged_folder_appears_whole_or_not_at_all_and_is_on_the_interrupt_list_meanwhile() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("maps");
        let listed = |p: &Path| pending().iter().any(|q| q == p);
        // Dropped (an error on the way): nothing is left, under any name.
        let staged = StagedFolder::new(&out).unwrap();
        let inside = staged.path().to_path_buf();
        assert!(inside.file_name().unwrap().to_string_lossy().starts_with(".maps-") && listed(&inside));
        std::fs::write(inside.join("a.txt"), b"a").unwrap();
        drop(staged);
        assert!(!inside.exists() && !out.exists() && !listed(&inside));
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
        // Committed: the folder, with its files, under its name; off the list.
        let staged = StagedFolder::new(&out).unwrap();
        let file = stage(&staged.path().join("a.txt"), false, |w| {
            std::io::Write::write_all(w, b"whole").map_err(|e| write_error(&e))
        })
        .unwrap();
        let file_tmp = file.tmp.path().to_path_buf();
        assert!(listed(&file_tmp), "a staged file is on the list");
        commit_all(vec![file]).unwrap();
        assert!(!listed(&file_tmp));
        let inside = staged.path().to_path_buf();
        staged.commit().unwrap();
        assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"whole");
        assert!(!inside.exists() && !listed(&inside));
        // A folder that appeared meanwhile is not replaced.
        let staged = StagedFolder::new(&out).unwrap();
        assert!(matches!(staged.commit(), Err(OutputError::Exists(_))));
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
    }
}
