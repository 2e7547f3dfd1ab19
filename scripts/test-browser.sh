#!/usr/bin/env bash
# The browser test: checks that the committed WebAssembly module is what its sources build
# (scripts/build-wasm.sh --check), builds the native reference renderer and the litpipe binary,
# serves the page with `litpipe serve` (the binary copied into a temporary folder, with no
# checkout around it, so the page and module come from the binary alone), and runs
# web/test/browser.test.mjs (node --test) in headless Chromium through playwright-core. Installs Chromium (Debian's package) and
# playwright-core (into web/test/node_modules) when they are missing. Exits non-zero on failure.
#
#   scripts/test-browser.sh
#
# Leaves a screenshot of the page in target/browser-screenshot.png.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
started=$(date +%s)

# Chromium, from Debian.
if [ ! -x /usr/bin/chromium ]; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y chromium
fi

# playwright-core, from npm (the browser is Debian's, so no browser download).
if [ ! -f web/test/node_modules/playwright-core/package.json ]; then
    (cd web/test && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --no-audit --no-fund)
fi

# The module the page loads (committed; checked against its sources), the native renderer it
# is compared with, and the binary that serves it (target/debug/litpipe, which `make unit`
# builds with the test profile: a no-op here after it).
scripts/build-wasm.sh --check
cargo build --release -p litpipe-wasm --example native_ref
cargo test --workspace --no-run

# `litpipe serve` on a free port, run from a temporary folder outside the checkout.
RUN=$(mktemp -d)
mkdir "$RUN/bin" "$RUN/cwd"
cp "$CARGO_TARGET_DIR/debug/litpipe" "$RUN/bin/litpipe"
(cd "$RUN/cwd" && exec "$RUN/bin/litpipe" serve --port 0 >"$RUN/log" 2>&1) &
SERVER=$!
cleanup() {
    kill "$SERVER" 2>/dev/null || true
    wait "$SERVER" 2>/dev/null || true
    rm -rf "$RUN"
}
trap cleanup EXIT
URL=""
for _ in $(seq 100); do
    URL=$(grep -o 'http://127.0.0.1:[0-9]*/' "$RUN/log" 2>/dev/null || true)
    [ -n "$URL" ] && break
    sleep 0.1
done
[ -n "$URL" ] || { echo "litpipe serve did not start: $(cat "$RUN/log")" >&2; exit 1; }
cmp <(curl -fsS "${URL}litpipe_wasm.wasm") web/litpipe_wasm.wasm

status=0
LITPIPE_URL="$URL" \
LITPIPE_NATIVE_REF="$CARGO_TARGET_DIR/release/examples/native_ref" \
LITPIPE_SCREENSHOT="$ROOT/target/browser-screenshot.png" \
    node --test --test-reporter=spec web/test/browser.test.mjs || status=$?

echo "browser test: $([ "$status" -eq 0 ] && echo passed || echo FAILED) in $(( $(date +%s) - started )) s"
exit "$status"
