//! Where a model's buffers and images come from, checked: this is the security-critical
//! part of loading a glTF file. A URI must be a `data:` URI, or a relative path that stays
//! inside the model's folder (no absolute path, no `..`, no other scheme, no symbolic link
//! leading out); files held in memory (the browser) resolve only to embedded data.

use super::*;

/// Where a model's external files come from.
pub(super) enum Files<'a> {
    /// Next to the model on disk.
    Dir(&'a Path),
    /// None: only embedded data (a model handed over as bytes).
    None,
}

/// How much of what a URI names to read.
#[derive(Clone, Copy, Debug)]
pub(super) enum Take {
    /// The first `n` bytes (a buffer of that declared length; more is never read).
    Prefix(u64),
    /// All of it, if it is at most this many bytes (an image).
    Whole(u64),
}

/// Resolve a URI: `data:` in memory, or a relative file inside the model's folder.
pub(super) fn read_uri(path: &Path, files: &Files<'_>, uri: &str, take: Take) -> Result<Vec<u8>, ModelError> {
    // Base64 decodes to up to 2 bytes more than a buffer's length (padding to 3).
    let max = match take {
        Take::Prefix(n) => n.saturating_add(3),
        Take::Whole(max) => max,
    };
    let mut data = read_uri_data(path, files, uri, take, max)?;
    if let Take::Prefix(n) = take {
        data.truncate(n.min(usize::MAX as u64) as usize);
    }
    Ok(data)
}

fn read_uri_data(
    path: &Path,
    files: &Files<'_>,
    uri: &str,
    take: Take,
    max: u64,
) -> Result<Vec<u8>, ModelError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (media, payload) = rest.split_once(',').ok_or_else(|| err(path, "malformed data: URI"))?;
        if !media.ends_with(";base64") {
            // Plain data, percent-encoded (RFC 2397).
            if payload.len() as u64 > max {
                return Err(err(path, "embedded data is over the size limit"));
            }
            return Ok(percent_encoding::percent_decode_str(payload).collect());
        }
        // Base64 grows by 4/3: the decoded size is known before decoding.
        if (payload.len() as u64) / 4 * 3 > max {
            return Err(err(path, "embedded data is over the size limit"));
        }
        use base64::Engine;
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| err(path, format!("bad base64 in a data: URI: {e}")));
    }
    let rel = safe_relative(uri).map_err(|m| err(path, format!("URI {uri:?} refused: {m}")))?;
    let Files::Dir(dir) = files else {
        return Err(err(
            path,
            format!("refers to the external file {uri:?}; load a .glb, or the .gltf from its folder"),
        ));
    };
    let file = dir.join(&rel);
    let cannot =
        |e: std::io::Error| err(&file, format!("cannot open (referenced by {}): {e}", path.display()));
    let real_dir = dir.canonicalize().map_err(|e| err(dir, e.to_string()))?;
    let handle = open_inside(&file, &real_dir).map_err(cannot)?;
    let Some(handle) = handle else {
        return Err(err(path, format!("URI {uri:?} refused: it leads outside the model's folder")));
    };
    match take {
        Take::Whole(max) => read_capped(&file, handle, max, "the file"),
        Take::Prefix(n) => {
            use std::io::Read;
            let mut bytes = Vec::with_capacity(n.min(handle.metadata().map_or(0, |m| m.len())) as usize);
            handle.take(n).read_to_end(&mut bytes).map_err(|e| err(&file, e.to_string()))?;
            Ok(bytes)
        }
    }
}

/// Open `file` if it is a regular file inside `real_dir` (a canonical path), following
/// symbolic links; `None` if it is outside. The check is made on the opened handle
/// where the platform names it (Linux: `/proc/self/fd`), so a link swapped between the
/// check and the read cannot lead elsewhere.
fn open_inside(file: &Path, real_dir: &Path) -> std::io::Result<Option<std::fs::File>> {
    #[cfg(target_os = "linux")]
    {
        use std::os::fd::AsRawFd;
        let handle = open_regular(file)?;
        if let Ok(real) = std::fs::read_link(format!("/proc/self/fd/{}", handle.as_raw_fd())) {
            return Ok(real.starts_with(real_dir).then_some(handle));
        }
    }
    // Elsewhere: resolve first, then open the resolved path.
    let real = file.canonicalize()?;
    if !real.starts_with(real_dir) {
        return Ok(None);
    }
    open_regular(&real).map(Some)
}

/// A URI's path if it is relative and stays inside the folder; why not otherwise.
pub fn safe_relative(uri: &str) -> Result<PathBuf, &'static str> {
    // A scheme is letters, digits, + - . before a colon (RFC 3986).
    if let Some((scheme, _)) = uri.split_once(':')
        && !scheme.is_empty()
        && scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
    {
        return Err("only relative paths and data: URIs are allowed");
    }
    if uri.starts_with('/') || uri.starts_with('\\') {
        return Err("absolute paths are not allowed");
    }
    let decoded = percent_encoding::percent_decode_str(uri).decode_utf8().map_err(|_| "not valid UTF-8")?;
    let p = PathBuf::from(decoded.replace('\\', "/"));
    for c in p.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return Err("\"..\" may not leave the model's folder"),
            Component::RootDir | Component::Prefix(_) => return Err("absolute paths are not allowed"),
        }
    }
    if p.as_os_str().is_empty() {
        return Err("empty path");
    }
    Ok(p)
}
