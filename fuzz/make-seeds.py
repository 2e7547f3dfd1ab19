#!/usr/bin/env python3
"""Writes the generated seed corpus, fuzz/corpus/<target>/, for the afl targets and the bounded
replay test (crates/litpipe-io/tests/fuzz_corpus.rs). Small files only, written here; the real
meshes under ../shared/data/real-meshes are read in place by scripts/fuzz.sh, never copied.

Input layout (fuzz/src/harness.rs): `obj` and `gltf` inputs are the file, then optionally a NUL
byte and the bytes of the external file it names (the .mtl, the .bin buffer).

    python3 fuzz/make-seeds.py        # rewrites fuzz/corpus/{obj,ply,stl,gltf,glb,scene}
"""

import base64
import json
import shutil
import struct
from pathlib import Path

ROOT = Path(__file__).resolve().parent
CORPUS = ROOT / "corpus"
SCENES = ROOT.parent / "scenes"


def put(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    (d / name).write_bytes(data)


# --- OBJ + MTL --------------------------------------------------------------------------------

MTL = """# two materials
newmtl red
Ka 0.1 0.0 0.0
Kd 0.8 0.1 0.1
Ks 0.5 0.5 0.5
Ns 64
Ke 0 0 0
d 1.0
illum 2
map_Kd -s 1 1 1 -bm 0.5 wood grain.png
newmtl\tblue\t
Kd 0.1 0.1 0.9
Tr 1.000000
map_Kd .\\textures\\blue.jpg
"""

CUBE = """# a cube: v/vt/vn, quads, two materials
mtllib cube.mtl
o cube
v -1 -1 -1
v 1 -1 -1
v 1 1 -1
v -1 1 -1
v -1 -1 1
v 1 -1 1
v 1 1 1
v -1 1 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 0 1 0
vn -1 0 0
vn 1 0 0
g front
usemtl red
s 1
f 1/1/1 4/4/1 3/3/1 2/2/1
f 5/1/2 6/2/2 7/3/2 8/4/2
usemtl blue
s off
f 1/1/3 2/2/3 6/3/3 5/4/3
f 4/1/4 8/2/4 7/3/4 3/4/4
g side
f 1/1/5 5/2/5 8/3/5 4/4/5
f 2/1/6 3/2/6 7/3/6 6/4/6
"""

NEGATIVE = """# negative (relative) indices, v//vn, a pentagon
v 0 0 0
v 1 0 0
v 1 1 0
vn 0 0 1
f -3//-1 -2//-1 -1//-1
v 2 0 0
v 2 1 0
v 1.5 2 0
f -5 -3 -2 -1 -4
l 1 2
p 3
"""

COLOURS = """# vertex colours, v/vt faces, scientific notation
v 0 0 0 1 0 0
v 1 0 0 0 1 0
v 0 1 0 0 0 1
v 1 1 0 1 1 1
vt 0 0
vt 1 0
vt 0 1
vt 1e0 1.0e+0
f 1/1 2/2 3/3
f 2/2 4/4 3/3
"""

BAD = """v 0 0 0
v 1 0 0
v nan 1 0
v 1 inf 0
f 1 2
f 1 2 3
f 1 2 99
f 0 1 2
vt 0.5
vn 1 0
f 1/1/1 2/2/2 3/3/3
"""

put("obj", "cube-mtl", CUBE.encode() + b"\0" + MTL.encode())
put("obj", "cube-no-mtl", CUBE)
put("obj", "negative-indices", NEGATIVE)
put("obj", "vertex-colours", COLOURS)
put("obj", "malformed", BAD)
put("obj", "crlf-mtl", CUBE.replace("\n", "\r\n").encode() + b"\0" + b"newmtl red\r\nKd 1 0 0\r\nNs nan\r\n")
put("obj", "empty-mtl", "mtllib a.mtl b.mtl\nusemtl missing\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\0")

# --- PLY --------------------------------------------------------------------------------------

VERTS = [
    # x y z nx ny nz r g b
    (0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 255, 0, 0),
    (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0, 255, 0),
    (1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0, 0, 255),
    (0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 255, 255, 255),
    (0.5, 0.5, 1.0, 0.0, 1.0, 0.0, 128, 128, 128),
]
FACES = [(0, 1, 2, 3), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)]


