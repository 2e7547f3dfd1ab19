"""The batch benchmark: see run.sh. Prints a Markdown table and writes the raw times to
target/bench-batch-last.json."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

VIEWS, SIZE = 12, 512
TRIANGLES = [10_000, 25_000, 50_000, 100_000, 10_000, 25_000, 50_000, 100_000]


def bumpy_mesh(triangles: int, seed: int):
    """A closed bumpy sphere of about `triangles` triangles (a UV grid, two triangles a cell)."""
    import trimesh

    rows = int(round((triangles / 4) ** 0.5))
    cols = triangles // (2 * rows)
    v = np.linspace(0.02, np.pi - 0.02, rows + 1)
    u = np.linspace(0, 2 * np.pi, cols, endpoint=False)
    vv, uu = np.meshgrid(v, u, indexing="ij")
    rng = np.random.default_rng(seed)
    k = rng.integers(3, 9, size=2)
    r = 1 + 0.15 * np.sin(k[0] * uu) * np.sin(k[1] * vv)
    pts = np.stack([r * np.sin(vv) * np.cos(uu), r * np.cos(vv), r * np.sin(vv) * np.sin(uu)], -1).reshape(-1, 3)
    faces = []
    for i in range(rows):
        for j in range(cols):
            a, b = i * cols + j, i * cols + (j + 1) % cols
            c, d = a + cols, b + cols
            faces += [[a, c, b], [b, c, d]]
    return trimesh.Trimesh(pts, np.array(faces), process=False)


def look_at(eye, target, up=(0.0, 1.0, 0.0)):
    f = np.asarray(target) - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, u, -f, eye
    return m


def run_pyrender(meshes, out: Path) -> dict:
    """The same work with pyrender: load, 12 orbit views at 512x512, RGBA PNG, depth and
    normals (a second pass with a normal-colouring mesh, the usual way), written."""
    import pyrender
    import trimesh
    from PIL import Image

    t = {"load": 0.0, "render": 0.0, "encode": 0.0, "write": 0.0}
    start = time.perf_counter()
    renderer = pyrender.OffscreenRenderer(SIZE, SIZE)
    for path in meshes:
        t0 = time.perf_counter()
        tm = trimesh.load(path, process=False)
        centre = tm.bounds.mean(0)
        radius = np.linalg.norm(tm.vertices - centre, axis=1).max()
        lit = pyrender.Mesh.from_trimesh(tm, smooth=True)
        normal_colours = ((tm.vertex_normals * 0.5 + 0.5) * 255).astype(np.uint8)
        nm = tm.copy()
        nm.visual = trimesh.visual.ColorVisuals(nm, vertex_colors=normal_colours)
        flat = pyrender.Mesh.from_trimesh(nm, smooth=True)
        t["load"] += time.perf_counter() - t0
        folder = out / Path(path).stem
        folder.mkdir(parents=True)
        for k in range(VIEWS):
            az = 2 * np.pi * k / VIEWS
            el = np.radians(20)
            d = 1.08 * radius / np.sin(np.radians(17.5))
            eye = centre + d * np.array([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
            pose = look_at(eye, centre)
            t0 = time.perf_counter()
            scene = pyrender.Scene(ambient_light=[0.35] * 3, bg_color=[0, 0, 0, 0])
            scene.add(lit)
            scene.add(pyrender.PerspectiveCamera(yfov=np.radians(35), znear=d - 1.5 * radius, zfar=d + 1.5 * radius), pose=pose)
            scene.add(pyrender.DirectionalLight(intensity=3.0), pose=pose)
            rgba, depth = renderer.render(scene, flags=pyrender.RenderFlags.RGBA)
            scene_n = pyrender.Scene(ambient_light=[1.0] * 3, bg_color=[0, 0, 0, 0])
            scene_n.add(flat)
            scene_n.add(pyrender.PerspectiveCamera(yfov=np.radians(35), znear=d - 1.5 * radius, zfar=d + 1.5 * radius), pose=pose)
            normals, _ = renderer.render(scene_n, flags=pyrender.RenderFlags.FLAT)
            t["render"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            png = Image.fromarray(rgba)
            t["encode"] += time.perf_counter() - t0
            t0 = time.perf_counter()
            png.save(folder / f"{k:03}.png", compress_level=1)
            np.save(folder / f"{k:03}-depth.npy", depth.astype(np.float32))
            np.save(folder / f"{k:03}-normal.npy", normals)
            t["write"] += time.perf_counter() - t0
    renderer.delete()
    t["wall"] = time.perf_counter() - start
    return t


def run_cli(cli, meshes, out: Path) -> dict:
    start = time.perf_counter()
    p = subprocess.run(
        [cli, "batch", *map(str, meshes), "-o", str(out), "--views", f"orbit:{VIEWS}", "--aov", "depth,normal",
         "--alpha", "--samples", "1", "--width", str(SIZE), "--height", str(SIZE), "--workers", "2", "--quiet", "--timings"],
        check=True, capture_output=True, text=True,
    )
    wall = time.perf_counter() - start
    t = json.loads(p.stdout)
    return {"load": t["load_seconds"], "render": t["render_seconds"], "encode": t["encode_seconds"],
            "write": t["write_seconds"], "wall": wall}


def run_ray(meshes, out: Path, workers: int) -> dict:
    import litpipe

    start = time.perf_counter()
    rows = litpipe.batch([str(m) for m in meshes], out, views=f"orbit:{VIEWS}", aovs=["depth", "normal"],
                         alpha=True, samples=1, width=SIZE, height=SIZE, workers=workers, backend="ray")
    assert all(r["status"] == "ok" for r in rows), rows
    return {"wall": time.perf_counter() - start}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-ray", action="store_true")
    ap.add_argument("--ray-repeat", type=int, default=3,
                    help="the Ray runs render the meshes this many times (actor start-up amortised)")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="litpipe-batch-bench-"))
    meshes = []
    for i, n in enumerate(TRIANGLES):
        path = work / f"mesh{i}-{n // 1000}k.ply"
        bumpy_mesh(n, i).export(path)
        meshes.append(path)
    views = VIEWS * len(meshes)
    runs: dict = {"litpipe": [], "pyrender": [], "ray1": [], "ray2": []}
    for r in range(args.rounds):
        for name in ("litpipe", "pyrender"):
            out = work / f"{name}-{r}"
            runs[name].append(run_cli(args.cli, meshes, out) if name == "litpipe" else run_pyrender(meshes, out))
            shutil.rmtree(out)
            print(name, r, runs[name][-1], file=sys.stderr)
    if not args.no_ray:
        import ray

        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        run_ray(meshes[:2], work / "ray-warm", 2)
        for r in range(args.rounds):
            for w in (1, 2):
                out = work / f"ray{w}-{r}"
                runs[f"ray{w}"].append(run_ray(meshes * args.ray_repeat, out, w))
                shutil.rmtree(out)
                print(f"ray{w}", r, runs[f"ray{w}"][-1], file=sys.stderr)
        ray.shutdown()
    med = {k: {s: statistics.median(x[s] for x in v) for s in v[0]} for k, v in runs.items() if v}
    print(f"| run | views/s (median of {args.rounds}) | wall s | load s | render s | encode s | write s |")
    print("|---|---|---|---|---|---|---|")
    for k, m in med.items():
        cols = " | ".join(f"{m[s]:.2f}" if s in m else "-" for s in ("load", "render", "encode", "write"))
        n = views * (args.ray_repeat if k.startswith("ray") else 1)
        print(f"| {k} | {n / m['wall']:.1f} | {m['wall']:.2f} | {cols} |")
    ratio = med["pyrender"]["wall"] / med["litpipe"]["wall"]
    print(f"\nlitpipe / pyrender views per second: {ratio:.1f}x")
    if "ray2" in med:
        print(f"Ray 2 workers / 1 worker: {med['ray1']['wall'] / med['ray2']['wall']:.2f}x")
    Path(__file__).resolve().parents[2].joinpath("target", "bench-batch-last.json").write_text(json.dumps({"views": views, "runs": runs}, indent=1))
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
