//! Every input the fuzzers found (`tests/data/fuzz-regressions/TARGET/`, minimised),
//! replayed through the very code of its fuzz target (`envmap_testkit::fuzz`, which the
//! fuzz crate runs): each must now end in a picture or a one-line error, within 20 s.

// A test fails by panicking; unwrap is its assertion.
#![allow(clippy::unwrap_used)]

use envmap_testkit::data as testdata;
use envmap_testkit::fuzz as replay;
use std::time::Duration;

#[test]
fn fuzz_findings_stay_fixed() {
    let Some(dir) = testdata::data("fuzz-regressions") else { return };
    type Target = fn(&[u8]);
    let targets: [(&str, Target); 6] = [
        ("env_image", replay::env_image),
        ("env_faces", replay::env_faces),
        ("gltf_json", replay::gltf_json),
        ("glb", replay::glb),
        ("ktx2", replay::ktx2),
        ("scene_file", replay::scene_file),
    ];
    let mut replayed = 0;
    let mut failures = Vec::new();
    for (target, run) in targets {
        let dir = dir.join(target);
        if !dir.is_dir() {
            continue;
        }
        for file in testdata::files_under(&dir) {
            let bytes = std::fs::read(&file).unwrap();
            let (tx, rx) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let r = std::panic::catch_unwind(|| run(&bytes));
                let _ = tx.send(r.is_ok());
            });
            match rx.recv_timeout(Duration::from_secs(20)) {
                Ok(true) => {}
                Ok(false) => failures.push(format!("{}: panicked", file.display())),
                Err(_) => failures.push(format!("{}: did not finish in 20 s", file.display())),
            }
            replayed += 1;
        }
    }
    assert!(replayed > 0, "no fuzz findings under {}", dir.display());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
