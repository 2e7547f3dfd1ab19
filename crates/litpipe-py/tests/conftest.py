"""Shared fixtures: the repository, its scenes and the CLI binary the renders are compared to."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
SCENES = ROOT / "scenes"


def find_cli() -> Path | None:
    """The `litpipe` binary: $LITPIPE_CLI (set by scripts/test-python.sh), else a release or
    debug build in $CARGO_TARGET_DIR or target/, else one on PATH."""
    env = os.environ.get("LITPIPE_CLI")
    if env:
        return Path(env)
    targets = [Path(os.environ["CARGO_TARGET_DIR"])] if "CARGO_TARGET_DIR" in os.environ else []
    targets.append(ROOT / "target")
    for t in targets:
        for profile in ("release", "debug"):
            p = t / profile / "litpipe"
            if p.exists():
                return p
    found = shutil.which("litpipe")
    return Path(found) if found else None


@pytest.fixture(scope="session")
def cli() -> Path:
    path = find_cli()
    if path is None:
        pytest.fail("the litpipe CLI was not found: build it (cargo build --release -p litpipe-cli) or set LITPIPE_CLI")
    if not path.exists():
        pytest.fail(f"LITPIPE_CLI={path} does not exist")
    return path


def run_cli(cli: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], capture_output=True, text=True, check=check)


def read_png(path: Path) -> np.ndarray:
    """A PNG decoded with Pillow as an (H, W, 3) uint8 array."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


@pytest.fixture(scope="session")
def scenes() -> Path:
    return SCENES


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


# A small OBJ with vertex normals (a square pyramid), used by several tests.
PYRAMID_OBJ = """\
# a square pyramid
v -1 0 -1
v 1 0 -1
v 1 0 1
v -1 0 1
v 0 1.5 0
f 1 2 3 4
f 4 3 5
f 3 2 5
f 2 1 5
f 1 4 5
"""


@pytest.fixture
def pyramid_obj(tmp_path: Path) -> Path:
    p = tmp_path / "pyramid.obj"
    p.write_text(PYRAMID_OBJ)
    return p
