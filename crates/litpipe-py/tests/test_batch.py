"""litpipe.batch: the local backend (the Rust engine in-process) gives the CLI's files byte
for byte, reports bad inputs as rows, and the Ray backend (Ray Data on a local Ray instance
with two CPUs, started once for this module) gives the same files as the local backend."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

import litpipe

SETTINGS = dict(views="sphere:3", aovs=["depth", "normal"], width=48, height=40, alpha=True)


def tree(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def without_seconds(rows):
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def results(out: Path):
    return [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def inputs(real_meshes: Path, tmp_path_factory) -> list:
    bad = tmp_path_factory.mktemp("bad") / "broken.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    return [
        str(real_meshes / "ply/suzanne.ply"),
        str(real_meshes / "glb/Duck.glb"),
        str(bad),
        str(real_meshes / "stl/Spider_binary.stl"),
        str(real_meshes / "missing.obj"),
        str(real_meshes / "obj/fuze/fuze.obj"),
    ]


@pytest.fixture(scope="module")
def local(inputs, tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    rows = litpipe.batch(inputs, out, workers=2, **SETTINGS)
    return out, rows


def test_rows_and_files(local, inputs):
    out, rows = local
    assert [r["input"] for r in rows] == inputs
    assert [r["status"] for r in rows] == ["ok", "ok", "error", "ok", "error", "ok"]
    assert "broken.ply" in rows[2]["error"] and "no such file" in rows[4]["error"]
    assert [r["views"] for r in rows] == [3, 3, 0, 3, 0, 3]
    assert without_seconds(results(out)) == without_seconds(rows)
    files = tree(out)
    assert len(files) == 4 * (3 * 3 + 1) + 1
    assert files["suzanne/002-normal.exr"][:4] == b"\x76\x2f\x31\x01"  # the EXR magic number
    t = json.loads(files["Duck/transforms.json"])
    assert [f["file_path"] for f in t["frames"]] == ["000.png", "001.png", "002.png"]


def test_the_same_files_as_the_cli_and_for_one_worker(local, inputs, cli, tmp_path):
    out, _ = local
    subprocess.run(
        [str(cli), "batch", *inputs, "-o", str(tmp_path / "cli"), "--views", "sphere:3", "--aov",
         "depth,normal", "--width", "48", "--height", "40", "--alpha", "--quiet"],
        check=False,
    )
    one = tmp_path / "one"
    litpipe.batch(inputs, one, workers=1, **SETTINGS)
    for other in (tmp_path / "cli", one):
        a, b = tree(out), tree(other)
        ra, rb = a.pop("results.jsonl"), b.pop("results.jsonl")
        assert a.keys() == b.keys()
        assert [k for k in a if a[k] != b[k]] == []
        rows = lambda t: without_seconds([json.loads(line) for line in t.decode().splitlines()])
        assert rows(ra) == rows(rb)


def test_a_rerun_skips_complete_inputs(local, inputs):
    out, _ = local
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*.png")}
    rows = litpipe.batch(inputs, out, workers=2, **SETTINGS)
    assert [r["seconds"] for r in rows if r["status"] == "ok"] == [0, 0, 0, 0]
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.png")} == before


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="views="):
        litpipe.batch([], "x", views="cube:3")
    with pytest.raises(ValueError, match="unknown batch output"):
        litpipe.batch([], "x", aovs=["albedo"])
    with pytest.raises(ValueError, match="backend"):
        litpipe.batch([], "x", backend="dask")


@pytest.fixture(scope="module")
def ray_instance():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def test_ray_backend_writes_the_local_backends_bytes(ray_instance, local, inputs, tmp_path):
    out, rows = local
    ray_out = tmp_path / "ray"
    ray_rows = litpipe.batch(inputs, ray_out, workers=2, backend="ray", batch_size=2, **SETTINGS)
    assert without_seconds(ray_rows) == without_seconds(rows)
    a, b = tree(out), tree(ray_out)
    ra, rb = a.pop("results.jsonl"), b.pop("results.jsonl")
    assert a.keys() == b.keys()
    assert [k for k in a if a[k] != b[k]] == []
    assert without_seconds(results(ray_out)) == without_seconds(results(out))
