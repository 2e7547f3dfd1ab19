"""Every mesh format litpipe reads, against trimesh reading the same file: the same positions,
triangles, colours and texture coordinates. The fixtures are written by trimesh (binary PLY,
binary STL, GLB, glTF with an embedded buffer, OBJ) from an icosphere with vertex colours; the
real files are those beside the repository checkout (``../shared/data/real-meshes``, see its
MANIFEST.md). trimesh loads with ``process=False`` so that it neither merges nor reorders
vertices."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import litpipe

trimesh = pytest.importorskip("trimesh")


def f32(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float32)


def corners(vertices, faces) -> np.ndarray:
    """Each triangle's three corner positions, (M, 3, 3): compares triangles whatever the
    vertex numbering (STL is welded by litpipe and not by trimesh)."""
    return np.asarray(vertices)[np.asarray(faces)]


def triangle_set(vertices, faces) -> np.ndarray:
    """The triangles' corners as a sorted (M, 9) array, each triangle rotated (keeping its
    winding) to start at its smallest corner: the same triangles in any order, from any
    corner."""
    c = corners(vertices, faces).astype(np.float64)
    first = np.array([np.lexsort(t.T[::-1])[0] for t in c])
    rolled = np.stack([np.roll(t, -k, axis=0) for t, k in zip(c, first)]).reshape(len(c), 9)
    return rolled[np.lexsort(rolled.T[::-1])]


def colors_255(t) -> np.ndarray:
    """trimesh's vertex colours (uint8 RGBA) as litpipe's linear RGB floats."""
    assert t.visual.kind == "vertex", f"trimesh read no vertex colours (visual kind {t.visual.kind!r})"
    return np.asarray(t.visual.vertex_colors)[:, :3].astype(np.float32) / np.float32(255)


def load_trimesh(path: Path, **kwargs):
    return trimesh.load(str(path), process=False, **kwargs)


@pytest.fixture
def colored_sphere():
    """An icosphere (162 vertices, 320 triangles) with random opaque vertex colours."""
    t = trimesh.creation.icosphere(subdivisions=2)
    rng = np.random.default_rng(7)
    rgba = rng.integers(0, 256, size=(len(t.vertices), 4), dtype=np.uint8)
    rgba[:, 3] = 255
    t.visual.vertex_colors = rgba
    assert t.visual.kind == "vertex"
    return t


# --- files trimesh writes --------------------------------------------------------------------


def test_binary_ply_written_by_trimesh(colored_sphere, tmp_path):
    path = tmp_path / "sphere.ply"
    path.write_bytes(colored_sphere.export(file_type="ply", encoding="binary"))
    assert b"format binary_little_endian" in path.read_bytes()[:200]
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path)
    assert ours.kind == "file" and ours.n_vertices == 162 and ours.n_faces == 320
    assert np.array_equal(ours.vertices, f32(theirs.vertices))
    assert np.array_equal(ours.vertices, f32(colored_sphere.vertices))
    assert np.array_equal(ours.faces, theirs.faces)
    assert np.array_equal(ours.faces, colored_sphere.faces)
    assert ours.colors is not None and ours.colors.dtype == np.float32 and ours.colors.shape == (162, 3)
    assert np.allclose(ours.colors, colors_255(theirs), rtol=0, atol=1e-6)
    assert np.allclose(ours.colors, colors_255(colored_sphere), rtol=0, atol=1e-6)
    assert ours.uvs is None


def test_binary_stl_written_by_trimesh(colored_sphere, tmp_path):
    path = tmp_path / "sphere.stl"
    path.write_bytes(colored_sphere.export(file_type="stl"))
    assert path.stat().st_size == 84 + 50 * 320  # binary
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path)
    assert ours.n_faces == len(theirs.faces) == 320
    # litpipe welds the corners (162 vertices), trimesh with process=False does not (960).
    assert ours.n_vertices == 162 and len(theirs.vertices) == 960
    assert np.array_equal(corners(ours.vertices, ours.faces), f32(corners(theirs.vertices, theirs.faces)))
    assert np.array_equal(corners(ours.vertices, ours.faces), f32(corners(colored_sphere.vertices, colored_sphere.faces)))
    assert ours.colors is None and ours.uvs is None


def test_glb_written_by_trimesh(colored_sphere, tmp_path):
    path = tmp_path / "sphere.glb"
    path.write_bytes(colored_sphere.export(file_type="glb"))
    assert path.read_bytes()[:4] == b"glTF"
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path, force="mesh")
    assert ours.n_vertices == 162 and ours.n_faces == 320
    assert np.array_equal(ours.vertices, f32(theirs.vertices))
    assert np.array_equal(ours.vertices, f32(colored_sphere.vertices))
    assert np.array_equal(ours.faces, theirs.faces)
    assert np.allclose(ours.colors, colors_255(theirs), rtol=0, atol=1e-6)
    assert np.allclose(ours.colors, colors_255(colored_sphere), rtol=0, atol=1e-6)


def test_gltf_with_embedded_buffer_written_by_trimesh(colored_sphere, tmp_path):
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(colored_sphere), embed_buffers=True)
    assert list(files) == ["model.gltf"]
    path = tmp_path / "sphere.gltf"
    path.write_bytes(files["model.gltf"])
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path, force="mesh")
    assert np.array_equal(ours.vertices, f32(theirs.vertices))
    assert np.array_equal(ours.faces, theirs.faces)
    assert np.allclose(ours.colors, colors_255(theirs), rtol=0, atol=1e-6)
    # The same data as the GLB.
    glb = tmp_path / "sphere.glb"
    glb.write_bytes(colored_sphere.export(file_type="glb"))
    assert litpipe.Mesh.from_file(glb) == ours


def test_obj_written_by_trimesh(colored_sphere, tmp_path):
    path = tmp_path / "sphere.obj"
    path.write_text(colored_sphere.export(file_type="obj", include_normals=False))
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path)
    assert ours.n_faces == len(theirs.faces) == 320
    assert np.array_equal(corners(ours.vertices, ours.faces), f32(corners(theirs.vertices, theirs.faces)))
    # OBJ colours are written as decimal fractions; both readers read the same text.
    assert ours.colors is not None
    ours_corner_colors = corners(ours.colors, ours.faces)
    theirs_corner_colors = corners(colors_255(theirs), theirs.faces)
    assert np.allclose(ours_corner_colors, theirs_corner_colors, rtol=0, atol=2.5e-3)


# --- the real files --------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["test_pos_color.ply", "test_pos_color_ascii.ply", "test_pos_color_big_endian.ply"])
def test_real_ply_with_colours(real_meshes, name):
    path = real_meshes / "ply" / name
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path)
    assert ours.n_vertices == 114 and ours.n_faces == 224
    assert np.array_equal(ours.vertices, f32(theirs.vertices))
    assert np.array_equal(ours.faces, theirs.faces)
    assert np.allclose(ours.colors, colors_255(theirs), rtol=0, atol=1e-6)
    assert len(np.unique(ours.colors, axis=0)) == 20  # as the manifest counts
    # All three files hold the same sphere (the ASCII file's positions to its 6 digits).
    binary = litpipe.Mesh.from_file(real_meshes / "ply" / "test_pos_color.ply")
    assert np.array_equal(ours.faces, binary.faces) and np.array_equal(ours.colors, binary.colors)
    assert np.allclose(ours.vertices, binary.vertices, rtol=1e-5, atol=1e-6)
    if "ascii" not in name:
        assert ours == binary


def test_real_ply_with_normals_uvs_and_quads(real_meshes):
    path = real_meshes / "ply" / "suzanne.ply"
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path)
    assert ours.n_vertices == 1966 and ours.n_faces == 968  # quads split
    assert np.array_equal(ours.vertices, f32(theirs.vertices))
    # trimesh lists the triangles before the split quads, and starts them at another corner.
    assert np.array_equal(triangle_set(ours.vertices, ours.faces), triangle_set(f32(theirs.vertices), theirs.faces))
    assert ours.normals is not None
    assert ours.uvs is not None and np.allclose(ours.uvs, theirs.visual.uv, rtol=0, atol=1e-6)


@pytest.mark.parametrize("name", ["stl/Spider_binary.stl", "stl/Spider_ascii.stl", "derived/Spider_ascii.trimesh_binary.stl"])
def test_real_stl(real_meshes, name):
    path = real_meshes / name
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path)
    assert ours.n_faces == len(theirs.faces) == 1368
    assert ours.n_vertices == 722  # welded, as the manifest counts
    assert np.array_equal(corners(ours.vertices, ours.faces), f32(corners(theirs.vertices, theirs.faces)))


@pytest.mark.parametrize("name", ["glb/Duck.glb", "gltf/Duck.gltf", "derived/Duck.trimesh.glb"])
def test_real_duck(real_meshes, name):
    path = real_meshes / name
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path, force="mesh")
    assert ours.n_vertices == len(theirs.vertices) == 2399
    assert ours.n_faces == len(theirs.faces) == 4212
    # Node transforms (a 0.01 scale) applied by both, litpipe in f32, trimesh in f64.
    scale = np.abs(theirs.vertices).max()
    assert np.allclose(ours.vertices, theirs.vertices, rtol=0, atol=1e-6 * scale)
    assert np.array_equal(ours.faces, theirs.faces)
    # Texture coordinates, (0, 0) at the image's bottom-left in both.
    assert ours.uvs is not None and np.allclose(ours.uvs, theirs.visual.uv, rtol=0, atol=1e-6)
    assert ours.colors is None
    # The GLB and the embedded glTF are the same mesh.
    assert np.allclose(ours.vertices, litpipe.Mesh.from_file(real_meshes / "glb" / "Duck.glb").vertices, rtol=0, atol=1e-6 * scale)


def test_real_gltf_vertex_colours(real_meshes):
    path = real_meshes / "gltf" / "BoxVertexColors.gltf"
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path, force="mesh")
    assert ours.n_vertices == len(theirs.vertices) and ours.n_faces == len(theirs.faces) == 12
    assert np.allclose(ours.vertices, theirs.vertices, rtol=0, atol=1e-6)
    assert np.array_equal(ours.faces, theirs.faces)
    # trimesh keeps them as bytes: compare to its rounding.
    assert np.allclose(ours.colors, colors_255(theirs), rtol=0, atol=0.5 / 255 + 1e-6)


def test_real_glb_with_a_node_hierarchy(real_meshes):
    """CesiumMilkTruck: a wheel mesh drawn by two nodes, quaternion rotations under matrix
    translations; both readers place every drawn triangle the same (as sets of triangles: the
    readers may order the nodes differently)."""
    path = real_meshes / "glb" / "CesiumMilkTruck.glb"
    ours = litpipe.Mesh.from_file(path)
    theirs = load_trimesh(path, force="mesh")
    assert ours.n_faces == len(theirs.faces) == 3624

    assert np.allclose(triangle_set(ours.vertices, ours.faces), triangle_set(theirs.vertices, theirs.faces), rtol=0, atol=1e-5)


# --- trimesh objects converted -----------------------------------------------------------------


def test_trimesh_vertex_colours_converted(colored_sphere):
    m = litpipe.Mesh.from_trimesh(colored_sphere)
    assert np.array_equal(m.vertices, f32(colored_sphere.vertices)) and np.array_equal(m.faces, colored_sphere.faces)
    assert np.allclose(m.colors, colors_255(colored_sphere), rtol=0, atol=1e-7)
    assert m.material is None
    back = m.to_trimesh()
    assert back.visual.kind == "vertex"
    assert np.array_equal(np.asarray(back.visual.vertex_colors)[:, :3], np.asarray(colored_sphere.visual.vertex_colors)[:, :3])
    assert litpipe.Mesh.from_trimesh(back) == m
    # A plain trimesh has no colours.
    plain = litpipe.Mesh.from_trimesh(trimesh.creation.icosphere())
    assert plain.colors is None and plain.uvs is None and plain.material is None


def test_trimesh_face_colours():
    box = trimesh.creation.box()
    box.visual.face_colors = [255, 0, 51, 255]
    uniform = litpipe.Mesh.from_trimesh(box)
    assert uniform.colors is None and uniform.n_vertices == 8
    assert np.allclose(uniform.material.diffuse_color, (1, 0, 0.2))
    assert np.allclose(uniform.material.ambient_color, (1, 0, 0.2))
    # An object given the mesh and no material takes it; one given a material keeps its own.
    assert np.allclose(litpipe.Object(uniform).material.diffuse_color, (1, 0, 0.2))
    assert np.allclose(litpipe.Object(box).material.diffuse_color, (1, 0, 0.2))
    grey = litpipe.Material(color=(0.5, 0.5, 0.5))
    assert litpipe.Object(uniform, grey).material == grey
    # Differing face colours: one vertex per corner with its face's colour.
    box.visual.face_colors = np.array([[255, 0, 0, 255], [0, 255, 0, 255]] * 6, dtype=np.uint8)
    split = litpipe.Mesh.from_trimesh(box)
    assert split.n_vertices == 36 and split.n_faces == 12 and split.material is None
    assert np.array_equal(corners(split.vertices, split.faces), f32(corners(box.vertices, box.faces)))
    assert np.array_equal(split.colors[split.faces[1]], np.tile(f32([0, 1, 0]), (3, 1)))


def test_trimesh_material_colour_renders():
    box = trimesh.creation.box()
    box.visual.face_colors = [230, 40, 20, 255]
    red = litpipe.render(box, width=64, height=48).reshape(-1, 3).astype(int)
    grey = litpipe.render(trimesh.creation.box(), width=64, height=48).reshape(-1, 3).astype(int)
    lit = grey.sum(axis=1) > 0
    assert lit.sum() > 100 and np.array_equal(lit, red.sum(axis=1) > 0)
    # The red material, not the neutral grey.
    assert (red[lit, 0] - red[lit, 1]).mean() > 60
    assert abs((grey[lit, 0] - grey[lit, 1]).mean()) < 10


def test_trimesh_scene_from_a_glb(real_meshes):
    """trimesh.load gives a Scene for a GLB: its geometries are placed by their nodes and
    concatenated, with the same positions and triangles as litpipe's own reader."""
    path = real_meshes / "glb" / "Duck.glb"
    scene = load_trimesh(path)
    assert isinstance(scene, trimesh.Scene)
    converted = litpipe.Mesh.from_trimesh(scene)
    read = litpipe.Mesh.from_file(path)
    scale = np.abs(read.vertices).max()
    assert np.allclose(converted.vertices, read.vertices, rtol=0, atol=1e-6 * scale)
    assert np.array_equal(converted.faces, read.faces)
    assert np.allclose(converted.uvs, read.uvs, rtol=0, atol=1e-6)
    # The duck has a texture and no base colour factor: no material colour.
    assert converted.material is None and converted.colors is None


