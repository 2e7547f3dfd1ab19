#!/usr/bin/env bash
# Builds the litpipe Python package and runs its tests (crates/litpipe-py/tests).
#
# Needs only the Rust toolchain and Python >= 3.9 (python3, or $PYTHON): it creates a venv at
# <target>/py-venv, where <target> is $CARGO_TARGET_DIR if set and the workspace's target/
# otherwise; pip installs maturin, numpy, pytest, trimesh, meshio and pillow (matplotlib if it
# can); builds the CLI (its renders are the reference the tests compare against); installs the
# package with `pip install ./crates/litpipe-py`; and runs pytest. Exits non-zero on failure.
#
#   scripts/test-python.sh            # everything
#   scripts/test-python.sh -k errors  # extra arguments go to pytest
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
start=$SECONDS

if ! command -v cargo >/dev/null && [ -f "$HOME/.cargo/env" ]; then . "$HOME/.cargo/env"; fi
command -v cargo >/dev/null || { echo "test-python.sh: cargo (the Rust toolchain) is required" >&2; exit 1; }

TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
PYTHON="${PYTHON:-python3}"
command -v "$PYTHON" >/dev/null || { echo "test-python.sh: $PYTHON is required" >&2; exit 1; }
VENV="$TARGET/py-venv"
PY="$VENV/bin/python"

step() { printf '\n== %s (%ds)\n' "$1" "$((SECONDS - start))"; }

step "venv at $VENV"
export PATH="$VENV/bin:$PATH"  # maturin, for the in-tree build below
if [ ! -x "$PY" ]; then
    mkdir -p "$TARGET"
    "$PYTHON" -m venv "$VENV"
fi
export PIP_DISABLE_PIP_VERSION_CHECK=1
"$PY" -m pip install --quiet "maturin>=1.9.4,<2" numpy pytest trimesh meshio pillow
"$PY" -m pip install --quiet matplotlib ||
    echo "test-python.sh: matplotlib could not be installed; its test will be skipped"

step "cargo build --release -p litpipe-cli"
cargo build --release -p litpipe-cli
export LITPIPE_CLI="$TARGET/release/litpipe"

step "pip install ./crates/litpipe-py"
# In-tree build by maturin (release profile), using the venv's maturin instead of fetching one.
"$PY" -m pip install --quiet --no-build-isolation --force-reinstall --no-deps ./crates/litpipe-py

step "pytest crates/litpipe-py/tests"
status=0
"$PY" -m pytest crates/litpipe-py/tests "$@" || status=$?

printf '\n== test-python.sh finished in %ds with status %d\n' "$((SECONDS - start))" "$status"
exit "$status"
