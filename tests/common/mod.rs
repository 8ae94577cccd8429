//! Shared by the integration tests that run the `robotc` binary.

use std::process::Command;

/// Runs the `robotc` binary in the repository root, without colour.
pub fn robotc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_robotc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .output()
        .expect("the binary runs")
}
