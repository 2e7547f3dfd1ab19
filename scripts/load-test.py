#!/usr/bin/env python3
"""Load and faults for `litpipe serve --api`: starts the server, then for a bounded time keeps
32 connections busy with a mix of good and bad requests, slow clients, and clients that
disconnect mid-upload or mid-response; checks every status code against what the request
deserves, that the server stays up, that its resident memory stays under the bound its limits
set, and that afterwards the health endpoint's counts are back to rest (no leaked renders or
connections). Prints p50/p99 latency and requests per second, one JSON object on stdout.

    scripts/load-test.py                    # 25 s (what `make test` runs)
    scripts/load-test.py --seconds 300      # a longer run, by hand

Standard library only (asyncio). Exits non-zero on any failed check.
"""

import argparse
import asyncio
import json
import math
import os
import random
import struct
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The server's limits for the run (small, so that the bounds are reached within seconds).
JOBS, QUEUE, MAX_BODY = 2, 8, 2 << 20
SERVER_ARGS = [
    "--jobs", str(JOBS), "--queue", str(QUEUE), "--max-body-bytes", str(MAX_BODY),
    "--max-pixels", str(512 * 512), "--max-triangles", "200000", "--max-render-seconds", "10",
    "--header-timeout-seconds", "2", "--body-timeout-seconds", "3", "--socket-timeout-seconds", "10",
]


def sphere_stl(segments=48, rings=24):
    """A binary STL of a UV sphere (segments x rings x 2 triangles)."""
    def p(i, j):
        th, ph = 2 * math.pi * i / segments, math.pi * j / rings
        return (math.sin(ph) * math.cos(th), math.cos(ph), math.sin(ph) * math.sin(th))
    tris = []
    for i in range(segments):
        for j in range(rings):
            a, b, c, d = p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)
            tris += [(a, b, c), (a, c, d)]
    out = bytearray(b"load-test sphere".ljust(80, b" ")) + struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *v) for v in t) + b"\0\0"
    return bytes(out)


CUBE_OBJ = open(os.path.join(ROOT, "scenes/gallery/cube-welded.obj"), "rb").read()
SPHERE_STL = sphere_stl()
BOUNDARY = "load-test-boundary"


def multipart(parts):
    body = b""
    for name, filename, data in parts:
        disp = f'form-data; name="{name}"' + (f'; filename="{filename}"' if filename else "")
        body += f"--{BOUNDARY}\r\nContent-Disposition: {disp}\r\n\r\n".encode() + data + b"\r\n"
    return body + f"--{BOUNDARY}--\r\n".encode()


def request(method, path, body=b"", content_type=None, length=None, close=True):
    head = f"{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n"
    if content_type:
        head += f"Content-Type: {content_type}\r\n"
    if method == "POST":
        head += f"Content-Length: {len(body) if length is None else length}\r\n"
    if close:
        head += "Connection: close\r\n"
    return head.encode() + b"\r\n", body


SCENE = b'[render]\nwidth = 160\nheight = 120\n[[objects]]\nmesh = "sphere.stl"\n'
ESCAPE = b'[[objects]]\nmesh = "../../../etc/passwd.stl"\n'
MP = f"multipart/form-data; boundary={BOUNDARY}"

