#!/usr/bin/env bash
# Builds the browser page's WebAssembly module (crates/litpipe-wasm) into web/litpipe_wasm.wasm,
# the file `litpipe serve` embeds (committed, so that building the CLI needs no wasm32 target).
#
#   scripts/build-wasm.sh           # rebuild web/litpipe_wasm.wasm (then commit it)
#   scripts/build-wasm.sh --check   # rebuild into target/ and compare with the committed file
#
# The build is reproducible: the same sources, Cargo.lock and rustc give the same bytes on any
# machine, in any folder, because the paths that panic messages carry are remapped
# (--remap-path-prefix: the checkout to `litpipe/`, Cargo's home to `cargo/`). `--check`
# (run by the browser test, so by `make test`) fails when the committed module is not the one
# its sources build, such as after an edit to crates/litpipe-wasm or litpipe-core without a
# rebuild, or with another rustc.
#
# The workspace's release profile is tightened for the module through Cargo's environment
# (the profile itself lives in the workspace Cargo.toml): opt-level 3, fat LTO, one codegen
# unit, no debug info, panics abort; and WebAssembly SIMD (simd128, in every current browser).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
CARGO_HOME_DIR="${CARGO_HOME:-$HOME/.cargo}"
check=false
[ "${1:-}" = "--check" ] && check=true

if command -v rustup >/dev/null; then
    rustup target list --installed | grep -qx wasm32-unknown-unknown \
        || rustup target add wasm32-unknown-unknown
fi

CARGO_PROFILE_RELEASE_OPT_LEVEL=3 \
CARGO_PROFILE_RELEASE_LTO=fat \
CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 \
CARGO_PROFILE_RELEASE_DEBUG=false \
CARGO_PROFILE_RELEASE_STRIP=true \
CARGO_PROFILE_RELEASE_PANIC=abort \
RUSTFLAGS="${RUSTFLAGS:-} -C target-feature=+simd128 --remap-path-prefix=$ROOT=litpipe --remap-path-prefix=$CARGO_HOME_DIR=cargo" \
    cargo build --locked --release --target wasm32-unknown-unknown -p litpipe-wasm

built="$CARGO_TARGET_DIR/wasm32-unknown-unknown/release/litpipe_wasm.wasm"
if $check; then
    if cmp -s "$built" web/litpipe_wasm.wasm; then
        echo "web/litpipe_wasm.wasm: matches its sources ($(wc -c <"$built") bytes, $(rustc -V))"
    else
        echo "web/litpipe_wasm.wasm does not match what its sources build with $(rustc -V)" \
             "($(wc -c <"$built") bytes built, $(wc -c <web/litpipe_wasm.wasm 2>/dev/null || echo no) committed):" \
             "run scripts/build-wasm.sh and commit web/litpipe_wasm.wasm" >&2
        exit 1
    fi
else
    cp "$built" web/litpipe_wasm.wasm
    echo "web/litpipe_wasm.wasm: $(wc -c <web/litpipe_wasm.wasm) bytes"
fi