def test_trimesh_scene_of_differently_coloured_parts(real_meshes):
    """One glTF mesh with three primitives of three materials (green, blue, red): each part's
    material colour goes to its vertices."""
    scene = load_trimesh(real_meshes / "gltf" / "rgb_cube_with_primitives.gltf")
    m = litpipe.Mesh.from_trimesh(scene)
    assert m.n_faces == 12 and m.material is None
    assert {tuple(c) for c in np.round(m.colors, 3)} == {(0, 1, 0), (0, 0, 1), (1, 0, 0)}
    read = litpipe.Mesh.from_file(real_meshes / "gltf" / "rgb_cube_with_primitives.gltf")
    assert np.allclose(corners(m.vertices, m.faces), corners(read.vertices, read.faces), atol=1e-6)


def test_trimesh_scene_with_transforms():
    a = trimesh.creation.box()
    a.visual.face_colors = [255, 0, 0, 255]
    b = trimesh.creation.icosphere(subdivisions=1)
    scene = trimesh.Scene()
    scene.add_geometry(a, node_name="a", transform=trimesh.transformations.translation_matrix([3, 0, 0]))
    scene.add_geometry(b, node_name="b", transform=trimesh.transformations.scale_matrix(2.0))
    m = litpipe.Mesh.from_trimesh(scene)
    assert m.n_faces == len(a.faces) + len(b.faces)
    placed = np.vstack([a.vertices + [3, 0, 0], 2 * b.vertices])
    assert np.allclose(np.sort(m.vertices, axis=0), np.sort(f32(placed), axis=0), atol=1e-6)
    assert np.allclose(triangle_set(m.vertices, m.faces), triangle_set(placed, np.vstack([a.faces, b.faces + 8])), atol=1e-6)
    # The box keeps its red, the uncoloured sphere white (the object's material then decides).
    box_rows = np.isclose(m.vertices[:, 0], 3.5) | np.isclose(m.vertices[:, 0], 2.5)
    assert np.array_equal(m.colors[box_rows], np.tile(f32([1, 0, 0]), (box_rows.sum(), 1)))
    assert np.array_equal(m.colors[~box_rows], np.ones(((~box_rows).sum(), 3), np.float32))