# (name, weight, request, expected statuses). 503 is a good answer to any request that needs
# a render slot or a queue place when all are taken; the others are decided before that.
SCENARIOS = [
    ("render_stl", 6, request("POST", "/render?width=128&height=96", SPHERE_STL, "model/stl"), {200, 503}),
    ("render_obj", 3, request("POST", "/render?width=96&height=96&shading=flat", CUBE_OBJ, "model/obj"), {200, 503}),
    ("render_scene_parts", 3, request("POST", "/render", multipart([("scene", "s.toml", SCENE), ("sphere.stl", "sphere.stl", SPHERE_STL)]), MP), {200, 503}),
    ("health", 2, request("GET", "/health"), {200}),
    ("page", 1, request("GET", "/"), {200}),
    ("bad_query", 2, request("POST", "/render?width=wide", CUBE_OBJ, "model/obj"), {400}),
    ("bad_mesh", 2, request("POST", "/render", b"v 0 0 0\nf 1 2 9\n", "model/obj"), {400, 503}),
    ("escape", 2, request("POST", "/render", multipart([("scene", None, ESCAPE), ("a.stl", "a.stl", SPHERE_STL)]), MP), {400, 503}),
    ("unknown_format", 1, request("POST", "/render", CUBE_OBJ, "application/octet-stream"), {415}),
    ("too_large", 1, request("POST", "/render", b"", "model/stl", length=MAX_BODY + 1), {413}),
    ("over_limit", 1, request("POST", "/render?width=1024&height=1024", CUBE_OBJ, "model/obj"), {422, 503}),
    ("not_found", 1, request("GET", "/../../etc/passwd"), {404}),
    # Faults: no answer is expected; the server must just not be hurt.
    ("slow_headers", 1, None, None),
    ("disconnect_mid_upload", 1, None, None),
    ("disconnect_mid_response", 1, None, None),
]


async def exchange(port, head, body, timeout=60):
    """Sends one request and reads the answer to its end: (status, headers, body)."""
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        writer.write(head)
        if body:
            writer.write(body)
        await writer.drain()
        raw = await asyncio.wait_for(reader.read(-1), timeout)
    finally:
        writer.close()
    header_end = raw.find(b"\r\n\r\n")
    if header_end < 0:
        raise ConnectionError(f"no complete answer ({len(raw)} bytes)")
    lines = raw[:header_end].decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1])
    headers = {k.lower(): v.strip() for k, _, v in (l.partition(":") for l in lines[1:])}
    return status, headers, raw[header_end + 4:]


