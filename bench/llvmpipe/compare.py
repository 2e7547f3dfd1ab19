#!/usr/bin/env python3
"""litpipe against Mesa's llvmpipe: the same scenes, the same machine, the same protocol.

For each case (a scene and a shading mode) this script

1. renders the scene through llvmpipe, the software OpenGL that headless users get: moderngl on
   an EGL surfaceless context, LP_NUM_THREADS=2, an RGBA8 colour + depth framebuffer at the
   scene's size, depth LESS, back-face culling, and shaders that implement the contract's
   illumination equation (docs/SCENE-FORMAT.md) in eye space for flat, Gouraud and Phong
   shading. A frame is clear + draw + glFinish; the time is the median of the timed frames after
   the warm-up frames;
2. runs `litpipe bench` on the same scene with 2 threads and with 1 thread (same frame counts),
   and `litpipe render` for the image;
3. compares the two images: the share of pixels whose largest channel difference is at most
   2/255, over the pixels that either renderer covers.

Both renderers read the same TOML scene: the GL side parses it with tomllib and rebuilds the
mesh itself (the UV sphere exactly as crates/litpipe-core/src/primitives/sphere.rs builds it,
or the OBJ file), with the plain mean of unit face normals ("average"), as litpipe does.

Flat shading on the GL side draws un-indexed triangles whose three vertices carry the face
normal and the centroid; the vertex shader evaluates the equation there into a `flat` varying
(the usual way to flat-shade in GL, and the only one that gives the contract's "equation at the
centroid with the face normal"). Gouraud and Phong draw the indexed mesh.

The machine is shared: before each measurement the script waits (--quiet-wait) for a second in
which other processes use almost no CPU, measures how many cores they kept busy meanwhile, and
repeats a disturbed measurement (--max-others, --retries, within --wait-budget); that load is
reported beside each row. Other virtual machines on the same host do not show in /proc/stat,
but they slow every core they share: around each measurement the script also times a fixed
job on every core (the host probe) and repeats a measurement whose probe ran more than
--max-host times slower than the fastest probe seen on this machine; that slowdown is reported
too. A burst that starts and ends between the probes shows inside the measurement instead: one
whose median frame is more than --max-spread times its fastest is repeated as well.

With --samples N (2, 4, 8 or 16; llvmpipe 22.3 has 4 only) both renderers multisample: the GL
side draws into a framebuffer of N-sample colour and depth renderbuffers and resolves it into a
single-sample one with glBlitFramebuffer (moderngl's copy_framebuffer) inside the timed frame,
as an application reading pixels back must; litpipe runs with `--samples N`. The 1-thread
column then gives way to litpipe's single-sample frame at 2 threads, and the table reports
litpipe's N-sample frame over its single-sample one against the goals for that. llvmpipe's
sample positions are Direct3D's mirrored in y, so edge pixels differ between the two images by
design; the agreement is still reported.

It prints a markdown table and writes it, with the machine and the raw numbers, to
target/bench-report.md and target/bench-report.json, and draws the ratios against their goals
as a chart (target/bench-ratios.png, or --chart; it needs matplotlib, which setup.sh installs).
Images go to target/bench-cases/.

    bash bench/llvmpipe/setup.sh
    target/bench-venv/bin/python bench/llvmpipe/compare.py            # the full run
    target/bench-venv/bin/python bench/llvmpipe/compare.py --quick    # a smoke test
    target/bench-venv/bin/python bench/llvmpipe/compare.py --samples 4  # multisampled
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import hashlib
import json
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
TARGET = ROOT / "target"
CASES_DIR = TARGET / "bench-cases"
BUNNY_JS = TARGET / "bench-npm" / "node_modules" / "bunny" / "index.js"
TOLERANCE = 2  # 1/255 steps
TICK = os.sysconf("SC_CLK_TCK")

# ---------------------------------------------------------------------------------------------
# The machine is shared: measure how busy it is besides us, and wait for a quiet moment


def busy_seconds() -> float:
    """CPU seconds all cores have spent busy since boot (/proc/stat)."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    idle = fields[3] + fields[4]  # idle + iowait
    return (sum(fields[:8]) - idle) / TICK


def own_seconds() -> float:
    """CPU seconds of this process (llvmpipe's threads included) and of its finished children."""
    import resource

    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


class Others:
    """Cores that other processes kept busy while the `with` block ran."""

    def __enter__(self):
        self.t, self.busy, self.own = time.perf_counter(), busy_seconds(), own_seconds()
        return self

    def __exit__(self, *exc):
        wall = time.perf_counter() - self.t
        other = (busy_seconds() - self.busy) - (own_seconds() - self.own)
        self.cores = max(0.0, other / wall) if wall > 0 else 0.0


_PROBE_DATA = bytes(256 * 1024)  # stays in a core's L2


def _probe_job() -> None:
    h = hashlib.sha256()
    for _ in range(48):
        h.update(_PROBE_DATA)  # hashlib releases the GIL for large buffers


def probe_seconds() -> float:
    """Wall time of a fixed compute-bound job run once on every CPU at the same time (SHA-256
    of a buffer in cache, one thread per CPU): about 10 ms here when the host is quiet."""
    threads = [threading.Thread(target=_probe_job) for _ in range(os.cpu_count() or 1)]
    t = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    return time.perf_counter() - t


class HostProbe:
    """How much slower than its best this machine runs the probe now. Other virtual machines on
    the host slow every core they share and do not show in /proc/stat; this does. The best
    is kept across runs in target/bench-probe.json, per CPU model, so that a run that starts
    disturbed still knows it is."""

    PATH = TARGET / "bench-probe.json"

    def __init__(self, cpu: str):
        self.cpu = cpu
        try:
            self.best = float(json.loads(self.PATH.read_text()).get(cpu, math.inf))
        except (OSError, ValueError, AttributeError):
            self.best = math.inf
        self.run_best = math.inf  # this run's fastest probe, for the report

    def seconds(self) -> float:
        """The fastest of three probes now (a probe lasts about 10 ms)."""
        t = min(probe_seconds() for _ in range(3))
        self.run_best = min(self.run_best, t)
        if t < self.best:
            self.best = t
            try:
                data = json.loads(self.PATH.read_text()) if self.PATH.exists() else {}
                data[self.cpu] = t
                self.PATH.write_text(json.dumps(data, indent=1) + "\n")
            except (OSError, ValueError):
                pass
        return t

    def slowdown(self) -> float:
        return self.seconds() / self.best


PROBE: HostProbe | None = None  # set in main()


def wait_quiet(limit_s: float, threshold: float = 0.15, host_threshold: float = 1.10) -> float:
    """Waits (at most limit_s) for a second in which other processes use < threshold cores and
    the host probe runs within host_threshold of its best; returns the last second's load."""
    deadline = time.time() + limit_s
    while True:
        with Others() as o:
            time.sleep(1.0)
        host_ok = PROBE is None or PROBE.slowdown() <= host_threshold
        if (o.cores < threshold and host_ok) or time.time() >= deadline:
            return o.cores

