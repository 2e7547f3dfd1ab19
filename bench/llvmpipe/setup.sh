#!/usr/bin/env bash
# Installs what bench/llvmpipe/compare.py needs on a fresh Debian (bookworm) machine, as root:
# Mesa's EGL and its llvmpipe driver (software OpenGL, no GPU, no display), Python's venv and
# Node's npm (for the Stanford bunny package), and a Python venv at target/bench-venv with
# moderngl, numpy, pillow, trimesh and matplotlib (the chart), and pyrender and ray[data] for
# bench/batch/run.sh. Safe to run again: it installs only what is missing.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="$root/target/bench-venv"

# Debian package names (checked with apt-cache policy on bookworm):
#   libegl1          the vendor-neutral EGL loader (libglvnd)
#   libegl-mesa0     Mesa's EGL vendor library (surfaceless platform)
#   libgl1-mesa-dri  Mesa's DRI drivers, among them llvmpipe (swrast_dri.so)
#   libgl1           the vendor-neutral libGL that moderngl's loader opens
#   python3-venv     python3 -m venv
#   npm              fetches the `bunny` package (the Stanford bunny's positions and cells)
packages=(libegl1 libegl-mesa0 libgl1-mesa-dri libgl1)
# python3-venv only when the python3 on the PATH cannot make a venv with pip by itself.
command -v python3 >/dev/null 2>&1 && python3 -c "import venv, ensurepip" 2>/dev/null ||
    packages+=(python3 python3-venv)
# npm only when there is none on the PATH already (e.g. Node from another source).
command -v npm >/dev/null 2>&1 || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if [ "${#missing[@]}" -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ]; then
        echo "setup.sh: run as root to install: ${missing[*]}" >&2
        exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update
    apt-get install -y --no-install-recommends "${missing[@]}"
fi

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
if ! "$venv/bin/python" -c "import moderngl, numpy, PIL, trimesh, matplotlib, pyrender, ray.data" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet --upgrade pip
    "$venv/bin/python" -m pip install --quiet moderngl numpy pillow trimesh matplotlib pyrender "ray[data]>=2.40,<3" "maturin>=1.9.4,<2"
fi

# The Stanford bunny (npm package `bunny`: 3,674 triangles, positions and cells as JSON-like JS).
# Installed under target/ (ignored by git), not into the source tree.
npm_dir="$root/target/bench-npm"
if [ ! -f "$npm_dir/node_modules/bunny/index.js" ]; then
    mkdir -p "$npm_dir"
    npm install --silent --no-save --no-package-lock --prefix "$npm_dir" bunny@1.0.1
fi

"$venv/bin/python" - <<'PY'
import moderngl, numpy, PIL, trimesh, matplotlib
print("bench venv ready: moderngl", moderngl.__version__, "numpy", numpy.__version__,
      "pillow", PIL.__version__, "trimesh", trimesh.__version__, "matplotlib", matplotlib.__version__)
PY
