//! What the command-line test files share.

use std::path::Path;
use std::process::{Command, Output};

/// Runs the `litpipe` binary with `args` in `dir`.
pub fn litpipe(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_litpipe"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the litpipe binary runs")
}