# ---------------------------------------------------------------------------------------------
# Cases and goals


@dataclasses.dataclass
class Case:
    name: str
    scene: Path
    modes: list[str]
    big: bool  # skipped by --quick
    goal_ratio: float  # llvmpipe ms / litpipe 2T ms that litpipe aims for
    goal_speedup: float | None  # litpipe 1T ms / 2T ms aimed for, where there is one
    goal_ratio_ms: float = 0.0  # with --samples > 1: llvmpipe ms / litpipe 2T ms aimed for
    goal_cost_ms: float | None = None  # with --samples > 1: litpipe's N-sample / 1-sample ms


def cases() -> list[Case]:
    bench = ROOT / "scenes" / "bench"
    bunny = CASES_DIR / "bunny-1m.toml"
    return [
        # The multisampled goals (issue 18): at 4x, 6x llvmpipe's speed on the 1M scenes and
        # 4x on the 1k-100k Phong scenes; litpipe's 4x frame at most 1.3x its 1x frame on the
        # 1M scenes and 1.7x on the 1k sphere.
        Case("sphere-1m", bench / "sphere-1m.toml", ["flat", "gouraud", "phong"], True, 4.0, 1.8,
             6.0, 1.3),
        Case("bunny-1m", bunny, ["flat", "gouraud", "phong"], True, 4.0, 1.8, 6.0, 1.3),
        Case("sphere-100k", bench / "sphere-100k.toml", ["phong"], False, 3.0, None, 4.0),
        Case("sphere-10k", bench / "sphere-10k.toml", ["phong"], False, 3.0, None, 4.0),
        Case("sphere-1k", bench / "sphere-1k.toml", ["phong", "flat"], False, 2.0, None, 4.0, 1.7),
    ]


# ---------------------------------------------------------------------------------------------
# The scene, as litpipe reads it (only what the benchmark scenes use; anything else is an error
# rather than a silently different picture)


def v3(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64).reshape(3)


@dataclasses.dataclass
class Light:
    kind: str
    position: np.ndarray | None
    direction: np.ndarray | None
    diffuse: np.ndarray
    specular: np.ndarray
    attenuation: np.ndarray
    cutoff: float
    exponent: float


@dataclasses.dataclass
class SceneDesc:
    path: Path
    width: int
    height: int
    shading: str
    background: np.ndarray
    specular: str  # "phong" | "blinn"
    viewer: str  # "local" | "infinite"
    attenuate_specular: bool
    eye: np.ndarray
    target: np.ndarray
    up: np.ndarray
    fov_y: float
    near: float
    far: float
    ambient: np.ndarray
    lights: list[Light]
    material: dict
    obj: dict


def load_scene(path: Path) -> SceneDesc:
    with open(path, "rb") as f:
        d = tomllib.load(f)
    r = d.get("render", {})
    unsupported = {
        "cull": ("back",),
        "two_sided": (False,),
        "interpolation": ("perspective",),
        "encoding": ("linear",),
    }
    for key, ok in unsupported.items():
        if key in r and r[key] not in ok:
            raise SystemExit(f"{path}: render.{key} = {r[key]!r} is not supported by the GL side")
    c = d.get("camera", {})
    if c.get("projection", "perspective") != "perspective":
        raise SystemExit(f"{path}: only perspective cameras are supported by the GL side")
    lights = []
    for l in d.get("lights", []):
        intensity = v3(l.get("intensity", [1.0, 1.0, 1.0]))
        lights.append(
            Light(
                kind=l["kind"],
                position=v3(l["position"]) if "position" in l else None,
                direction=v3(l["direction"]) if "direction" in l else None,
                diffuse=v3(l.get("diffuse", intensity)),
                specular=v3(l.get("specular", intensity)),
                attenuation=v3(l.get("attenuation", [1.0, 0.0, 0.0])),
                cutoff=float(l.get("cutoff", 30.0)),
                exponent=float(l.get("exponent", 0.0)),
            )
        )
    objects = d.get("objects", [])
    if len(objects) != 1:
        raise SystemExit(f"{path}: the GL side draws exactly one object")
    obj = objects[0]
    mats = d.get("materials", {})
    m = mats.get(obj.get("material", ""), {})
    color = m.get("color", [0.8, 0.8, 0.8])
    material = {
        "ambient_color": v3(m.get("ambient_color", color)),
        "diffuse_color": v3(m.get("diffuse_color", color)),
        "specular_color": v3(m.get("specular_color", [1.0, 1.0, 1.0])),
        "emission": v3(m.get("emission", [0.0, 0.0, 0.0])),
        "ka": float(m.get("ka", 0.1)),
        "kd": float(m.get("kd", 0.7)),
        "ks": float(m.get("ks", 0.5)),
        "shininess": float(m.get("shininess", 32.0)),
    }
    if obj.get("normals", "average") not in ("average", "file"):
        raise SystemExit(f"{path}: only normals = \"average\" is supported by the GL side")
    return SceneDesc(
        path=path,
        width=int(r.get("width", 640)),
        height=int(r.get("height", 480)),
        shading=r.get("shading", "phong"),
        background=v3(r.get("background", [0.0, 0.0, 0.0])),
        specular=r.get("specular", "phong"),
        viewer=r.get("viewer", "local"),
        attenuate_specular=bool(r.get("attenuate_specular", True)),
        eye=v3(c.get("eye", [0.0, 1.0, 5.0])),
        target=v3(c.get("target", [0.0, 0.0, 0.0])),
        up=v3(c.get("up", [0.0, 1.0, 0.0])),
        fov_y=float(c.get("fov_y", 45.0)),
        near=float(c.get("near", 0.1)),
        far=float(c.get("far", 100.0)),
        ambient=v3(d.get("ambient", {}).get("intensity", [0.0, 0.0, 0.0])),
        lights=lights,
        material=material,
        obj=obj,
    )


# ---------------------------------------------------------------------------------------------
# Matrices (glam's conventions: look_at_rh, perspective_rh_gl; row-major here)


def look_at_rh(eye, target, up) -> np.ndarray:
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[0, 3], m[1, 3], m[2, 3] = -s @ eye, -u @ eye, f @ eye
    return m


def perspective_rh_gl(fov_y_rad, aspect, near, far) -> np.ndarray:
    f = 1.0 / math.tan(0.5 * fov_y_rad)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def world_from_model(obj: dict) -> np.ndarray:
    """Scale, then rotate about x, then y, then z (degrees), then translate."""
    s = obj.get("scale", 1.0)
    s = v3([s, s, s] if isinstance(s, (int, float)) else s)
    rx, ry, rz = np.radians(v3(obj.get("rotate", [0.0, 0.0, 0.0])))

    def rot(axis, a):
        c, n = math.cos(a), math.sin(a)
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        r = np.identity(3)
        r[i, i], r[i, j], r[j, i], r[j, j] = c, -n, n, c
        return r

    m = np.identity(4)
    m[:3, :3] = rot(2, rz) @ rot(1, ry) @ rot(0, rx) @ np.diag(s)
    m[:3, 3] = v3(obj.get("translate", [0.0, 0.0, 0.0]))
    return m


