//! Golden-image checks with a perceptual metric (ꟻLIP, `envmap_core::flip`).
//!
//! Goldens live in `tests/snapshots/NAME.png`. A missing golden is a failure unless
//! `UPDATE_SNAPSHOTS=1`, which writes goldens that are missing or out of tolerance (and
//! leaves passing ones alone, so history only changes when pictures do). On a failure the
//! actual image and a ꟻLIP error map are written to `target/snapshots/NAME-actual.png` and
//! `NAME-difference.png` for a person to look at. Under CI, `UPDATE_SNAPSHOTS` is
//! refused: goldens change only where a person has looked at the new pictures.

use crate::place::repo_root;
use std::path::PathBuf;

/// How different, perceptually, two images may be: the mean ꟻLIP error and its 99th
/// (weighted) percentile, both in [0, 1].
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// Largest accepted mean error.
    pub mean: f32,
    /// Largest accepted 99th-percentile error.
    pub p99: f32,
}

/// The ꟻLIP comparison of two images of the same size.
pub struct Flip {
    /// Mean error.
    pub mean: f32,
    /// 99th-percentile error.
    pub p99: f32,
    /// The error map, coloured with the magma scale.
    pub map: image::RgbImage,
    /// The error of each pixel, row-major from the top.
    pub values: Vec<f32>,
}

impl Flip {
    /// Whether this comparison is within `tol`.
    pub fn within(&self, tol: Tolerance) -> bool {
        self.mean <= tol.mean && self.p99 <= tol.p99
    }

    /// The mean error over the pixels `mask` picks (row-major, as `values`); `None` when
    /// it picks none.
    pub fn mean_over(&self, mask: &[bool]) -> Option<f32> {
        assert_eq!(mask.len(), self.values.len(), "mask and image differ in size");
        let picked: Vec<f32> = self.values.iter().zip(mask).filter(|(_, m)| **m).map(|(v, _)| *v).collect();
        (!picked.is_empty()).then(|| picked.iter().sum::<f32>() / picked.len() as f32)
    }
}

/// Compare `test` against `reference` with ꟻLIP at its default viewing distance.
pub fn flip(reference: &image::RgbaImage, test: &image::RgbaImage) -> Flip {
    assert_eq!(reference.dimensions(), test.dimensions(), "images differ in size");
    let f = envmap_core::flip::flip(reference, test);
    Flip {
        mean: f.mean(None).unwrap_or(0.0),
        p99: envmap_core::flip::weighted_percentile(&f.values, 0.99),
        map: image::DynamicImage::ImageRgba8(f.picture).into_rgb8(),
        values: f.values,
    }
}

/// Where failure images go.
pub fn failure_dir() -> PathBuf {
    repo_root().join("target/snapshots")
}

/// Write `actual` (and the error map, if any) under `target/snapshots/`.
pub fn keep_failure(name: &str, actual: &image::RgbaImage, map: Option<&image::RgbImage>) -> PathBuf {
    let dir = failure_dir();
    std::fs::create_dir_all(&dir).expect("create target/snapshots");
    let a = dir.join(format!("{name}-actual.png"));
    actual.save(&a).expect("write actual image");
    if let Some(m) = map {
        m.save(dir.join(format!("{name}-difference.png"))).expect("write difference image");
    }
    a
}

/// Write `reference`, what a failed comparison held a picture against, beside it under
/// `target/snapshots/` as `NAME-reference.png`.
pub fn keep_reference(name: &str, reference: &image::RgbaImage) -> PathBuf {
    let dir = failure_dir();
    std::fs::create_dir_all(&dir).expect("create target/snapshots");
    let r = dir.join(format!("{name}-reference.png"));
    reference.save(&r).expect("write reference image");
    r
}

/// Pictures held one by one against their references (the CPU oracle, the ray tracer)
/// under a ꟻLIP limit: every comparison reported, the pictures and error map of each one
/// out of limit kept under `target/snapshots/` (`TAG-actual`, `TAG-difference`,
/// `TAG-reference`), and the test failed at the end if any was.
pub struct Agreement {
    what: String,
    tol: Tolerance,
    report: Vec<String>,
    failures: Vec<String>,
}

