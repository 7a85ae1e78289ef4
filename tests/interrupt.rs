//! Commands stopped part-way, as users and machines stop them: Ctrl-C ends a long command
//! at once and cleanly (exit 130, its temporaries removed), and a SIGKILL at any moment
//! leaves every output as it was before or whole, never half-written: each file is
//! written to a hidden temporary and renamed, a new folder is made whole under a hidden
//! name and renamed. A file-size limit reached is an error, not a kill.

#![cfg(unix)]
// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_envmap"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait for `child` at most `limit`: its exit code (None for a signal) and stderr.
fn wait(mut child: Child, limit: Duration) -> (Option<i32>, String) {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(start.elapsed() < limit, "still running after {limit:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
    let o = child.wait_with_output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// Every file under `dir`, relative, with its bytes.
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            if e.file_type().unwrap().is_dir() {
                stack.push(e.path());
            } else {
                out.insert(
                    e.path().strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(e.path()).unwrap(),
                );
            }
        }
    }
    out
}

/// Whether `p` is a hidden temporary of an output (`.NAME-XXXXXXXX.tmp`, a file or a
/// folder, or inside one).
fn temporary(p: &Path) -> bool {
    p.components().any(|c| {
        let c = c.as_os_str().to_string_lossy();
        c.starts_with('.') && c.ends_with(".tmp")
    })
}

#[test]
fn ctrl_c_stops_a_long_command_at_once_leaving_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("compare.png");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/two-spheres.toml");
    // Ray tracing 640x360 at 64 rays a pixel takes minutes on two cores.
    let args = ["compare", "--scene", scene, "--backend", "cpu", "--size", "640x360", "--rays", "8"];
    let child = spawn(&[&args[..], &["--out", out.to_str().unwrap()]].concat());
    std::thread::sleep(Duration::from_millis(1500));
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let start = Instant::now();
    let (code, err) = wait(child, Duration::from_secs(10));
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("interrupted: stopped"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(5), "took {:?} to stop", start.elapsed());
    assert!(tree(tmp.path()).is_empty(), "left {:?}", tree(tmp.path()).keys());
}

/// SIGKILL at points spread over each command's run (and a little random in between):
/// afterwards every file under its final name is the one that was there before or the
/// whole new one, byte for byte, and nothing else is left but hidden temporaries, which
/// the next run of the command does not mind.
#[test]
fn sigkill_at_any_moment_leaves_each_output_as_it_was_or_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let t = |n: &str| tmp.path().join(n).to_str().unwrap().to_string();
    // A seed from the clock, printed, so that a failure can be run again.
    let mut seed =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_nanos() as u64;
    eprintln!("seed {seed}");
    let mut random = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) as f64 / (1u64 << 31) as f64
    };
    // (name, the command, whether it replaces what is there)
    let cases: [(&str, Vec<String>, bool); 4] = [
        (
            "render.png",
            ["render", "--backend", "cpu", "--size", "640x480", "--force", "--out", &t("render.png")]
                .map(String::from)
                .to_vec(),
            true,
        ),
        ("bake", ["bake", "builtin:sky", "--out", &t("bake")].map(String::from).to_vec(), false),
        (
            "faces",
            ["convert", "builtin:sky", "--face-size", "256", "--out", &t("faces")].map(String::from).to_vec(),
            false,
        ),
        (
            "forced",
            ["bake", "builtin:room", "--force", "--out", &t("forced")].map(String::from).to_vec(),
            true,
        ),
    ];
    for (name, args, replaces) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let target = tmp.path().join(name);
        // What is there before: for a command that replaces, an earlier output of another
        // (render: a smaller picture; bake --force: the sky's maps).
        let before = if *replaces {
            let first = if *name == "render.png" {
                ["render", "--backend", "cpu", "--size", "64x48", "--out", &t(name)]
                    .map(String::from)
                    .to_vec()
            } else {
                ["bake", "builtin:sky", "--out", &t(name)].map(String::from).to_vec()
            };
            let first: Vec<&str> = first.iter().map(String::as_str).collect();
            assert_eq!(wait(spawn(&first), Duration::from_secs(120)).0, Some(0));
            snapshot(&target)
        } else {
            BTreeMap::new()
        };
        // The whole new output, and how long making it takes.
        let start = Instant::now();
        let (code, err) = wait(spawn(&args), Duration::from_secs(120));
        assert_eq!(code, Some(0), "{err}");
        let took = start.elapsed();
        let after = snapshot(&target);
        assert!(!after.is_empty() && after != before);
        restore(&target, &before);
        for k in 0..8 {
            let at = took.mul_f64((k as f64 + random()) / 8.0);
            let child = spawn(&args);
            std::thread::sleep(at);
            let mut child = child;
            let _ = child.kill();
            let _ = child.wait();
            let now = snapshot(&target);
            for (file, bytes) in &now {
                let whole = before.get(file) == Some(bytes) || after.get(file) == Some(bytes);
                assert!(whole, "{name}: {} half-written after a kill at {at:?}", file.display());
            }
            if !*replaces {
                // A new folder appears whole or not at all.
                assert!(now.is_empty() || now == after, "{name}: a partial folder after a kill at {at:?}");
            }
            for p in tree(tmp.path()).keys() {
                let ours = p.starts_with(name) || p.to_string_lossy().starts_with(&format!(".{name}-"));
                assert!(
                    !ours
                        || temporary(p)
                        || snapshot(&target).contains_key(p.strip_prefix(name).unwrap_or(p)),
                    "{name}: left {}",
                    p.display()
                );
            }
            restore(&target, &before);
        }
        // The next run succeeds over what the kills left.
        assert_eq!(
            wait(spawn(&args), Duration::from_secs(120)).0,
            Some(0),
            "{name}: the run after the kills"
        );
        assert_eq!(snapshot(&target), after);
    }
}