# ---------------------------------------------------------------------------------------------
# Meshes


def uv_sphere(radius: float, segments: int, rings: int):
    """crates/litpipe-core/src/primitives/sphere.rs, in f32, vertex for vertex."""
    s, r = segments, rings
    pi, tau = np.float32(math.pi), np.float32(2.0 * math.pi)
    k = np.arange(1, r, dtype=np.float32)
    theta = pi * k / np.float32(r)
    sin_t, cos_t = np.sin(theta), np.cos(theta)
    j = np.arange(s, dtype=np.float32)
    phi = tau * j / np.float32(s)
    sin_p, cos_p = np.sin(phi), np.cos(phi)
    # around_y(phi) = (sin phi, 0, cos phi); unit = sin_theta * around_y + cos_theta * Y.
    ring = np.empty((r - 1, s, 3), dtype=np.float32)
    ring[:, :, 0] = sin_t[:, None] * sin_p[None, :]
    ring[:, :, 1] = cos_t[:, None]
    ring[:, :, 2] = sin_t[:, None] * cos_p[None, :]
    unit = np.concatenate(
        [np.array([[0, 1, 0]], np.float32), ring.reshape(-1, 3), np.array([[0, -1, 0]], np.float32)]
    )
    south = len(unit) - 1

    def v(kk, jj):
        return 1 + (kk - 1) * s + jj % s

    jj = np.arange(s)
    tris = [np.stack([np.zeros(s, int), v(1, jj), v(1, jj + 1)], 1)]
    kk, jg = np.meshgrid(np.arange(1, r - 1), jj, indexing="ij")
    kk, jg = kk.ravel(), jg.ravel()
    a, b, c, d = v(kk, jg), v(kk + 1, jg), v(kk + 1, jg + 1), v(kk, jg + 1)
    quads = np.stack([np.stack([a, b, c], 1), np.stack([a, c, d], 1)], 1).reshape(-1, 3)
    tris.append(quads)
    tris.append(np.stack([v(r - 1, jj), np.full(s, south), v(r - 1, jj + 1)], 1))
    triangles = np.concatenate(tris).astype(np.uint32)
    positions = (np.float32(radius) * unit).astype(np.float32)
    # `assemble` drops triangles whose cross product is exactly zero.
    p = positions[triangles]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    triangles = triangles[np.any(cross != 0, axis=1)]
    return positions, triangles


def average_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """The plain mean of the unit normals of the incident faces, renormalised."""
    p = positions.astype(np.float64)[triangles]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    unit = np.divide(cross, length, out=np.zeros_like(cross), where=length > 0)
    acc = np.zeros((len(positions), 3))
    for k in range(3):
        np.add.at(acc, triangles[:, k], unit)
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    return np.divide(acc, length, out=np.zeros_like(acc), where=length > 0).astype(np.float32)


def load_obj(path: Path):
    """Triangles with vertex indices only (what write_obj writes)."""
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("v "):
                v.append(line.split()[1:4])
            elif line.startswith("f "):
                idx = [int(t.split("/")[0]) for t in line.split()[1:]]
                for i in range(1, len(idx) - 1):
                    f.append((idx[0], idx[i], idx[i + 1]))
    positions = np.array(v, dtype=np.float32)
    triangles = np.array(f, dtype=np.int64)
    triangles = np.where(triangles > 0, triangles - 1, triangles + len(positions))
    return positions, triangles.astype(np.uint32)


def scene_mesh(scene: SceneDesc):
    obj = scene.obj
    name = obj["mesh"]
    if name == "sphere":
        return uv_sphere(
            float(obj.get("radius", 1.0)), int(obj.get("segments", 32)), int(obj.get("rings", 16))
        )
    path = (scene.path.parent / name).resolve()
    if path.suffix.lower() != ".obj":
        raise SystemExit(f"{scene.path}: the GL side reads built-in spheres and OBJ files only")
    return load_obj(path)


def write_obj(path: Path, positions: np.ndarray, triangles: np.ndarray, comment: str):
    lines = [f"# {comment}\n"]
    lines += [f"v {x!r} {y!r} {z!r}\n" for x, y, z in positions.astype(np.float32).tolist()]
    lines += [f"f {a} {b} {c}\n" for a, b, c in (triangles + 1).tolist()]
    path.write_text("".join(lines))


def make_bunny_case(subdivisions: int = 4) -> Path:
    """The Stanford bunny (npm `bunny`, 3,674 triangles) Loop-subdivided to ~0.94M triangles,
    as an OBJ, and a scene with the benchmark spheres' camera, lights and material."""
    obj_path = CASES_DIR / "bunny-1m.obj"
    toml_path = CASES_DIR / "bunny-1m.toml"
    if not BUNNY_JS.exists():
        raise SystemExit(f"{BUNNY_JS} is missing: run bash bench/llvmpipe/setup.sh first")
    if not obj_path.exists() or obj_path.stat().st_mtime < BUNNY_JS.stat().st_mtime:
        import trimesh

        text = BUNNY_JS.read_text()
        pos = np.array(json.loads(re.search(r"positions\s*=\s*(\[.*?\]\])", text, re.S).group(1)))
        cells = np.array(json.loads(re.search(r"cells\s*=\s*(\[.*?\]\])", text, re.S).group(1)))
        v, f = trimesh.remesh.subdivide_loop(pos, cells, iterations=subdivisions)
        write_obj(
            obj_path,
            np.asarray(v, np.float32),
            np.asarray(f, np.int64),
            f"Stanford bunny (npm bunny 1.0.1, {len(cells)} triangles), "
            f"Loop-subdivided {subdivisions} times (trimesh.remesh.subdivide_loop)",
        )
    positions, _ = load_obj(obj_path)
    lo, hi = positions.min(0).astype(float), positions.max(0).astype(float)
    # 1.8 units tall, its bounding box centred at the origin: all of it in view.
    scale = float(1.8 / (hi[1] - lo[1]))
    centre = (-(lo + hi) / 2 * scale).tolist()
    sphere = (ROOT / "scenes" / "bench" / "sphere-1m.toml").read_text()
    head = sphere[: sphere.index("[[objects]]")]
    head = re.sub(r"^#.*\n", "", head, flags=re.M)
    toml_path.write_text(
        "# Generated by bench/llvmpipe/compare.py: the Stanford bunny Loop-subdivided 4 times, with\n"
        "# the lighting, camera and material of scenes/bench/sphere-1m.toml.\n"
        + head
        + "[[objects]]\n"
        + f'mesh = "{obj_path.name}"\n'
        + 'material = "m"\n'
        + 'normals = "average"\n'
        + f"scale = {scale!r}\n"
        + "rotate = [0.0, 0.0, 0.0]\n"
        + f"translate = [{centre[0]!r}, {centre[1]!r}, {centre[2]!r}]\n"
    )
    return toml_path


