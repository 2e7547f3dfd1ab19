//! afl target: the gltf reader (see `litpipe_fuzz::harness` for the input layout).

use litpipe_fuzz::harness::{Target, run};

#[global_allocator]
static ALLOC: litpipe_fuzz::cap::Cap = litpipe_fuzz::cap::Cap;

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let _ = run(Target::Gltf, data);
    });
}