/// What is at `target`: a file (keyed by its own name) or a folder's files.
fn snapshot(target: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    if target.is_file() {
        BTreeMap::from([(PathBuf::new(), std::fs::read(target).unwrap())])
    } else {
        tree(target).into_iter().filter(|(p, _)| !temporary(p)).collect()
    }
}

/// Put `target` back as `snapshot` had it (nothing, for an empty one).
fn restore(target: &Path, snapshot: &BTreeMap<PathBuf, Vec<u8>>) {
    if target.is_dir() {
        std::fs::remove_dir_all(target).unwrap();
    } else if target.exists() {
        std::fs::remove_file(target).unwrap();
    }
    for (p, bytes) in snapshot {
        if p.as_os_str().is_empty() {
            std::fs::write(target, bytes).unwrap();
        } else {
            std::fs::create_dir_all(target).unwrap();
            std::fs::write(target.join(p), bytes).unwrap();
        }
    }
}

/// The row: `compare` of the Fox printed nothing for 4.5 minutes. Piped (as here),
/// every stage that takes time says so on a line of its own, and a long one with a known
/// amount says how far it is and the time left.
#[test]
fn long_stages_say_what_they_are_doing_when_piped() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("traced.png");
    // 1280x720 at 64 rays a pixel: seconds on two cores, far past the bar's 0.3 s delay.
    let args = ["render", "--backend", "cpu", "--reference", "raytrace", "--size", "1280x720", "--rays", "8"];
    let (code, err) =
        wait(spawn(&[&args[..], &["--out", out.to_str().unwrap()]].concat()), Duration::from_secs(300));
    assert_eq!(code, Some(0), "{err}");
    assert!(err.lines().any(|l| l == "ray tracing..."), "{err}");
}

/// A file-size limit (`ulimit -f`) reached while writing is an error naming the file, not
/// a kill by SIGXFSZ: the file it replaces stays as it was, and no staging file is left.
#[test]
fn a_file_size_limit_is_an_error_and_leaves_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("picture.png");
    std::fs::write(&out, b"the old picture").unwrap();
    // 50 blocks of 1 KiB: less than the picture's PNG.
    let o = Command::new("sh")
        .args(["-c", "ulimit -f 50 && exec \"$0\" \"$@\"", env!("CARGO_BIN_EXE_envmap")])
        .args(["render", "--backend", "cpu", "--size", "640x360", "--force", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("picture.png") && stderr.contains("File too large"), "{stderr}");
    let left = tree(dir.path());
    assert_eq!(left.len(), 1, "{:?}", left.keys().collect::<Vec<_>>());
    assert_eq!(left[Path::new("picture.png")], b"the old picture");
}
