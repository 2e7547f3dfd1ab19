#!/usr/bin/env bash
# Builds the litpipe Python package and runs its tests (crates/litpipe-py/tests).
#
# Needs only the Rust toolchain and Python >= 3.9 (python3, or $PYTHON): it creates a venv at
# <target>/py-venv, where <target> is $CARGO_TARGET_DIR if set and the workspace's target/
# otherwise; pip installs maturin, numpy, pytest, trimesh, meshio, pillow and ray[data] (the
# batch tests run the Ray backend on a local Ray instance; Ray has wheels for Python >= 3.10),
# matplotlib if it can; builds the CLI (its renders are the reference the tests compare against); installs the
# package with `pip install ./crates/litpipe-py`; and runs pytest. Exits non-zero on failure.
#
# No test may skip: LITPIPE_NO_SKIP=1 makes crates/litpipe-py/tests/conftest.py report a skip
# (a missing trimesh, meshio or the real mesh files in ../shared/data/real-meshes) as a
# failure, so the interop tests always run. The one exception is matplotlib, which pip cannot
# install everywhere: when it fails to install, the script says so and sets
# LITPIPE_ALLOW_SKIP=matplotlib, and only the part of the test that plots with it is skipped.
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
# What the tests import, pinned loosely (a new major version is a deliberate upgrade).
"$PY" -m pip install --quiet "maturin>=1.9.4,<2" "numpy>=1.23" "pytest>=7" \
    "trimesh>=4,<6" "meshio>=5.3,<6" "pillow>=9" "ray[data]>=2.40,<3"
export LITPIPE_NO_SKIP=1
export LITPIPE_ALLOW_SKIP=""
if ! "$PY" -m pip install --quiet "matplotlib>=3.5,<4"; then
    echo "test-python.sh: WARNING: matplotlib could not be installed; the matplotlib part of" \
        "test_jupyter_pillow_and_matplotlib is skipped (the only skip allowed)" >&2
    export LITPIPE_ALLOW_SKIP=matplotlib
fi

step "cargo build --release -p litpipe-cli"
cargo build --release -p litpipe-cli
export LITPIPE_CLI="$TARGET/release/litpipe"

step "pip install ./crates/litpipe-py"
# In-tree build by maturin (release profile), using the venv's maturin instead of fetching one.
"$PY" -m pip install --quiet --no-build-isolation --force-reinstall --no-deps ./crates/litpipe-py

step "pytest crates/litpipe-py/tests"
status=0
# -rs lists the reason of every skip; with LITPIPE_NO_SKIP=1 a skip fails the run anyway.
"$PY" -m pytest -rs crates/litpipe-py/tests "$@" || status=$?

printf '\n== test-python.sh finished in %ds with status %d\n' "$((SECONDS - start))" "$status"
exit "$status"
