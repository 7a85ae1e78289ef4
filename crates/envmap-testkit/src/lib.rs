//! envmap-testkit: what the envmap test suites share (never published).
//!
//! - [`data`]: where the test data is (`tests/data`, in the repository, or wherever
//!   `ENVMAP_TEST_DATA` points), and whether this is CI.
//! - [`files`]: hostile files made to order (PNG headers promising absent pixels).
//! - [`skip`]: skipping a test *visibly*. libtest captures `eprintln!`, so a skip noted
//!   that way reads as a green `ok`; [`skip::skip`] writes past the capture, to the
//!   terminal, and to a list that `scripts/test.sh` prints at the end. Under CI a skip is
//!   a failure.
//! - [`snapshot`]: golden images compared with ꟻLIP, kept for a person to look at when
//!   they differ.
//! - [`thresholds`]: every ꟻLIP limit the suites use, named once, with why it is what it is.

pub mod data;
pub mod files;
pub mod skip;
pub mod snapshot;
pub mod thresholds;

pub use data::{data, data_dir, in_ci, repo_root};
pub use skip::skip;
pub use snapshot::{Flip, Tolerance, check, flip};
