//! Helpers shared by the tests that run the `waymark` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `waymark ARGS` run in `dir`.
pub fn waymark(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_waymark")).current_dir(dir).args(args).output().unwrap()
}

/// An empty folder of its own for one test.
pub fn fresh(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("waymark-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
