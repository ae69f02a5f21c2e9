//! Workspace-level integration tests; see the `[[test]]` targets in Cargo.toml.
//!
//! This library holds the helpers the test files share.

use std::path::PathBuf;

use clap::Parser;
use mre_sim::cli::{dispatch, Cli};

/// A fresh (removed if present, not created) directory under the system temp dir, unique to
/// this test process and `name`.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mre-tests-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `mre-sim` with `args` (without the program name) in this process.
pub fn run_cli(args: &[&str]) -> anyhow::Result<()> {
    let mut v = vec!["mre-sim"];
    v.extend_from_slice(args);
    dispatch(Cli::try_parse_from(v)?)
}