def ply_header(fmt, index_type="int", count_type="uchar", extra=""):
    return (
        "ply\n"
        f"format {fmt} 1.0\n"
        "comment written by fuzz/make-seeds.py\n"
        "obj_info a pyramid with a square base\n"
        f"element vertex {len(VERTS)}\n"
        "property float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty float ny\nproperty float nz\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        f"element face {len(FACES)}\n"
        f"property list {count_type} {index_type} vertex_indices\n"
        f"{extra}"
        "end_header\n"
    )


ascii_body = "".join(" ".join(str(x) for x in v) + "\n" for v in VERTS)
ascii_body += "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in FACES)
put("ply", "pyramid-ascii", ply_header("ascii") + ascii_body)


def ply_binary(order, index_fmt="i", index_type="int"):
    fmt = "binary_little_endian" if order == "<" else "binary_big_endian"
    out = ply_header(fmt, index_type).encode()
    for v in VERTS:
        out += struct.pack(order + "6f3B", *v)
    for f in FACES:
        out += struct.pack(order + "B" + index_fmt * len(f), len(f), *f)
    return out


put("ply", "pyramid-binary-le", ply_binary("<"))
put("ply", "pyramid-binary-be", ply_binary(">"))
put("ply", "pyramid-binary-le-uint", ply_binary("<", "I", "uint"))
put("ply", "pyramid-binary-be-ushort", ply_binary(">", "H", "ushort"))
# Positions only, doubles, `vertex_index`, an extra element and a comment after the format.
put(
    "ply",
    "doubles-extra-element",
    "ply\nformat ascii 1.0\ncomment c\nelement vertex 3\nproperty double x\nproperty double y\n"
    "property double z\nproperty uchar alpha\nelement face 1\nproperty list uint int vertex_index\n"
    "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
    "0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n0 1\n",
)
put("ply", "crlf-ascii", (ply_header("ascii") + ascii_body).replace("\n", "\r\n"))
put("ply", "bad-index", ply_header("ascii") + ascii_body.replace("3 0 4", "3 0 99"))

# --- STL --------------------------------------------------------------------------------------

TRIS = [
    ((0, 0, -1), (0, 0, 0), (1, 1, 0), (1, 0, 0)),
    ((0, 0, -1), (0, 0, 0), (0, 1, 0), (1, 1, 0)),
    ((0, 0, 1), (0, 0, 1), (1, 0, 1), (1, 1, 1)),
]


def stl_ascii(name="square"):
    out = f"solid {name}\n"
    for n, a, b, c in TRIS:
        out += f"  facet normal {n[0]} {n[1]} {n[2]}\n    outer loop\n"
        for p in (a, b, c):
            out += f"      vertex {p[0]:e} {p[1]:e} {p[2]:e}\n"
        out += "    endloop\n  endfacet\n"
    return out + f"endsolid {name}\n"


def stl_binary(header=b"binary STL written by fuzz/make-seeds.py"):
    out = header.ljust(80, b"\0")[:80] + struct.pack("<I", len(TRIS))
    for n, a, b, c in TRIS:
        out += struct.pack("<12fH", *n, *a, *b, *c, 0)
    return out


put("stl", "square-ascii", stl_ascii())
put("stl", "square-ascii-crlf", stl_ascii().replace("\n", "\r\n"))
put("stl", "square-binary", stl_binary())
put("stl", "binary-header-says-solid", stl_binary(b"solid but binary"))
put("stl", "binary-zero-header", stl_binary(b""))
put("stl", "empty-ascii", "solid empty\nendsolid empty\n")

# --- glTF and GLB -----------------------------------------------------------------------------

