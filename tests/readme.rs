//! Every command the README shows runs as pasted: each `envmap ...` line of its `sh`
//! blocks, in order (some use what an earlier one wrote), in a folder where the
//! repository's `tests/` and `assets/` are where the README's paths expect them. The
//! viewer's lines open a window, so of those only the files they name are checked.

#![cfg(unix)]
// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// The README's `envmap` command lines, comments cut.
fn commands(readme: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        if line.starts_with("```") {
            in_sh = !in_sh && line.trim() == "```sh";
            continue;
        }
        let line = line.split("  #").next().unwrap().trim();
        if in_sh && line.starts_with("envmap") {
            out.push(line.to_string());
        }
    }
    out
}

#[test]
fn every_readme_command_runs_as_pasted() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let lines = commands(&readme);
    assert!(lines.len() > 20, "only {} commands found in the README", lines.len());
    let tmp = tempfile::tempdir().unwrap();
    for dir in ["tests", "assets"] {
        std::os::unix::fs::symlink(root.join(dir), tmp.path().join(dir)).unwrap();
    }
    let mut failures = Vec::new();
    for line in &lines {
        assert!(!line.contains(['"', '\'', '$', '|', '>']), "not a plain command line: {line}");
        let args: Vec<&str> = line.split_whitespace().skip(1).collect();
        let viewer = args.first().is_none_or(|a| a.starts_with('-'));
        if viewer {
            for a in args.iter().filter(|a| a.contains('/') && !a.starts_with("builtin:")) {
                if !tmp.path().join(a).exists() {
                    failures.push(format!("{line}: {a} does not exist"));
                }
            }
            continue;
        }
        let start = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_envmap"))
            .args(&args)
            .current_dir(tmp.path())
            .env("XDG_RUNTIME_DIR", std::env::var_os("XDG_RUNTIME_DIR").unwrap_or_else(|| "/tmp".into()))
            .output()
            .unwrap();
        let took = start.elapsed();
        eprintln!("{:>6.1} s  {line}", took.as_secs_f64());
        if !o.status.success() {
            let err = String::from_utf8_lossy(&o.stderr);
            if err.contains("no GPU adapter found") && !envmap_testkit::in_ci() {
                envmap_testkit::skip(&format!("no GPU adapter: {line}"));
                continue;
            }
            failures.push(format!("{line}: {}", err.trim()));
        }
        assert!(took < Duration::from_secs(300), "{line} took {took:?}");
    }
    assert!(failures.is_empty(), "README commands that fail as pasted:\n{}", failures.join("\n"));
}
