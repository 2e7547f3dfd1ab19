#!/usr/bin/env python3
"""Mesh loading, litpipe against trimesh, side by side on the same 1M-triangle files.

Writes a UV sphere of about a million triangles, with vertex colours, as binary PLY, binary
STL, GLB and OBJ (trimesh writes them), then times loading each file in a fresh process:
`litpipe mesh info FILE` (its `load_seconds`, the file read from disk and decoded) and
`trimesh.load(FILE, process=False)` (timed around the call alone, after the import), and
each process's peak resident memory over what it had before the load (VmHWM). Prints a
Markdown table with medians of --rounds runs, alternating the two tools, and writes the
JSON beside the files.

    python3 -m venv target/bench-venv && target/bench-venv/bin/pip install trimesh numpy
    cargo build --release
    target/bench-venv/bin/python bench/formats/compare.py [--rounds 5] [--dir target/formats-bench]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

TRIMESH_CHILD = r"""
import json, sys, time, resource
import trimesh
def hwm():
    for line in open('/proc/self/status'):
        if line.startswith('VmHWM:'):
            return int(line.split()[1]) * 1024
before = hwm()
t = time.perf_counter()
m = trimesh.load(sys.argv[1], process=False, force='mesh')
seconds = time.perf_counter() - t
print(json.dumps({'seconds': seconds, 'peak': hwm(), 'before': before,
                  'triangles': len(m.faces), 'vertices': len(m.vertices)}))
"""


def make_files(folder):
    import numpy as np
    import trimesh

    os.makedirs(folder, exist_ok=True)
    sphere = trimesh.creation.uv_sphere(radius=1.0, count=[500, 1000])
    colors = ((sphere.vertices * 0.5 + 0.5) * 255).astype(np.uint8)
    sphere.visual.vertex_colors = np.hstack([colors, np.full((len(colors), 1), 255, np.uint8)])
    paths = {}
    for name, ext in [("PLY (binary)", "ply"), ("STL (binary)", "stl"), ("GLB", "glb"), ("OBJ", "obj")]:
        path = os.path.join(folder, f"sphere-1m.{ext}")
        if not os.path.exists(path):
            if ext == "ply":
                sphere.export(path, encoding="binary")
            elif ext == "obj":
                sphere.export(path, include_color=True)
            else:
                sphere.export(path)
        paths[name] = path
    return paths, len(sphere.faces)


def litpipe_load(binary, path):
    out = subprocess.run([binary, "mesh", "info", path], check=True, capture_output=True, text=True)
    info = json.loads(out.stdout)
    return {
        "seconds": info["load_seconds"],
        "extra_bytes": info["peak_rss_bytes"] - info["peak_rss_before_bytes"],
        "decoded_bytes": info["decoded_bytes"],
        "triangles": info["triangles"],
    }


def trimesh_load(python, path):
    out = subprocess.run([python, "-c", TRIMESH_CHILD, path], check=True, capture_output=True, text=True)
    info = json.loads(out.stdout)
    return {"seconds": info["seconds"], "extra_bytes": info["peak"] - info["before"], "triangles": info["triangles"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--dir", default=os.path.join(ROOT, "target", "formats-bench"))
    parser.add_argument("--litpipe", default=os.path.join(ROOT, "target", "release", "litpipe"))
    args = parser.parse_args()
    paths, triangles = make_files(args.dir)
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    results = {}
    for name, path in paths.items():
        lp, tm = [], []
        for _ in range(args.rounds):
            lp.append(litpipe_load(args.litpipe, path))
            tm.append(trimesh_load(sys.executable, path))
        results[name] = {"litpipe": lp, "trimesh": tm, "bytes": os.path.getsize(path)}
    med = lambda runs, key: statistics.median(r[key] for r in runs)
    print(f"Loading a {triangles}-triangle sphere with vertex colours; commit {commit}, "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, median of {args.rounds} runs each.\n")
    print("| file | size | litpipe | trimesh (process=False) | speed-up | litpipe peak over decoded arrays | trimesh extra memory |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, r in results.items():
        l, t = med(r["litpipe"], "seconds"), med(r["trimesh"], "seconds")
        ratio = med(r["litpipe"], "extra_bytes") / r["litpipe"][0]["decoded_bytes"]
        print(f"| {name} | {r['bytes'] / 1e6:.1f} MB | {l * 1e3:.0f} ms | {t * 1e3:.0f} ms | {t / l:.2f}x | "
              f"{ratio:.2f}x | {med(r['trimesh'], 'extra_bytes') / 1e6:.0f} MB |")
    with open(os.path.join(args.dir, "results.json"), "w") as f:
        json.dump({"commit": commit, "triangles": triangles, "results": results}, f, indent=1)


if __name__ == "__main__":
    main()
