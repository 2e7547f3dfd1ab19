//! Fuzz targets for every reader of litpipe-io. The harness (`harness.rs`) is shared with the
//! bounded replay test `crates/litpipe-io/tests/fuzz_corpus.rs`, which includes it by path;
//! `cap.rs` is the allocation cap the afl binaries install.

pub mod cap;
pub mod harness;
