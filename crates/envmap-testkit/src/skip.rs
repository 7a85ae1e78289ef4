//! Skipping a test where a developer sees it.
//!
//! libtest captures what `print!` and `eprint!` write from a passing test, so a skip noted
//! with `eprintln!` vanishes and the test reads as `ok`. [`skip`] writes straight to the
//! process's standard error (which the capture does not touch), and appends a line to
//! `target/test-skips.txt`, which `scripts/test.sh` empties before the run and lists after
//! it. Under CI (`CI` set) a skip panics instead: CI must run everything.

use std::io::Write;

/// The file every skip is listed in.
pub fn skip_log() -> std::path::PathBuf {
    crate::place::repo_root().join("target/test-skips.txt")
}

/// Note that the calling test skips, and why; fail instead under CI.
#[track_caller]
pub fn skip(reason: &str) {
    let test = std::thread::current().name().unwrap_or("a test").to_string();
    if crate::place::in_ci() {
        panic!("{test} would skip under CI, where nothing may: {reason}");
    }
    let line = format!("SKIPPED {test}: {reason}");
    // Not eprintln!: that goes to libtest's capture and is dropped for a passing test.
    let _ = writeln!(std::io::stderr().lock(), "\n{line}");
    let log = skip_log();
    if let Some(dir) = log.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(&log) {
        let _ = writeln!(f, "{line}");
    }
}
