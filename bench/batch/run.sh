#!/usr/bin/env bash
# The batch benchmark (BENCHMARKS.md, "Batch rendering"): 12 views at 512x512 with RGBA,
# depth and normals written, for meshes of 10k-100k triangles; litpipe batch against pyrender
# on llvmpipe (EGL surfaceless) doing the same work in the same run, and the Ray backend with 1
# and 2 workers. Needs bench/llvmpipe/setup.sh once (Mesa, target/bench-venv with pyrender and
# Ray); builds the CLI and installs the Python package into that venv.
#
#   bench/batch/run.sh            # 3 rounds, alternating the tools
#   ROUNDS=5 bench/batch/run.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
venv="$root/target/bench-venv"
[ -x "$venv/bin/python" ] || { echo "run bench/llvmpipe/setup.sh first" >&2; exit 1; }
cargo build --release -p litpipe-cli
PATH="$venv/bin:$PATH" "$venv/bin/python" -m pip install --quiet --no-build-isolation --force-reinstall --no-deps ./crates/litpipe-py
export PYOPENGL_PLATFORM=egl
exec "$venv/bin/python" bench/batch/bench.py --cli "$root/target/release/litpipe" --rounds "${ROUNDS:-3}" "$@"