# ---------------------------------------------------------------------------------------------
# The GL side


def glsl_vec3(name: str) -> str:
    return f"uniform vec3 {name};\n"


def lighting_glsl(scene: SceneDesc) -> tuple[str, dict]:
    """GLSL for `vec3 illuminate(vec3 P, vec3 N)` (eye space, N unit), unrolled per light, and
    the uniform values it reads (eye-space light geometry, folded material products)."""
    m = scene.material
    view = look_at_rh(scene.eye, scene.target, scene.up)
    u = {
        "u_base": m["emission"] + m["ka"] * m["ambient_color"] * scene.ambient,
        "u_n": m["shininess"],
    }
    decl = "uniform vec3 u_base;\nuniform float u_n;\n"
    body = []
    if scene.viewer == "local":
        body.append("    vec3 V = normalize(-P);")
    else:
        body.append("    vec3 V = vec3(0.0, 0.0, 1.0);")
    body.append("    vec3 I = u_base;")
    for i, l in enumerate(scene.lights):
        u[f"u_kd{i}"] = m["kd"] * m["diffuse_color"] * l.diffuse
        u[f"u_ks{i}"] = m["ks"] * m["specular_color"] * l.specular
        decl += glsl_vec3(f"u_kd{i}") + glsl_vec3(f"u_ks{i}")
        body.append("    {")
        if l.kind == "directional":
            d = view[:3, :3] @ l.direction
            u[f"u_l{i}"] = -d / np.linalg.norm(d)
            decl += glsl_vec3(f"u_l{i}")
            body.append(f"        vec3 L = u_l{i};")
            body.append("        float w = 1.0; float ws = 1.0;")
        else:
            u[f"u_p{i}"] = (view @ np.append(l.position, 1.0))[:3]
            u[f"u_a{i}"] = l.attenuation
            decl += glsl_vec3(f"u_p{i}") + glsl_vec3(f"u_a{i}")
            body.append(f"        vec3 tl = u_p{i} - P; float d = length(tl); vec3 L = tl / d;")
            body.append(f"        float fatt = 1.0 / (u_a{i}.x + d * (u_a{i}.y + d * u_a{i}.z));")
            if l.kind == "spot":
                axis = view[:3, :3] @ l.direction
                u[f"u_d{i}"] = axis / np.linalg.norm(axis)
                u[f"u_c{i}"] = math.cos(math.radians(l.cutoff))
                u[f"u_e{i}"] = l.exponent
                decl += glsl_vec3(f"u_d{i}") + f"uniform float u_c{i};\nuniform float u_e{i};\n"
                body.append(f"        float ca = dot(-L, u_d{i});")
                body.append(f"        float spot = ca >= u_c{i} ? pow(max(ca, 0.0), u_e{i}) : 0.0;")
            elif l.kind == "point":
                body.append("        float spot = 1.0;")
            else:
                raise SystemExit(f"{scene.path}: unknown light kind {l.kind!r}")
            body.append("        float w = fatt * spot;")
            body.append("        float ws = " + ("w;" if scene.attenuate_specular else "spot;"))
        body.append("        float ndl = dot(N, L);")
        body.append("        if (ndl > 0.0) {")
        if scene.specular == "blinn":
            body.append("            float ca2 = dot(N, normalize(L + V));")
        else:
            body.append("            float ca2 = dot(2.0 * ndl * N - L, V);")
        body.append(
            f"            I += (w * ndl) * u_kd{i} + (ws * pow(max(ca2, 0.0), u_n)) * u_ks{i};"
        )
        body.append("        }")
        body.append("    }")
    body.append("    return I;")
    src = decl + "vec3 illuminate(vec3 P, vec3 N) {\n" + "\n".join(body) + "\n}\n"
    return src, u


VS_PHONG = """
in vec3 in_pos;
in vec3 in_normal;
uniform mat4 u_mv;
uniform mat4 u_proj;
uniform mat3 u_nmat;
out vec3 v_p;
out vec3 v_n;
void main() {
    vec4 pe = u_mv * vec4(in_pos, 1.0);
    v_p = pe.xyz;
    v_n = normalize(u_nmat * in_normal);
    gl_Position = u_proj * pe;
}
"""
FS_PHONG = """
in vec3 v_p;
in vec3 v_n;
out vec4 f_color;
void main() {
    f_color = vec4(clamp(illuminate(v_p, normalize(v_n)), 0.0, 1.0), 1.0);
}
"""
VS_GOURAUD = """
in vec3 in_pos;
in vec3 in_normal;
uniform mat4 u_mv;
uniform mat4 u_proj;
uniform mat3 u_nmat;
out vec3 v_color;
void main() {
    vec4 pe = u_mv * vec4(in_pos, 1.0);
    v_color = illuminate(pe.xyz, normalize(u_nmat * in_normal));
    gl_Position = u_proj * pe;
}
"""
FS_GOURAUD = """
in vec3 v_color;
out vec4 f_color;
void main() {
    f_color = vec4(clamp(v_color, 0.0, 1.0), 1.0);
}
"""
# Flat: un-indexed vertices, each carrying its triangle's face normal and centroid; the colour is
# the equation at the centroid with the face normal, a `flat` varying (all three vertices of a
# triangle compute the same value, so the provoking vertex does not matter).
VS_FLAT = """
in vec3 in_pos;
in vec3 in_fnormal;
in vec3 in_centroid;
uniform mat4 u_mv;
uniform mat4 u_proj;
uniform mat3 u_nmat;
uniform float u_nsign;
flat out vec3 v_color;
void main() {
    vec3 pc = (u_mv * vec4(in_centroid, 1.0)).xyz;
    v_color = illuminate(pc, normalize(u_nsign * (u_nmat * in_fnormal)));
    gl_Position = u_proj * (u_mv * vec4(in_pos, 1.0));
}
"""
FS_FLAT = """
flat in vec3 v_color;
out vec4 f_color;
void main() {
    f_color = vec4(clamp(v_color, 0.0, 1.0), 1.0);
}
"""


