//! Every command the README, the tutorial and the gallery show runs as pasted: each
//! `envmap ...` line of their `sh` blocks, in order (some use what an earlier one wrote),
//! in a folder where the repository's `tests/` and `assets/` are where their paths expect
//! them. The viewer's lines open a window, so of those only the files they name are
//! checked. The tutorial's and the gallery's pictures are what their lines write
//! (`scripts/tutorial-pictures.sh`): each line's picture must be there.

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
    runs_as_pasted("README.md", 20, None);
}

#[test]
fn every_tutorial_and_gallery_command_runs_as_pasted_and_made_its_picture() {
    runs_as_pasted("docs/tutorial.md", 10, Some("docs/tutorial"));
    runs_as_pasted("docs/gallery.md", 6, Some("docs/gallery"));
}

/// Run `page`'s commands (at least `least` of them); with `pictures`, check that each
/// picture a line writes is in that folder, as the page shows it.
fn runs_as_pasted(page: &str, least: usize, pictures: Option<&str>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join(page)).unwrap();
    let lines = commands(&readme);
    assert!(lines.len() > least, "only {} commands found in {page}", lines.len());
    let tmp = tempfile::tempdir().unwrap();
    for dir in ["tests", "assets"] {
        std::os::unix::fs::symlink(root.join(dir), tmp.path().join(dir)).unwrap();
    }
    let mut failures = Vec::new();
    for line in &lines {
        assert!(!line.contains(['"', '\'', '$', '|', '>']), "not a plain command line: {line}");
        let args: Vec<&str> = line.split_whitespace().skip(1).collect();
        if let (Some(dir), Some(k)) = (pictures, args.iter().position(|a| *a == "--out")) {
            let shown = Path::new(dir).join(args[k + 1]);
            if !root.join(&shown).is_file()
                || !readme.contains(shown.strip_prefix("docs").unwrap().to_str().unwrap())
            {
                failures.push(format!("{line}: {page} does not show its picture {}", shown.display()));
            }
        }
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
    assert!(failures.is_empty(), "{page}'s commands that fail as pasted:\n{}", failures.join("\n"));
}
