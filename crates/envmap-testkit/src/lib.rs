//! envmap-testkit: what the envmap test suites share (never published).
//!
//! - [`place`]: the repository root, and whether this is CI.
//! - [`data`]: where the test data is (`tests/data`, in the repository, or wherever
//!   `ENVMAP_TEST_DATA` points).
//! - [`files`]: hostile files made to order (PNG headers promising absent pixels).
//! - [`skip`]: skipping a test *visibly*. libtest captures `eprintln!`, so a skip noted
//!   that way reads as a green `ok`; [`skip::skip`] writes past the capture, to the
//!   terminal, and to a list that `scripts/test.sh` prints at the end. Under CI a skip is
//!   a failure.
//! - [`snapshot`]: golden images compared with ꟻLIP, kept for a person to look at when
//!   they differ.
//! - [`thresholds`]: every ꟻLIP limit the suites use, named once, with why it is what it is.
//! - `strategies` (feature `strategies`): random valid scenes, cameras and environments
//!   for property tests, shared by the CPU and the GPU suites.
//! - `fuzz` (feature `fuzz`): the fuzz targets' bodies, run by `fuzz/` and replayed by
//!   envmap-core's regression test.

pub mod data;
pub mod files;
#[cfg(feature = "fuzz")]
pub mod fuzz;
pub mod place;
pub mod skip;
#[cfg(feature = "snapshot")]
pub mod snapshot;
#[cfg(feature = "strategies")]
pub mod strategies;
#[cfg(feature = "snapshot")]
pub mod thresholds;

pub use data::{data, data_dir};
pub use place::{in_ci, repo_root};
pub use skip::skip;
#[cfg(feature = "snapshot")]
pub use snapshot::{Agreement, Flip, Tolerance, check, flip};