class GL:
    def __init__(self, threads: int):
        os.environ["LP_NUM_THREADS"] = str(threads)
        import moderngl

        self.mgl = moderngl
        self.ctx = moderngl.create_context(standalone=True, backend="egl")
        self.renderer = self.ctx.info["GL_RENDERER"]
        self.version = self.ctx.info["GL_VERSION"]
        if "llvmpipe" not in self.renderer:
            raise SystemExit(f"GL_RENDERER is {self.renderer!r}, not llvmpipe")
        self.fbo = None
        self.resolved = None
        self.size = None

    def framebuffer(self, w: int, h: int, samples: int):
        """The framebuffer drawn into, and the single-sample one it is resolved into (the
        same one at 1 sample)."""
        if self.size != (w, h, samples):
            for f in (self.fbo, self.resolved):
                if f is not None:
                    f.release()
            ms = samples if samples > 1 else 0
            colour = self.ctx.renderbuffer((w, h), components=4, dtype="f1", samples=ms)
            depth = self.ctx.depth_renderbuffer((w, h), samples=ms)
            self.fbo = self.ctx.framebuffer(color_attachments=[colour], depth_attachment=depth)
            self.resolved = self.fbo
            if samples > 1:
                got = self.ctx.info.get("GL_MAX_SAMPLES", samples)
                if got < samples:
                    raise SystemExit(f"llvmpipe offers at most {got} samples, not {samples}")
                single = self.ctx.renderbuffer((w, h), components=4, dtype="f1")
                self.resolved = self.ctx.framebuffer(color_attachments=[single])
            self.size = (w, h, samples)
        return self.fbo, self.resolved

    def run(self, scene: SceneDesc, mesh, mode: str, frames: int, warmup: int, samples: int = 1):
        """Returns (median ms, min ms, image as HxWx3 uint8 with row 0 at the top)."""
        ctx, mgl = self.ctx, self.mgl
        positions, triangles, normals = mesh
        light_src, uniforms = lighting_glsl(scene)
        vs, fs = {
            "flat": (VS_FLAT, FS_FLAT),
            "gouraud": (VS_GOURAUD, FS_GOURAUD),
            "phong": (VS_PHONG, FS_PHONG),
        }[mode]
        header = "#version 330 core\n"
        prog = ctx.program(
            vertex_shader=header + (light_src if mode != "phong" else "") + vs,
            fragment_shader=header + (light_src if mode == "phong" else "") + fs,
        )
        view = look_at_rh(scene.eye, scene.target, scene.up)
        mv = view @ world_from_model(scene.obj)
        proj = perspective_rh_gl(
            math.radians(scene.fov_y), scene.width / scene.height, scene.near, scene.far
        )
        nmat = np.linalg.inv(mv[:3, :3]).T
        values = dict(uniforms, u_mv=mv, u_proj=proj, u_nmat=nmat)
        values["u_nsign"] = -1.0 if np.linalg.det(mv[:3, :3]) < 0 else 1.0
        for name, value in values.items():
            if name not in prog:
                continue  # unused in this stage (optimised out)
            value = np.asarray(value, dtype=np.float64)
            if value.ndim == 2:  # GL wants column-major
                prog[name].write(value.T.astype("f4").tobytes())
            elif value.ndim == 0:
                prog[name].value = float(value)
            else:
                prog[name].value = tuple(float(x) for x in value)

        buffers = []
        if mode == "flat":
            corners = positions[triangles]  # (T, 3, 3)
            p = corners.astype(np.float64)
            fnormal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
            centroid = p.mean(axis=1)
            data = np.empty((len(triangles), 3, 9), np.float32)
            data[:, :, 0:3] = corners
            data[:, :, 3:6] = fnormal[:, None, :]
            data[:, :, 6:9] = centroid[:, None, :]
            vbo = ctx.buffer(data.tobytes())
            buffers.append(vbo)
            vao = ctx.vertex_array(
                prog, [(vbo, "3f 3f 3f", "in_pos", "in_fnormal", "in_centroid")]
            )
        else:
            data = np.concatenate([positions, normals], axis=1).astype(np.float32)
            vbo = ctx.buffer(data.tobytes())
            ibo = ctx.buffer(triangles.astype(np.uint32).tobytes())
            buffers += [vbo, ibo]
            vao = ctx.vertex_array(
                prog, [(vbo, "3f 3f", "in_pos", "in_normal")], index_buffer=ibo, index_element_size=4
            )

        fbo, resolved = self.framebuffer(scene.width, scene.height, samples)
        ctx.enable(mgl.DEPTH_TEST | mgl.CULL_FACE)
        ctx.depth_func = "<"
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        bg = tuple(float(x) for x in np.clip(scene.background, 0, 1))
        times = []
        for i in range(warmup + frames):
            t0 = time.perf_counter()
            fbo.use()
            fbo.clear(bg[0], bg[1], bg[2], 1.0, depth=1.0)
            vao.render(mgl.TRIANGLES)
            if resolved is not fbo:
                ctx.copy_framebuffer(resolved, fbo)  # glBlitFramebuffer: the resolve
            ctx.finish()
            t1 = time.perf_counter()
            if i >= warmup:
                times.append((t1 - t0) * 1e3)
        raw = resolved.read(components=3, alignment=1)
        image = np.frombuffer(raw, np.uint8).reshape(scene.height, scene.width, 3)[::-1].copy()
        vao.release()
        prog.release()
        for b in buffers:
            b.release()
        return statistics.median(times), min(times), image


# ---------------------------------------------------------------------------------------------
# The litpipe side


def find_litpipe(args) -> Path:
    if args.litpipe:
        return Path(args.litpipe).resolve()
    target_dir = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target_dir / "release" / "litpipe"
    if not args.no_build:
        print(f"building litpipe (cargo build --release -p litpipe-cli, into {target_dir}) ...",
              file=sys.stderr)
        subprocess.run(["cargo", "build", "--release", "-p", "litpipe-cli"], cwd=ROOT, check=True)
    if not exe.exists():
        raise SystemExit(f"{exe} not found: build it or pass --litpipe PATH")
    return exe


def samples_flag(samples: int) -> list[str]:
    # At 1 sample no flag, so that the script also runs binaries from before multisampling.
    return ["--samples", str(samples)] if samples > 1 else []


