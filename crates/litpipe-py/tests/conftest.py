"""Shared fixtures: the repository, its scenes, the real mesh files beside the checkout and the
CLI binary the renders are compared to; and LITPIPE_NO_SKIP.

With ``LITPIPE_NO_SKIP=1`` (scripts/test-python.sh sets it) a skipped test, or a test module
skipped at collection (``pytest.importorskip`` of trimesh or meshio), is reported as a
failure, so that interop is always tested. ``LITPIPE_ALLOW_SKIP`` names modules (comma
separated) whose absence may still skip a test: the script sets it to ``matplotlib`` only
when pip could not install matplotlib, and says so.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
SCENES = ROOT / "scenes"
# Real mesh files from public repositories, in the folder beside the repository checkout (see
# its MANIFEST.md); they are not copied into the repository.
REAL_MESHES = ROOT / ".." / "shared" / "data" / "real-meshes"


def _skip_allowed(reason: str) -> bool:
    if os.environ.get("LITPIPE_NO_SKIP") != "1":
        return True
    allowed = [m.strip() for m in os.environ.get("LITPIPE_ALLOW_SKIP", "").split(",") if m.strip()]
    return any(f"could not import '{m}'" in reason for m in allowed)


def _skip_reason(longrepr) -> str:
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        return str(longrepr[2])
    return str(longrepr)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.skipped and not hasattr(report, "wasxfail"):
        reason = _skip_reason(report.longrepr)
        if not _skip_allowed(reason):
            report.outcome = "failed"
            report.longrepr = f"skipped with LITPIPE_NO_SKIP=1, which makes skips failures: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    report = outcome.get_result()
    if report.skipped:
        reason = _skip_reason(report.longrepr)
        if not _skip_allowed(reason):
            report.outcome = "failed"
            report.longrepr = f"{collector.nodeid} skipped with LITPIPE_NO_SKIP=1, which makes skips failures: {reason}"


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


@pytest.fixture(scope="session")
def real_meshes() -> Path:
    """The real mesh files (``../shared/data/real-meshes`` from the repository root)."""
    if not (REAL_MESHES / "MANIFEST.md").exists():
        pytest.skip(f"the real mesh files are not at {REAL_MESHES.resolve()}")
    return REAL_MESHES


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
