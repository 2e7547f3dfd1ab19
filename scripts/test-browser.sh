#!/usr/bin/env bash
# The browser test: builds the WebAssembly module and the native reference renderer, serves
# web/ on a free port of 127.0.0.1, and runs web/test/browser.test.mjs (node --test) in
# headless Chromium through playwright-core. Installs Chromium (Debian's package) and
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

# The module the page loads and the native renderer it is compared with.
scripts/build-wasm.sh
cargo build --release -p litpipe-wasm --example native_ref

# A static server on a free port.
PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
SERVER_LOG=$(mktemp)
python3 -m http.server --directory web --bind 127.0.0.1 "$PORT" >"$SERVER_LOG" 2>&1 &
SERVER=$!
cleanup() {
    kill "$SERVER" 2>/dev/null || true
    wait "$SERVER" 2>/dev/null || true
    rm -f "$SERVER_LOG"
}
trap cleanup EXIT
for _ in $(seq 50); do
    curl -fsS -o /dev/null "http://127.0.0.1:$PORT/index.html" 2>/dev/null && break
    sleep 0.1
done

status=0
LITPIPE_URL="http://127.0.0.1:$PORT/" \
LITPIPE_NATIVE_REF="$CARGO_TARGET_DIR/release/examples/native_ref" \
LITPIPE_SCREENSHOT="$ROOT/target/browser-screenshot.png" \
    node --test --test-reporter=spec web/test/browser.test.mjs || status=$?

echo "browser test: $([ "$status" -eq 0 ] && echo passed || echo FAILED) in $(( $(date +%s) - started )) s"
exit "$status"
