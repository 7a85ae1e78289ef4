//! Helpers shared by the test crates of the workspace (each includes this module with
//! `#[path]`): where the shared test data is, and golden-image checks.

#![allow(dead_code)]

pub mod snapshot;
pub mod testdata;
