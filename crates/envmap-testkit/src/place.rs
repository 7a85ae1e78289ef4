//! Where the tests run: the repository they belong to, and whether this is CI.

use std::path::{Path, PathBuf};

/// The repository root: the first ancestor of this crate holding `crates/` and a manifest.
pub fn repo_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.ancestors()
        .find(|p| p.join("crates").is_dir() && p.join("Cargo.toml").is_file())
        .unwrap_or(here)
        .to_path_buf()
}

/// Whether we run under CI, where nothing may be skipped.
pub fn in_ci() -> bool {
    std::env::var_os("CI").is_some_and(|v| !v.is_empty() && v != "0" && v != "false")
}
