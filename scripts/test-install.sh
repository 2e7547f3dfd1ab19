#!/usr/bin/env bash
# The installed binary serves the page with no checkout: `cargo install --path
# crates/litpipe-cli --root TMP`, then `TMP/bin/litpipe serve` started in another temporary
# folder, and the page's files and module fetched from it and compared with web/.
#
#   scripts/test-install.sh
#
# A full release build of the CLI (several minutes on 2 cores from a cold target folder), so it
# is run by hand, not by `make test`; there tests/serve.rs runs the built binary from a
# temporary folder with no checkout around it, which proves the same embedding.
# CARGO_TARGET_DIR (default target/) is shared with the other builds.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target}"
TMP=$(mktemp -d)
SERVER=""
cleanup() {
    if [ -n "$SERVER" ]; then
        kill "$SERVER" 2>/dev/null || true
        wait "$SERVER" 2>/dev/null || true
    fi
    rm -rf "$TMP"
}
trap cleanup EXIT
started=$(date +%s)
cargo install --locked --path crates/litpipe-cli --root "$TMP/root"
mkdir "$TMP/cwd"
(cd "$TMP/cwd" && exec "$TMP/root/bin/litpipe" serve --port 0 >"$TMP/log" 2>&1) &
SERVER=$!
URL=""
for _ in $(seq 100); do
    URL=$(grep -o 'http://127.0.0.1:[0-9]*/' "$TMP/log" 2>/dev/null || true)
    [ -n "$URL" ] && break
    sleep 0.1
done
[ -n "$URL" ] || { echo "the installed litpipe did not start: $(cat "$TMP/log")" >&2; exit 1; }
failed=0
for f in index.html main.js worker.js style.css litpipe_wasm.wasm; do
    if cmp -s <(curl -fsS "$URL$f") "web/$f"; then
        echo "ok: $URL$f is web/$f"
    else
        echo "FAILED: $URL$f differs from web/$f" >&2
        failed=1
    fi
done
cmp -s <(curl -fsS "$URL") web/index.html || { echo "FAILED: $URL is not index.html" >&2; failed=1; }
echo "install test: $([ $failed -eq 0 ] && echo passed || echo FAILED) in $(( $(date +%s) - started )) s"
exit $failed
