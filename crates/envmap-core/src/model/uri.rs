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

/// Resolve a URI: `data:` in memory, or a relative file inside the model's folder.
pub(super) fn read_uri(path: &Path, files: &Files<'_>, uri: &str, max: u64) -> Result<Vec<u8>, ModelError> {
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
    // A symbolic link must not lead out of the folder either.
    let (real_dir, real_file) = (dir.canonicalize(), file.canonicalize());
    match (real_dir, real_file) {
        (Ok(d), Ok(f)) if f.starts_with(&d) => {}
        (_, Err(e)) => {
            return Err(err(&file, format!("cannot open (referenced by {}): {e}", path.display())));
        }
        _ => return Err(err(path, format!("URI {uri:?} refused: it leads outside the model's folder"))),
    }
    let meta = std::fs::metadata(&file).map_err(|e| err(&file, e.to_string()))?;
    if meta.len() > max {
        return Err(err(&file, format!("{} bytes, over the limit of {max}", meta.len())));
    }
    std::fs::read(&file).map_err(|e| err(&file, e.to_string()))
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