# A quad of two triangles: positions, normals, colours, texture coordinates, u16 indices.
pos = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
nrm = [(0, 0, 1)] * 4
col = [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 1, 1)]
uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
idx = [0, 1, 2, 0, 2, 3]
buf = b"".join(struct.pack("<3f", *p) for p in pos)  # 0: 48
buf += b"".join(struct.pack("<3f", *n) for n in nrm)  # 48: 48
buf += b"".join(struct.pack("<4f", *c) for c in col)  # 96: 64
buf += b"".join(struct.pack("<2f", *t) for t in uv)  # 160: 32
buf += struct.pack("<6H", *idx)  # 192: 12
buf += b"\0" * 4  # 204 -> 208, 4-byte aligned


def gltf(uri, textured=False):
    doc = {
        "asset": {"version": "2.0", "generator": "fuzz/make-seeds.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"children": [1], "matrix": [1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1]},
            {"mesh": 0, "translation": [1, 2, 3], "rotation": [0, 0, 0.7071068, 0.7071068], "scale": [2, 2, 2]},
        ],
        "meshes": [
            {
                "name": "quad",
                "primitives": [
                    {
                        "attributes": {"POSITION": 0, "NORMAL": 1, "COLOR_0": 2, "TEXCOORD_0": 3},
                        "indices": 4,
                        "material": 0,
                        "mode": 4,
                    }
                ],
            }
        ],
        "materials": [
            {
                "name": "red",
                "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.1, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5},
                "emissiveFactor": [0.0, 0.0, 0.0],
                "doubleSided": True,
            }
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48, "target": 34962},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48, "byteStride": 12},
            {"buffer": 0, "byteOffset": 96, "byteLength": 64},
            {"buffer": 0, "byteOffset": 160, "byteLength": 32},
            {"buffer": 0, "byteOffset": 192, "byteLength": 12, "target": 34963},
        ],
        "buffers": [{"byteLength": len(buf)} if uri is None else {"byteLength": len(buf), "uri": uri}],
    }
    if textured:
        png = base64.b64encode(b"\x89PNG\r\n\x1a\n").decode()
        doc["images"] = [{"uri": "data:image/png;base64," + png}, {"uri": "wood.png"}]
        doc["samplers"] = [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]
        doc["textures"] = [{"source": 0, "sampler": 0}, {"source": 1}]
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0, "texCoord": 0}
    return doc


def js(doc):
    return json.dumps(doc, separators=(",", ":")).encode()


data_uri = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
put("gltf", "quad-base64", js(gltf(data_uri)))
put("gltf", "quad-base64-textured", json.dumps(gltf(data_uri, True), indent=2))
put("gltf", "quad-external-buffer", js(gltf("quad.bin")) + b"\0" + buf)
put("gltf", "quad-external-missing", js(gltf("quad%20bin.bin")))
# No indices, no normals, no scene (every mesh drawn), a triangle strip.
strip = gltf(data_uri)
del strip["scene"], strip["scenes"]
strip["meshes"][0]["primitives"][0] = {"attributes": {"POSITION": 0}, "mode": 5}
put("gltf", "strip-no-indices", js(strip))


def glb(doc, bin_chunk):
    j = js(doc)
    j += b" " * (-len(j) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j
    if bin_chunk is not None:
        bin_chunk += b"\0" * (-len(bin_chunk) % 4)
        body += struct.pack("<II", len(bin_chunk), 0x004E4942) + bin_chunk
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


put("glb", "quad", glb(gltf(None), buf))
put("glb", "quad-textured", glb(gltf(None, True), buf))
put("glb", "strip", glb({**strip, "buffers": [{"byteLength": len(buf)}]}, buf))
put("glb", "json-only-data-uri", glb(gltf(data_uri), None))
put("glb", "external-buffer-missing", glb(gltf("quad.bin"), None))

# --- Scenes -----------------------------------------------------------------------------------

for toml in sorted(SCENES.rglob("*.toml")):
    # The million-triangle benchmark sphere takes a second per input: not a seed.
    if toml.name == "sphere-1m.toml":
        continue
    name = str(toml.relative_to(SCENES)).replace("/", "-")
    (CORPUS / "scene").mkdir(parents=True, exist_ok=True)
    shutil.copyfile(toml, CORPUS / "scene" / name)