# --- colours and texture coordinates from arrays ---------------------------------------------


def test_colors_and_uvs_from_arrays(tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    f = np.array([[0, 1, 2], [1, 3, 2]])
    c = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0.5, 0.5]])
    uv = np.array([[0, 0], [1, 0], [0, 1], [1, 1]])
    m = litpipe.Mesh(v, f, colors=c, uvs=uv)
    assert m == litpipe.Mesh.from_arrays(v, f, colors=c, uvs=uv)
    assert m.colors.dtype == np.float32 and np.array_equal(m.colors, f32(c))
    assert m.uvs.dtype == np.float32 and m.uvs.shape == (4, 2) and np.array_equal(m.uvs, f32(uv))
    with pytest.raises(ValueError, match="read-only"):
        m.colors[0, 0] = 0
    # uint8 colours are over 255.
    as_bytes = litpipe.Mesh(v, f, colors=np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [51, 51, 51]], dtype=np.uint8))
    assert np.allclose(as_bytes.colors, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.2, 0.2, 0.2]])
    assert "colors" in repr(m) and "uvs" in repr(m)
    assert m != litpipe.Mesh(v, f)
    with pytest.raises(ValueError, match=r"colors must have one row per vertex: 4 vertices but 3 colors"):
        litpipe.Mesh(v, f, colors=c[:3])
    with pytest.raises(ValueError, match=r"uvs must have shape \(N, 2\)"):
        litpipe.Mesh(v, f, uvs=c)
    with pytest.raises(ValueError, match="colour"):
        litpipe.Mesh(v, f, colors=[[np.nan, 0, 0]] * 4)
    with pytest.raises(TypeError, match="colors must be an array of floats"):
        litpipe.Mesh(v, f, colors=[["a", "b", "c"]] * 4)
    # Kept through normals, scene files and renders.
    assert np.array_equal(m.with_normals("face").colors[m.with_normals("face").faces], corners(f32(c), f))
    scene = litpipe.Scene.from_mesh(m, width=32, height=24)
    scene.to_toml(tmp_path / "s.toml")
    again = litpipe.Scene.from_toml(tmp_path / "s.toml")
    assert np.array_equal(again.objects[0].mesh.colors, m.colors)
    assert np.array_equal(again.objects[0].mesh.uvs, m.uvs)
    assert scene.render().shape == (24, 32, 3)


def test_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\nnope\n")
    with pytest.raises(ValueError, match="bad.ply"):
        litpipe.Mesh.from_file(bad)
    short = tmp_path / "short.stl"
    short.write_bytes(b"\0" * 90)
    with pytest.raises(ValueError, match="short.stl"):
        litpipe.Mesh.from_file(short)
    with pytest.raises(FileNotFoundError):
        litpipe.Mesh.from_file(tmp_path / "missing.glb")
    with pytest.raises(ValueError, match="unsupported mesh format"):
        litpipe.Mesh.from_file(tmp_path / "x.fbx")
