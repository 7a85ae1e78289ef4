//! The hardening issue's rule, measured: whatever a command is asked for, its peak
//! memory stays under the memory budget. Each run's maximum resident size comes from the
//! kernel (`wait4`), so it counts everything the process took: heap, the pictures, the
//! decoder's windows, the GPU driver's host memory. A run is held to the budget above
//! the floor every run pays (the binary, its libraries, a tiny picture), measured first.

#![cfg(unix)]
// The kernel gives a reaped child's peak only through wait4: two small, checked calls.
#![allow(unsafe_code)]
// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use std::io::Read;
use std::process::{Command, Stdio};

const MIB: u64 = 1 << 20;
const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/two-spheres.toml");

/// Run `envmap args`: its exit code, its standard error and its peak resident bytes.
// The child is reaped by wait4 itself, which `Child` cannot know of.
#[allow(clippy::zombie_processes)]
fn peak(args: &[&str]) -> (Option<i32>, String, u64) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_envmap"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::var_os("XDG_RUNTIME_DIR").unwrap_or_else(|| "/tmp".into()))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value of the plain C struct wait4 fills.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: the child is ours and not yet reaped; both pointers are to live locals.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4: {}", std::io::Error::last_os_error());
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    // ru_maxrss is in kilobytes on Linux.
    (code, reader.join().unwrap(), usage.ru_maxrss as u64 * 1024)
}

#[test]
fn peak_memory_stays_under_the_budget_whatever_is_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let out = |name: &str| tmp.path().join(name).to_str().unwrap().to_string();
    let (code, err, floor) =
        peak(&["render", "--backend", "cpu", "--size", "16x16", "--out", &out("floor.png")]);
    assert_eq!(code, Some(0), "{err}");
    let fig = out("figures");
    let [o1, o2, o3, o4, o5, o6, o7] = ["1", "2", "3", "4", "5", "6", "7"].map(|n| out(&format!("{n}.png")));
    // (arguments, the budget they run under, refused or not, what the refusal says)
    let cases: Vec<(Vec<&str>, u64, bool, &str)> = vec![
        // Refused before anything is allocated (the rows: 3 GiB, 56 GB, 4 GiB, 941 MB, 2 GiB).
        (
            vec!["render", "--backend", "cpu", "--size", "16384x16384", "--out", &o1],
            1024,
            true,
            "16384x16384",
        ),
        (
            vec!["convert", "builtin:debug", "--face-size", "16", "--layout", "panorama", "--width", "32768"],
            1024,
            true,
            "memory budget",
        ),
        (
            vec![
                "compare",
                "--scene",
                SCENE,
                "--reflections",
                "dynamic",
                "--dynamic-size",
                "2048",
                "--size",
                "160x90",
                "--backend",
                "cpu",
                "--memory-budget",
                "64MiB",
                "--out",
                &o2,
            ],
            64,
            true,
            "dynamic cube map of 2048² faces",
        ),
        (vec!["render", "--scene", "/dev/zero", "--out", &o3], 1024, true, "not a regular file"),
        (
            vec![
                "render",
                "--backend",
                "cpu",
                "--reflections",
                "dynamic",
                "--dynamic-size",
                "2048",
                "--size",
                "64x64",
                "--memory-budget",
                "256MiB",
                "--out",
                &o7,
            ],
            256,
            true,
            "with a dynamic cube map of 2048² faces",
        ),
        // Made, inside the budget (figures: it wrote 8 figures, then took 56 GB for its sheet).
        (vec!["figures", "--size", "1x16384", "--memory-budget", "256MiB", "--out", &fig], 256, false, ""),
        (
            vec![
                "render",
                "--backend",
                "cpu",
                "--size",
                "1600x1600",
                "--memory-budget",
                "64MiB",
                "--out",
                &o4,
            ],
            64,
            false,
            "",
        ),
        (
            vec![
                "compare",
                "--scene",
                SCENE,
                "--reflections",
                "dynamic",
                "--dynamic-size",
                "512",
                "--backend",
                "cpu",
                "--size",
                "320x180",
                "--rays",
                "2",
                "--memory-budget",
                "128MiB",
                "--out",
                &o5,
            ],
            128,
            false,
            "",
        ),
        (
            vec![
                "render",
                "--backend",
                "cpu",
                "--reflections",
                "dynamic",
                "--dynamic-size",
                "1024",
                "--size",
                "64x64",
                "--memory-budget",
                "256MiB",
                "--out",
                &o6,
            ],
            256,
            false,
            "",
        ),
    ];
    for (args, budget_mib, refused, said) in &cases {
        let mut args = args.clone();
        let convert_out = out("pano.png");
        if args[0] == "convert" {
            args.extend(["--out", &convert_out]);
        }
        let (code, err, bytes) = peak(&args);
        let line = format!(
            "{:>7.1} MiB (budget {budget_mib} MiB): envmap {}",
            bytes as f64 / MIB as f64,
            args.join(" ")
        );
        eprintln!("{line}");
        if *refused {
            assert_eq!(code, Some(1), "{line}\n{err}");
            assert!(err.contains(said), "{line}\n{err}");
            // A refusal takes nothing beyond the floor: 16 MiB of slack for the run's own noise.
            assert!(bytes <= floor + 16 * MIB, "{line}: the floor is {} MiB", floor / MIB);
        } else {
            assert_eq!(code, Some(0), "{line}\n{err}");
            assert!(
                bytes <= floor + budget_mib * MIB,
                "{line}: over the budget above the floor of {} MiB",
                floor / MIB
            );
        }
    }
}
