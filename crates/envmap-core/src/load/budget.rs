//! The memory budget for decoded data, and cancelling a load.
//!
//! Every loader works out what it will hold before it allocates it: the cube's texels,
//! the image being decoded (the decoder's buffer and ours), a glTF file's buffers,
//! vertices and textures. What does not fit is reduced (a smaller `--face-size`, made
//! while decoding) or refused with one line that says how to go on; see
//! [`LoadOptions::memory_budget`].

use super::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The default memory budget for decoded data: 1 GiB.
pub const DEFAULT_MEMORY_BUDGET: u64 = 1 << 30;

/// The error for `what` needing `need` bytes, over the budget; `fits` is the largest face
/// size that would fit, where a smaller face size is a way out.
pub(super) fn over_budget(what: &Path, need: u64, opts: &LoadOptions, fits: Option<u32>) -> EnvError {
    let raise = format!("raise it with --memory-budget {}", format_bytes(round_up_budget(need)));
    let hint = match fits {
        Some(size) => format!("load it with --face-size {size} (reduced while decoding), or {raise}"),
        None => raise,
    };
    EnvError::OverBudget {
        path: what.to_path_buf(),
        need: format_bytes(need),
        budget: format_bytes(opts.memory_budget),
        hint,
    }
}

/// [`over_budget`] with no smaller face size to suggest, for loaders outside this module.
pub(crate) fn over_budget_error(what: &Path, need: u64, opts: &LoadOptions) -> EnvError {
    over_budget(what, need, opts, None)
}

/// A budget that holds `need`: the next whole GiB (or MiB below 1 GiB).
fn round_up_budget(need: u64) -> u64 {
    let unit = if need >= 1 << 30 { 1 << 30 } else { 1 << 20 };
    need.div_ceil(unit).saturating_mul(unit)
}

/// Bytes for people: `512 MiB`, `1.5 GiB`, `1 GiB`.
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [(&str, u64); 3] = [("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    for (name, unit) in UNITS {
        if bytes >= unit {
            let v = bytes as f64 / unit as f64;
            return if (v - v.round()).abs() < 0.05 {
                format!("{v:.0} {name}")
            } else {
                format!("{v:.1} {name}")
            };
        }
    }
    format!("{bytes} B")
}

/// Parse a size such as `1GiB`, `512MiB`, `1.5 GiB`, `800M` or `1073741824` (bytes);
/// `K`, `M`, `G`, `T` are binary units, as in `--memory-budget`.
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let value: f64 = num.parse().map_err(|_| format!("{s:?} is not a size (such as 1GiB or 512MiB)"))?;
    let scale: u64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(format!("{s:?}: unknown unit {unit:?} (use KiB, MiB, GiB)")),
    };
    let bytes = value * scale as f64;
    if !bytes.is_finite() || bytes < 1.0 || bytes > (1u64 << 50) as f64 {
        return Err(format!("{s:?} is out of range"));
    }
    Ok(bytes as u64)
}

/// A flag a newer request raises to stop an older load at its next checkpoint.
#[derive(Clone, Debug, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A flag not raised.
    pub fn new() -> Cancel {
        Cancel::default()
    }

    /// Ask the load to stop.
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether it was asked to stop.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// A checkpoint: `Err(Cancelled)` once the load's flag is raised.
pub(super) fn checkpoint(opts: &LoadOptions) -> Result<(), EnvError> {
    match &opts.cancel {
        Some(c) if c.is_cancelled() => Err(EnvError::Cancelled),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!(parse_bytes("1GiB"), Ok(1 << 30));
        assert_eq!(parse_bytes("512 MiB"), Ok(512 << 20));
        assert_eq!(parse_bytes("1.5G"), Ok(3 << 29));
        assert_eq!(parse_bytes("4096"), Ok(4096));
        assert!(parse_bytes("lots").is_err());
        assert!(parse_bytes("1 parsec").is_err());
        assert!(parse_bytes("0").is_err());
        assert!(parse_bytes("NaN").is_err());
        assert_eq!(format_bytes(1 << 30), "1 GiB");
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
        assert_eq!(format_bytes(384 << 20), "384 MiB");
        assert_eq!(round_up_budget((1 << 30) + 1), 2 << 30);
    }
}