def litpipe_bench(exe: Path, scene: Path, mode: str, threads: int, frames: int, warmup: int,
                  samples: int = 1):
    out = subprocess.run(
        [str(exe), "bench", str(scene), "--threads", str(threads), "--frames", str(frames),
         "--warmup", str(warmup), "--shading", mode] + samples_flag(samples),
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def litpipe_render(exe: Path, scene: Path, mode: str, out: Path, samples: int = 1) -> np.ndarray:
    subprocess.run(
        [str(exe), "render", str(scene), "-o", str(out), "--shading", mode, "--threads", "2"]
        + samples_flag(samples),
        check=True, capture_output=True, text=True,
    )
    return np.asarray(Image.open(out).convert("RGB"))


# ---------------------------------------------------------------------------------------------
# Comparison


def compare(gl: np.ndarray, lp: np.ndarray, background: np.ndarray) -> dict:
    if gl.shape != lp.shape:
        raise SystemExit(f"image sizes differ: GL {gl.shape}, litpipe {lp.shape}")
    bg = np.round(255 * np.clip(background, 0, 1)).astype(np.int16)
    a, b = gl.astype(np.int16), lp.astype(np.int16)
    diff = np.abs(a - b).max(axis=2)
    cov_a, cov_b = np.any(a != bg, axis=2), np.any(b != bg, axis=2)
    covered = cov_a | cov_b
    both = cov_a & cov_b
    n = int(covered.sum())
    return {
        "covered": n,
        "covered_gl": int(cov_a.sum()),
        "covered_litpipe": int(cov_b.sum()),
        "coverage_mismatch": int((cov_a ^ cov_b).sum()),
        "agree": float((diff[covered] <= TOLERANCE).mean()) if n else 1.0,
        "agree_both": float((diff[both] <= TOLERANCE).mean()) if both.any() else 1.0,
        "agree_all": float((diff <= TOLERANCE).mean()),
        "max_diff_both": int(diff[both].max()) if both.any() else 0,
        "mean_diff_both": float(diff[both].mean()) if both.any() else 0.0,
    }


def side_by_side(gl: np.ndarray, lp: np.ndarray, path: Path):
    diff = np.abs(gl.astype(np.int16) - lp.astype(np.int16)).max(axis=2)
    heat = np.clip(diff * 32, 0, 255).astype(np.uint8)
    heat = np.stack([heat, heat, heat], axis=2)
    gap = np.full((gl.shape[0], 8, 3), 128, np.uint8)
    Image.fromarray(np.concatenate([gl, gap, lp, gap, heat], axis=1)).save(path)


SPENT = {"waiting": 0.0}  # seconds spent waiting and repeating, against --wait-budget


def measured(run, args, what: str, spread):
    """Runs `run` at a quiet moment; runs it again (up to --retries times) when other processes
    kept more than --max-others cores busy meanwhile, when the host probe ran slow, or when
    `spread(result)` (its median frame over its fastest) is above --max-spread, and keeps the
    least disturbed attempt. Waiting and repeating stop once --wait-budget seconds have gone
    into them."""
    best = None
    for attempt in range(1 + args.retries):
        budget = args.wait_budget - SPENT["waiting"]
        t0 = time.perf_counter()
        if budget > 0:
            wait_quiet(min(args.quiet_wait, budget))
        t1 = time.perf_counter()
        before = PROBE.seconds() if PROBE else math.nan
        with Others() as o:
            result = run()
        # The slower of the probes just before and just after stands for the measurement.
        o.probe = max(before, PROBE.seconds()) if PROBE else math.nan
        host = o.probe / PROBE.best if PROBE else 1.0
        # Waiting counts, and so does a repeated measurement.
        SPENT["waiting"] += (t1 - t0) + (time.perf_counter() - t1 if attempt > 0 else 0.0)
        o.spread = spread(result)
        steady = o.spread <= args.max_spread
        # The least disturbed: steady first, then the least other load, then the fastest probe.
        disturbance = lambda o: (o.spread > args.max_spread, o.cores, o.probe)
        if best is None or disturbance(o) < disturbance(best[1]):
            best = (result, o)
        quiet = o.cores <= args.max_others and host <= args.max_host
        if (quiet and steady) or args.wait_budget - SPENT["waiting"] <= 0:
            break
        print(f"  {what}: other processes used {o.cores:.2f} cores, the host probe ran "
              f"{host:.2f}x slower than its best, the median frame took {o.spread:.2f}x the "
              "fastest; "
              + ("measuring again" if attempt < args.retries else "keeping the least disturbed"),
              file=sys.stderr, flush=True)
    return best


# ---------------------------------------------------------------------------------------------
# Report


def machine_info(gl: GL) -> dict:
    def sh(cmd):
        try:
            return subprocess.run(cmd, capture_output=True, text=True, shell=True).stdout.strip()
        except OSError:
            return ""

    lscpu = sh("lscpu")
    field = lambda k: next(
        (l.split(":", 1)[1].strip() for l in lscpu.splitlines() if l.startswith(k + ":")), "?"
    )
    mem_kb = next(
        (int(l.split()[1]) for l in open("/proc/meminfo") if l.startswith("MemTotal")), 0
    )
    mesa = re.search(r"Mesa ([0-9][^\s]*)", gl.version)
    commit = sh(f"git -C {ROOT} rev-parse --short HEAD")
    dirty = sh(f"git -C {ROOT} status --porcelain --untracked-files=no")
    return {
        "cpu": field("Model name"),
        "cpus": field("CPU(s)"),
        "hypervisor": field("Hypervisor vendor"),
        "memory_gib": round(mem_kb / 2**20, 1),
        "kernel": platform.release(),
        "gl_renderer": gl.renderer,
        "gl_version": gl.version,
        "mesa": mesa.group(1) if mesa else "?",
        "litpipe_commit": commit + (" (with uncommitted changes)" if dirty else ""),
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }


def fmt_ms(x: float) -> str:
    return f"{x:.2f}" if x < 10 else f"{x:.1f}"


def table(rows: list[dict], samples: int = 1) -> str:
    ok = lambda v, g: f"≥{g:g}× {'✓' if v >= g else '✗'}"
    at_most = lambda v, g: f"≤{g:g}× {'✓' if v <= g else '✗'}"
    if samples > 1:
        head = (
            f"| case | mode | triangles | llvmpipe {samples}x ms | litpipe {samples}x 2T ms | "
            f"llvmpipe / litpipe | goal | litpipe 1x 2T ms | litpipe {samples}x / 1x | goal | "
            "image agreement |\n"
            "|---|---|---:|---:|---:|---:|---|---:|---:|---|---:|\n"
        )
    else:
        head = (
            "| case | mode | triangles | llvmpipe ms | litpipe 2T ms | llvmpipe / litpipe | "
            "goal | litpipe 1T ms | 2T speedup | goal | image agreement |\n"
            "|---|---|---:|---:|---:|---:|---|---:|---:|---|---:|\n"
        )
    lines = []
    for r in rows:
        ratio = r["gl_ms"] / r["lp2_ms"]
        if samples > 1:
            cost = r["lp2_ms"] / r["lp1x_ms"]
            tail = (f"{fmt_ms(r['lp1x_ms'])} | {cost:.2f}× | "
                    f"{at_most(cost, r['goal_cost']) if r['goal_cost'] else '–'}")
        else:
            speedup = r["lp1_ms"] / r["lp2_ms"]
            tail = (f"{fmt_ms(r['lp1_ms'])} | {speedup:.2f}× | "
                    f"{ok(speedup, r['goal_speedup']) if r['goal_speedup'] else '–'}")
        lines.append(
            f"| {r['case']} | {r['mode']} | {r['triangles']:,} | {fmt_ms(r['gl_ms'])} | "
            f"{fmt_ms(r['lp2_ms'])} | {ratio:.2f}× | {ok(ratio, r['goal_ratio'])} | "
            f"{tail} | {100 * r['image']['agree']:.2f}% |"
        )
    return head + "\n".join(lines) + "\n"


def chart(rows: list[dict], samples: int, label: str, path: Path) -> bool:
    """Draws llvmpipe's time over litpipe's per case against its goal (and, multisampled,
    litpipe's own N-sample cost over its single-sample frame); False without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("no matplotlib: no chart (bash bench/llvmpipe/setup.sh installs it)", file=sys.stderr)
        return False
    names = [f"{r['case']}\n{r['mode']}" for r in rows]
    ratios = [r["gl_ms"] / r["lp2_ms"] for r in rows]
    goals = [r["goal_ratio"] for r in rows]
    panels = 2 if samples > 1 else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4.2), squeeze=False)
    x = np.arange(len(rows))
    ax = axes[0][0]
    colours = ["#3a7d44" if v >= g else "#c0392b" for v, g in zip(ratios, goals)]
    ax.bar(x, ratios, color=colours, width=0.6, label="llvmpipe ms / litpipe ms (2 threads)")
    ax.scatter(x, goals, marker="_", s=600, color="black", zorder=3, label="goal (at least)")
    for xi, v in zip(x, ratios):
        ax.text(xi, v, f"{v:.1f}×", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, names, fontsize=7)
    ax.set_ylim(0, 1.3 * max(ratios + goals))
    ax.set_ylabel("times faster than llvmpipe")
    ax.set_title(f"{samples} sample{'s' if samples > 1 else ''} per pixel, 1920×1080")
    ax.legend(fontsize=7, loc="upper left")
    if samples > 1:
        ax = axes[0][1]
        costs = [r["lp2_ms"] / r["lp1x_ms"] for r in rows]
        limits = [r["goal_cost"] for r in rows]
        colours = ["#3a7d44" if g is None or v <= g else "#c0392b" for v, g in zip(costs, limits)]
        ax.bar(x, costs, color=colours, width=0.6, label=f"litpipe {samples}x ms / 1x ms")
        gx = [xi for xi, g in zip(x, limits) if g]
        ax.scatter(gx, [g for g in limits if g], marker="_", s=600, color="black", zorder=3,
                   label="goal (at most)")
        for xi, v in zip(x, costs):
            ax.text(xi, v, f"{v:.2f}×", ha="center", va="bottom", fontsize=8)
        ax.set_xticks(x, names, fontsize=7)
        ax.set_ylim(0, 1.3 * max(costs + [g for g in limits if g]))
        ax.set_ylabel(f"litpipe's {samples}x frame over its 1x frame")
        ax.set_title("the cost of multisampling")
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"litpipe {label} against Mesa llvmpipe", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="5 frames after 1 warm-up, no 1M cases, little waiting for quiet")
    ap.add_argument("--frames", type=int, help="timed frames (default 30; 5 with --quick)")
    ap.add_argument("--warmup", type=int, help="warm-up frames (default 5; 1 with --quick)")
    ap.add_argument("--only", help="run only the cases whose name contains this")
    ap.add_argument("--rounds", type=int, default=1,
                    help="measure each case this many times, the renderers in turn, and keep "
                         "each one's lowest median (default 1)")
    ap.add_argument("--gl-threads", type=int, default=2, help="LP_NUM_THREADS (default 2)")
    ap.add_argument("--litpipe", help="the litpipe binary (default: build it with cargo)")
    ap.add_argument("--no-build", action="store_true", help="do not run cargo build")
    ap.add_argument("--label", help="what to call the litpipe build in the report "
                    "(default: this checkout's commit)")
    ap.add_argument("--quiet-wait", type=float, default=60.0,
                    help="before each case, wait up to this many seconds for the other processes "
                    "on the machine to go quiet (default 60; 0 to skip)")
    ap.add_argument("--max-others", type=float, default=0.25,
                    help="a measurement during which other processes kept more cores than this "
                    "busy is repeated (default 0.25)")
    ap.add_argument("--max-host", type=float, default=1.15,
                    help="a measurement around which the host probe ran more than this many "
                    "times slower than its best is repeated (default 1.15)")
    ap.add_argument("--max-spread", type=float, default=1.3,
                    help="a measurement whose median frame took more than this many times its "
                    "fastest is repeated (default 1.3)")
    ap.add_argument("--retries", type=int, default=3,
                    help="how often a disturbed measurement is repeated (default 3)")
    ap.add_argument("--wait-budget", type=float,
                    help="at most this many seconds in all go into waiting and repeating "
                    "(default 1200; 60 with --quick)")
    ap.add_argument("--samples", type=int, default=1, choices=[1, 2, 4, 8, 16],
                    help="samples per pixel for both renderers (default 1; see above)")
    ap.add_argument("--report", default=str(TARGET / "bench-report.md"))
    ap.add_argument("--chart", default=str(TARGET / "bench-ratios.png"),
                    help="the chart of the ratios against their goals (default "
                    "target/bench-ratios.png)")
    args = ap.parse_args()
    samples = args.samples
    frames = args.frames or (5 if args.quick else 30)
    warmup = args.warmup if args.warmup is not None else (1 if args.quick else 5)
    if args.wait_budget is None:
        args.wait_budget = 60.0 if args.quick else 1200.0

    started = time.time()
    load_before = os.getloadavg()
    CASES_DIR.mkdir(parents=True, exist_ok=True)
    exe = find_litpipe(args)
    gl = GL(args.gl_threads)
    info = machine_info(gl)
    global PROBE
    PROBE = HostProbe(info["cpu"])
    print(f"llvmpipe: {gl.renderer}; {gl.version}; LP_NUM_THREADS={args.gl_threads}", file=sys.stderr)
    print(f"litpipe: {exe}", file=sys.stderr)

    selected = [c for c in cases() if not (args.quick and c.big)]
    if args.only:
        selected = [c for c in selected if args.only in c.name]
    rows = []
    for case in selected:
        scene_path = make_bunny_case() if case.name == "bunny-1m" else case.scene
        scene = load_scene(scene_path)
        positions, triangles = scene_mesh(scene)
        normals = average_normals(positions, triangles)
        mesh = (positions, triangles, normals)
        for mode in case.modes:
            tag = f"{case.name}-{mode}" + (f"-{samples}x" if samples > 1 else "")
            # Each round measures the three in turn; each keeps its lowest median, so that a
            # burst of load from outside the machine (which `Others` cannot see) spoils at
            # most the round it falls in, for whichever renderer ran then.
            gl_runs, lp2_runs, lp1_runs = [], [], []
            for r in range(args.rounds):
                of = f" (round {r + 1} of {args.rounds})" if args.rounds > 1 else ""
                print(f"{tag}: llvmpipe ...{of}", file=sys.stderr, flush=True)
                gl_spread = lambda r: r[0] / r[1]
                lp_spread = lambda r: r["ms_median"] / r["ms_min"]
                gl_runs.append(measured(
                    lambda: gl.run(scene, mesh, mode, frames, warmup, samples), args,
                    f"{tag} llvmpipe", gl_spread))
                print(f"{tag}: litpipe ...{of}", file=sys.stderr, flush=True)
                lp2_runs.append(measured(
                    lambda: litpipe_bench(exe, scene_path, mode, 2, frames, warmup, samples),
                    args, f"{tag} 2T", lp_spread))
                # Multisampled, the third column is litpipe's single-sample frame at 2 threads
                # (the cost of the samples); else its 1-thread frame (the threads' speedup).
                third = (2, 1) if samples > 1 else (1, 1)
                lp1_runs.append(measured(
                    lambda: litpipe_bench(exe, scene_path, mode, third[0], frames, warmup,
                                          third[1]),
                    args, f"{tag} {'1x 2T' if samples > 1 else '1T'}", lp_spread))
            (gl_ms, gl_min, gl_img), o_gl = min(gl_runs, key=lambda run: run[0][0])
            b2, o_lp2 = min(lp2_runs, key=lambda run: run[0]["ms_median"])
            b1, o_lp1 = min(lp1_runs, key=lambda run: run[0]["ms_median"])
            lp_img = litpipe_render(exe, scene_path, mode, CASES_DIR / f"{tag}-litpipe.png",
                                    samples)
            Image.fromarray(gl_img).save(CASES_DIR / f"{tag}-llvmpipe.png")
            side_by_side(gl_img, lp_img, CASES_DIR / f"{tag}-side-by-side.png")
            if tag == "sphere-100k-phong" and samples == 1:
                shutil.copy(CASES_DIR / f"{tag}-side-by-side.png", TARGET / "bench-sphere100k-phong.png")
            if b2["triangles"] != len(triangles):
                print(f"warning: {tag}: litpipe has {b2['triangles']} triangles, GL {len(triangles)}",
                      file=sys.stderr)
            img = compare(gl_img, lp_img, scene.background)
            row = {
                "case": case.name, "mode": mode, "triangles": len(triangles),
                "gl_ms": gl_ms, "gl_min_ms": gl_min,
                "lp2_ms": b2["ms_median"], "lp2_min_ms": b2["ms_min"],
                "lp1_ms": b1["ms_median"], "lp1_min_ms": b1["ms_min"],
                "samples": samples,
                "goal_ratio": case.goal_ratio_ms if samples > 1 else case.goal_ratio,
                "goal_speedup": case.goal_speedup,
                "goal_cost": case.goal_cost_ms if samples > 1 else None,
                "lp1x_ms": b1["ms_median"] if samples > 1 else None,
                "image": img, "litpipe_bench_2t": b2,
                "others_cores": {"gl": o_gl.cores, "lp2": o_lp2.cores, "lp1": o_lp1.cores},
                "probe_s": {"gl": o_gl.probe, "lp2": o_lp2.probe, "lp1": o_lp1.probe},
                "spread": {"gl": o_gl.spread, "lp2": o_lp2.spread, "lp1": o_lp1.spread},
            }
            rows.append(row)
            print(
                f"{tag}: llvmpipe {gl_ms:.2f} ms, litpipe 2T {b2['ms_median']:.2f} ms, "
                f"{'1x 2T' if samples > 1 else '1T'} {b1['ms_median']:.2f} ms, agreement {100 * img['agree']:.2f}% "
                f"(both covered {100 * img['agree_both']:.2f}%, coverage differs on "
                f"{img['coverage_mismatch']} px)",
                file=sys.stderr, flush=True,
            )

    elapsed = time.time() - started
    md = table(rows, samples)
    print(md)
    label = args.label or info["litpipe_commit"]
    drew = bool(rows) and chart(rows, samples, label, Path(args.chart))
    report = [
        "# litpipe vs llvmpipe",
        "",
        f"- machine: {info['cpu']}, {info['cpus']} CPUs ({info['hypervisor']}), "
        f"{info['memory_gib']} GiB, Linux {info['kernel']}",
        f"- llvmpipe: `{info['gl_renderer']}`, `{info['gl_version']}`, LP_NUM_THREADS={args.gl_threads}",
        f"- samples per pixel: {samples}"
        + (" (llvmpipe: a multisampled framebuffer resolved by glBlitFramebuffer in the frame; "
           "the litpipe 1x column is its single-sample frame at 2 threads)" if samples > 1 else ""),
        f"- litpipe: {args.label or info['litpipe_commit']} (`{exe}`)",
        f"- {frames} timed frames after {warmup} warm-up frames, median"
        + (f", the lowest of {args.rounds} rounds that measure the renderers in turn"
           if args.rounds > 1 else "")
        + f"; {info['date']}; "
        f"run took {elapsed / 60:.1f} min ({SPENT['waiting'] / 60:.1f} of them waiting for "
        f"quiet or repeating disturbed measurements); load average {load_before[0]:.2f} before the run, "
        f"{os.getloadavg()[0]:.2f} after (1 minute)",
        f"- image agreement: share of the pixels either renderer covers whose largest channel "
        f"difference is at most {TOLERANCE}/255",
        "- other load: CPU cores that other processes on this shared machine kept busy during "
        "each measurement (/proc/stat minus this script and its children); above ~0.2 the "
        "timings of that row are disturbed",
        f"- host: how much slower than its best on this machine ({1e3 * PROBE.best:.1f} ms; "
        f"this run's best {1e3 * PROBE.run_best:.1f} ms) a fixed job on every CPU ran around "
        "the measurement, which other virtual machines on the host slow without showing in "
        "/proc/stat; above ~1.15 the row is disturbed",
        "",
        md,
        "Fastest frames (min instead of median), and the image comparison in detail:",
        "",
        "| case | mode | llvmpipe min ms | litpipe 2T min ms | ratio of mins | "
        + ("litpipe 1x 2T min ms | " if samples > 1 else "litpipe 1T min ms | ")
        +
        "covered px (GL / litpipe) | coverage differs px | agreement where both cover | "
        "max diff | mean diff | all pixels | other load (cores: GL / 2T / 1T) | "
        "host (slowdown: GL / 2T / 1T) |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for r in rows:
        i = r["image"]
        report.append(
            f"| {r['case']} | {r['mode']} | {fmt_ms(r['gl_min_ms'])} | {fmt_ms(r['lp2_min_ms'])} | "
            f"{r['gl_min_ms'] / r['lp2_min_ms']:.2f}× | {fmt_ms(r['lp1_min_ms'])} | "
            f"{i['covered_gl']:,} / {i['covered_litpipe']:,} | "
            f"{i['coverage_mismatch']:,} | {100 * i['agree_both']:.2f}% | {i['max_diff_both']} | "
            f"{i['mean_diff_both']:.3f} | {100 * i['agree_all']:.2f}% | "
            f"{r['others_cores']['gl']:.2f} / {r['others_cores']['lp2']:.2f} / "
            f"{r['others_cores']['lp1']:.2f} | "
            + " / ".join(f"{r['probe_s'][k] / PROBE.best:.2f}" for k in ("gl", "lp2", "lp1"))
            + " |"
        )
    Path(args.report).write_text("\n".join(report) + "\n")
    Path(args.report).with_suffix(".json").write_text(
        json.dumps({"machine": info, "frames": frames, "warmup": warmup, "rows": rows,
                    "seconds": elapsed}, indent=1, default=float)
    )
    print(f"wrote {args.report}" + (f" and {args.chart}" if drew else "") + f" ({elapsed:.0f} s)",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
