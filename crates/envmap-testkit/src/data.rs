//! Where the test data lives.
//!
//! Real cube maps, panoramas, glTF models and malformed files travel with the repository
//! in `tests/data` (sources and licences in its `SOURCES.md`), so a fresh clone runs every
//! test. `ENVMAP_TEST_DATA` points elsewhere (a relative path is taken from the
//! repository root); where that holds no data, tests skip visibly, or fail under CI.

pub use crate::place::{in_ci, repo_root};
use std::path::{Path, PathBuf};

/// The test data folder: `ENVMAP_TEST_DATA` if set, else `tests/data`.
pub fn data_root() -> PathBuf {
    let root = repo_root();
    match std::env::var_os("ENVMAP_TEST_DATA") {
        Some(p) => root.join(p),
        None => root.join("tests/data"),
    }
}

/// The data folder, or `None` after a visible skip note when it holds no data (a failure
/// under CI).
pub fn data_dir() -> Option<PathBuf> {
    let dir = data_root();
    if dir.join("SOURCES.md").is_file() {
        return Some(dir);
    }
    crate::skip::skip(&format!("test data not found at {} (set ENVMAP_TEST_DATA)", dir.display()));
    None
}

/// A path inside the data folder, or `None` as [`data_dir`]. A path missing from data
/// that is there is a failure: the data set is incomplete.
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
            let p = e.unwrap_or_else(|e| panic!("{}: {e}", d.display())).path();
            if p.is_dir() { stack.push(p) } else { out.push(p) }
        }
    }
    out.sort();
    out
}
