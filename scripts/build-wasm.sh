#!/usr/bin/env bash
# Builds the browser page's WebAssembly module (crates/litpipe-wasm) into web/litpipe_wasm.wasm.
#
#   scripts/build-wasm.sh
#   python3 -m http.server --directory web 8123 --bind 127.0.0.1   # then open http://127.0.0.1:8123/
#
# The workspace's release profile is tightened for the module through Cargo's environment
# (the profile itself lives in the workspace Cargo.toml): opt-level 3, fat LTO, one codegen
# unit, no debug info, panics abort; and WebAssembly SIMD (simd128, in every current browser).
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"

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
RUSTFLAGS="${RUSTFLAGS:-} -C target-feature=+simd128" \
    cargo build --release --target wasm32-unknown-unknown -p litpipe-wasm

cp "$CARGO_TARGET_DIR/wasm32-unknown-unknown/release/litpipe_wasm.wasm" web/litpipe_wasm.wasm
echo "web/litpipe_wasm.wasm: $(wc -c <web/litpipe_wasm.wasm) bytes"
