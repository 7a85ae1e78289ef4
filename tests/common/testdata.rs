//! Where the shared test data lives, for every test crate of the workspace.
//!
//! The data (real cube maps, panoramas, models and malformed files) sits outside the
//! repository, in `../shared/data` beside the checkout, or wherever `ENVMAP_TEST_DATA`
//! points (a relative path is taken from the repository root). Where it is absent a test
//! skips with a visible note, except under CI (`CI` set), where absence fails.

#![allow(dead_code)]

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

/// The shared data folder, or `None` (after a note on stderr) when it is absent outside CI.
pub fn data_dir() -> Option<PathBuf> {
    let root = repo_root();
    let dir = match std::env::var_os("ENVMAP_TEST_DATA") {
        Some(p) => root.join(p),
        None => root.join("../shared/data"),
    };
    if dir.join("SOURCES.md").is_file() {
        return Some(dir);
    }
    if in_ci() {
        panic!("test data not found at {} (set ENVMAP_TEST_DATA); CI must have it", dir.display());
    }
    eprintln!("note: SKIPPED: test data not found at {} (set ENVMAP_TEST_DATA)", dir.display());
    None
}

/// A path inside the data folder, or `None` as [`data_dir`].
pub fn data(rel: &str) -> Option<PathBuf> {
    let p = data_dir()?.join(rel);
    assert!(p.exists(), "{} is missing from the test data", p.display());
    Some(p)
}

/// Every file under `dir`, recursively, sorted.
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let p = e.expect("dir entry").path();
            if p.is_dir() { stack.push(p) } else { out.push(p) }
        }
    }
    out.sort();
    out
}
