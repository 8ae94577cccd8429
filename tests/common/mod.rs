//! Shared by the integration tests: the `robotc` binary's runner and the list of examples.
// Each test file uses part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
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

/// Every example's `main.robo` (`examples/*/main.robo`), sorted.
pub fn examples() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut out: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("examples/ exists")
        .filter_map(|e| e.ok().map(|e| e.path().join("main.robo")))
        .filter(|p| p.exists())
        .collect();
    out.sort();
    out
}