async def fault(port, name):
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        if name == "slow_headers":
            # Half the headers, then silence: the header timeout (2 s) must close it.
            writer.write(b"POST /render HTTP/1.1\r\nHost: 127.0.0.1\r\n")
            await writer.drain()
            start = time.monotonic()
            await asyncio.wait_for(reader.read(-1), 10)
            return time.monotonic() - start
        if name == "disconnect_mid_upload":
            head, _ = request("POST", "/render", b"", "model/stl", length=len(SPHERE_STL))
            writer.write(head + SPHERE_STL[: len(SPHERE_STL) // 3])
            await writer.drain()
            await asyncio.sleep(random.uniform(0, 0.3))
        if name == "disconnect_mid_response":
            head, body = request("POST", "/render?width=256&height=256", SPHERE_STL, "model/stl")
            writer.write(head + body)
            await writer.drain()
            await reader.read(64)
    finally:
        writer.close()
    return None


def rss_kib(pid, key):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return 0


def percentile(values, q):
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


async def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/litpipe"))
    ap.add_argument("--seconds", type=float, default=25)
    ap.add_argument("--connections", type=int, default=32)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    random.seed(args.seed)

    server = subprocess.Popen([args.bin, "serve", "--api", "--port", "0", *SERVER_ARGS],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    line = server.stdout.readline()
    port = int(line.split("http://127.0.0.1:")[1].split("/")[0])
    base_rss = rss_kib(server.pid, "VmRSS")
    failures, latencies, counts = [], {}, {}
    weights = [s[1] for s in SCENARIOS]
    deadline = time.monotonic() + args.seconds
    peak_sampled = [0]

    async def sample_memory():
        while time.monotonic() < deadline:
            peak_sampled[0] = max(peak_sampled[0], rss_kib(server.pid, "VmRSS"))
            await asyncio.sleep(0.1)

    async def worker():
        while time.monotonic() < deadline:
            name, _, req, expected = random.choices(SCENARIOS, weights)[0]
            start = time.monotonic()
            try:
                if req is None:
                    took = await fault(port, name)
                    if name == "slow_headers" and took > 5:
                        failures.append(f"slow_headers: held {took:.1f} s")
                    status = "fault"
                else:
                    status, headers, body = await exchange(port, *req)
                    if status not in expected:
                        failures.append(f"{name}: status {status}: {body[:200]!r}")
                    if status == 503 and "retry-after" not in headers:
                        failures.append(f"{name}: 503 without Retry-After")
                    if status >= 400 and "error" not in json.loads(body):
                        failures.append(f"{name}: {status} without an error message")
                    if status == 200 and name.startswith("render") and body[:4] != b"\x89PNG":
                        failures.append(f"{name}: 200 without a PNG")
            except (OSError, asyncio.TimeoutError, ConnectionError, ValueError) as e:
                if req is not None:
                    failures.append(f"{name}: {type(e).__name__}: {e}")
                status = "fault"
            key = (name, status)
            counts[key] = counts.get(key, 0) + 1
            if req is not None:
                latencies.setdefault(name if status != 503 else "busy_503", []).append(time.monotonic() - start)

    started = time.monotonic()
    await asyncio.gather(sample_memory(), *[worker() for _ in range(args.connections)])
    elapsed = time.monotonic() - started

    # Back to rest: nothing rendering, queued, or open but the health request itself.
    health, rest = None, False
    for _ in range(100):
        status, _, body = await exchange(port, *request("GET", "/health"))
        health = json.loads(body)
        rest = (health["renders_in_progress"] == 0 and health["renders_queued"] == 0
                and health["connections_open"] == 1 and health["requests_in_flight"] == 1)
        if rest:
            break
        await asyncio.sleep(0.2)
    if not rest:
        failures.append(f"counts not back to rest: {health}")
    if server.poll() is not None:
        failures.append(f"the server exited with {server.returncode}")
    peak = max(rss_kib(server.pid, "VmHWM"), peak_sampled[0])
    server.terminate()
    server.wait()

    # The bound the limits set: the bodies held by admitted requests (each up to three copies:
    # the body, a multipart part, the parsed mesh), and what each render holds at 512x512.
    bound_kib = base_rss + ((JOBS + QUEUE) * 3 * MAX_BODY + JOBS * 64 * 2**20) // 1024
    if peak > bound_kib:
        failures.append(f"peak RSS {peak} KiB over the bound {bound_kib} KiB")

    good = [t for n in ("render_stl", "render_obj", "render_scene_parts") for t in latencies.get(n, [])]
    total = sum(counts.values())
    report = {
        "seconds": round(elapsed, 1),
        "connections": args.connections,
        "requests": total,
        "requests_per_second": round(total / elapsed, 1),
        "renders_200": sum(c for (n, s), c in counts.items() if s == 200 and n.startswith("render")),
        "busy_503": sum(c for (n, s), c in counts.items() if s == 503),
        "render_ms_p50": round(1e3 * percentile(good, 0.5), 1) if good else None,
        "render_ms_p99": round(1e3 * percentile(good, 0.99), 1) if good else None,
        # Every answered request (the faults have no answer to time).
        "answered_ms_p50": round(1e3 * percentile([t for v in latencies.values() for t in v], 0.5), 1),
        "answered_ms_p99": round(1e3 * percentile([t for v in latencies.values() for t in v], 0.99), 1),
        "rss_base_kib": base_rss,
        "rss_peak_kib": peak,
        "rss_sampled_peak_kib": peak_sampled[0],
        "rss_bound_kib": bound_kib,
        "by_scenario": {f"{n} {s}": c for (n, s), c in sorted(counts.items(), key=str)},
        "health_after": {k: health[k] for k in ("renders_in_progress", "renders_queued", "connections_open", "requests_total", "renders_total", "rejected_busy_total")},
        "failures": failures[:20],
    }
    print(json.dumps(report, indent=1))
    print(f"load test: {total} requests, {len(failures)} failed checks", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(asyncio.run(main()))
