//! Writing result files without ever clobbering or half-writing a user's file.
//!
//! The PNG is encoded into a temporary file in the destination folder, then moved into
//! place in one step: without `--force` the move refuses to replace an existing file
//! (even one created while we rendered); with it, the old file is replaced atomically.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// Fail early, before any work, if `path` cannot be a new PNG output.
pub fn check_output(path: &Path, force: bool) -> Result<()> {
    let is_png = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        bail!("{}: the output must be a .png file", path.display());
    }
    if path.is_dir() {
        bail!("{}: is a folder, not a file", path.display());
    }
    if path.exists() && !force {
        bail!("{}: already exists; use --force to overwrite it", path.display());
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        bail!("{}: folder {} does not exist", path.display(), dir.display());
    }
    Ok(())
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Encode `img` as PNG at `path`, atomically.
pub fn write_png(img: &image::RgbaImage, path: &Path, force: bool) -> Result<()> {
    let dir = parent_dir(path);
    let mut tmp = tempfile::Builder::new()
        .prefix(".envmap-")
        .suffix(".png.tmp")
        .tempfile_in(dir)
        .with_context(|| format!("{}: cannot create a file in {}", path.display(), dir.display()))?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        img.write_to(&mut w, image::ImageFormat::Png)
            .with_context(|| format!("{}: cannot encode PNG", path.display()))?;
        std::io::Write::flush(&mut w).with_context(|| format!("{}: cannot write", path.display()))?;
    }
    let result = if force { tmp.persist(path) } else { tmp.persist_noclobber(path) };
    result.map_err(|e| {
        if e.error.kind() == std::io::ErrorKind::AlreadyExists {
            anyhow::anyhow!("{}: already exists; use --force to overwrite it", path.display())
        } else {
            anyhow::anyhow!("{}: cannot write: {}", path.display(), e.error)
        }
    })?;
    Ok(())
}
