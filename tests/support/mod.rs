//! What the binary's test suites share: running `envmap` as a user would.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `envmap` binary with `args` and wait for it.
pub fn envmap(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_envmap")).args(args).output().expect("run envmap")
}

/// What a run wrote to its standard error.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `envmap render --out DIR/NAME` with `extra` arguments: the run, and the output's path.
pub fn render(dir: &Path, name: &str, extra: &[&str]) -> (Output, PathBuf) {
    let out = dir.join(name);
    let mut args = vec!["render", "--out", out.to_str().expect("a UTF-8 path")];
    args.extend_from_slice(extra);
    (envmap(&args), out)
}

/// Whether a failed GPU run failed only for want of an adapter, outside CI.
pub fn no_gpu_here(o: &Output) -> bool {
    let missing = !o.status.success() && stderr(o).contains("no GPU adapter found");
    if missing {
        envmap_testkit::skip(&format!("no GPU adapter: {}", stderr(o).trim()));
    }
    missing
}

/// Run `envmap` with `args`, which must succeed.
pub fn ok(args: &[&str]) {
    let o = envmap(args);
    assert!(o.status.success(), "envmap {}: {}", args.join(" "), stderr(&o));
}

/// Run `envmap` with `args`, which must exit with `code` and a message holding `want`;
/// the message.
pub fn fails(args: &[&str], code: i32, want: &str) -> String {
    let o = envmap(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "envmap {}: {err}", args.join(" "));
    assert!(err.contains(want), "envmap {}: {err}", args.join(" "));
    err
}