impl Agreement {
    /// Comparisons of `what` (a prefix of the kept files' names, and the failure's
    /// message) under `tol`.
    pub fn new(what: &str, tol: Tolerance) -> Agreement {
        Agreement { what: what.to_string(), tol, report: Vec::new(), failures: Vec::new() }
    }

    /// Hold `test` against `reference` under the limit, as case `name`; the comparison is
    /// returned for further checks.
    pub fn compare(&mut self, name: &str, reference: &image::RgbaImage, test: &image::RgbaImage) -> Flip {
        self.compare_within(name, reference, test, self.tol)
    }

    /// [`Agreement::compare`] under a limit of the case's own.
    pub fn compare_within(
        &mut self,
        name: &str,
        reference: &image::RgbaImage,
        test: &image::RgbaImage,
        tol: Tolerance,
    ) -> Flip {
        let f = flip(reference, test);
        self.report.push(format!("{name}: mean {:.4} p99 {:.4}", f.mean, f.p99));
        if !f.within(tol) {
            let tag: String = format!("{}-{name}", self.what)
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' })
                .collect();
            keep_failure(&tag, test, Some(&f.map));
            keep_reference(&tag, reference);
            self.failures.push(format!(
                "{name}: mean {:.4} (max {}), p99 {:.4} (max {}); pictures in {}/{tag}-*",
                f.mean,
                tol.mean,
                f.p99,
                tol.p99,
                failure_dir().display()
            ));
        }
        f
    }

    /// A failure found by a check of the caller's own, reported with the rest.
    pub fn fail(&mut self, message: String) {
        self.failures.push(message);
    }

    /// Print every comparison, and fail if any was out of limit.
    pub fn finish(self) {
        eprintln!("{}", self.report.join("\n"));
        assert!(self.failures.is_empty(), "{} disagree:\n{}", self.what, self.failures.join("\n"));
    }
}

fn updating() -> bool {
    let asked = std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1" || v == "true");
    if asked && crate::place::in_ci() {
        panic!("UPDATE_SNAPSHOTS is refused under CI: look at new pictures and bless them locally");
    }
    asked
}

/// Check `actual` against the golden `tests/snapshots/NAME.png`. Returns a one-line
/// description of the failure, if any.
pub fn check(name: &str, actual: &image::RgbaImage, tol: Tolerance) -> Result<Flip, String> {
    let golden = repo_root().join("tests/snapshots").join(format!("{name}.png"));
    let write_golden = || {
        std::fs::create_dir_all(golden.parent().expect("parent")).expect("create tests/snapshots");
        actual.save(&golden).expect("write golden");
    };
    let Ok(expected) = image::open(&golden).map(|i| i.into_rgba8()) else {
        if updating() {
            write_golden();
            eprintln!("snapshot {name}: wrote new golden {}", golden.display());
            return Ok(Flip { mean: 0.0, p99: 0.0, map: image::RgbImage::new(1, 1), values: Vec::new() });
        }
        let a = keep_failure(name, actual, None);
        return Err(format!(
            "{name}: golden {} is missing (actual image at {}); run with UPDATE_SNAPSHOTS=1 to create it",
            golden.display(),
            a.display()
        ));
    };
    if expected.dimensions() != actual.dimensions() {
        if updating() {
            write_golden();
            return Ok(Flip { mean: 0.0, p99: 0.0, map: image::RgbImage::new(1, 1), values: Vec::new() });
        }
        keep_failure(name, actual, None);
        return Err(format!(
            "{name}: size {:?} but the golden is {:?}",
            actual.dimensions(),
            expected.dimensions()
        ));
    }
    let f = flip(&expected, actual);
    if f.within(tol) {
        return Ok(f);
    }
    if updating() {
        write_golden();
        eprintln!("snapshot {name}: updated golden (mean {:.4}, p99 {:.4})", f.mean, f.p99);
        return Ok(f);
    }
    let a = keep_failure(name, actual, Some(&f.map));
    Err(format!(
        "{name}: ꟻLIP mean {:.4} (max {}), p99 {:.4} (max {}); actual and difference in {}",
        f.mean,
        tol.mean,
        f.p99,
        tol.p99,
        a.parent().expect("dir").display()
    ))
}
