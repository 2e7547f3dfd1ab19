"""Meshes from numpy, files, primitives, trimesh and meshio: vertices and faces preserved."""

from __future__ import annotations

import numpy as np
import pytest

import litpipe

trimesh = pytest.importorskip("trimesh")
meshio = pytest.importorskip("meshio")


def test_from_arrays_keeps_everything():
    v = np.random.default_rng(1).normal(size=(50, 3))
    f = np.random.default_rng(2).integers(0, 50, size=(80, 3))
    n = np.tile([[0.0, 0.0, 2.0]], (50, 1))
    m = litpipe.Mesh.from_arrays(v, f, normals=n)
    assert m.vertices.dtype == np.float32 and m.vertices.shape == (50, 3)
    assert np.array_equal(m.vertices, v.astype(np.float32))
    assert m.faces.dtype == np.int64 and np.array_equal(m.faces, f)
    assert np.allclose(m.normals, [[0, 0, 1]])  # normalised
    assert m.n_vertices == 50 and m.n_faces == 80 and m.kind == "arrays"
    with pytest.raises(ValueError, match="read-only"):
        m.vertices[0, 0] = 1.0
    # Lists, Fortran order, strided views and other int/float dtypes are fine.
    assert litpipe.Mesh.from_arrays(v.tolist(), f.tolist()) == litpipe.Mesh.from_arrays(v, f)
    assert litpipe.Mesh.from_arrays(np.asfortranarray(v), f[:, ::-1][:, ::-1].astype(np.uint16)) == litpipe.Mesh.from_arrays(v, f)
    assert litpipe.Mesh.from_arrays(v.astype(np.float32), f.astype(np.int32)) == litpipe.Mesh.from_arrays(v, f)


def test_trimesh_round_trip():
    t = trimesh.creation.icosphere(subdivisions=2)
    m = litpipe.Mesh.from_trimesh(t)
    assert np.array_equal(m.vertices, np.asarray(t.vertices, dtype=np.float32))
    assert np.array_equal(m.faces, t.faces)
    assert m.normals is None
    back = m.to_trimesh()
    assert isinstance(back, trimesh.Trimesh)
    assert np.array_equal(back.vertices, m.vertices) and np.array_equal(back.faces, t.faces)
    assert litpipe.Mesh.from_trimesh(back) == m
    with_normals = litpipe.Mesh.from_trimesh(t, vertex_normals=True)
    assert np.allclose(with_normals.normals, t.vertex_normals, atol=1e-6)
    assert np.allclose(with_normals.to_trimesh().vertex_normals, t.vertex_normals, atol=1e-6)


def test_trimesh_scene_and_quick_look():
    box = trimesh.creation.box()
    scene = trimesh.Scene([box, trimesh.creation.icosphere().apply_translation([3, 0, 0])])
    m = litpipe.Mesh.from_trimesh(scene)
    assert m.n_faces == len(box.faces) + len(trimesh.creation.icosphere().faces)
    image = litpipe.render(box, width=96, height=72)
    assert image.shape == (72, 96, 3) and image.any()
    assert np.array_equal(image, litpipe.render(litpipe.Mesh.from_trimesh(box), width=96, height=72))
    obj = litpipe.Object(box)
    assert obj.mesh == litpipe.Mesh.from_trimesh(box)


def test_meshio_round_trip(tmp_path):
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]], dtype=np.float64)
    tris = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])
    quads = np.array([[0, 3, 2, 1]])
    mm = meshio.Mesh(points, [("triangle", tris), ("quad", quads), ("vertex", np.array([[0]]))])
    m = litpipe.Mesh.from_meshio(mm)
    assert np.array_equal(m.vertices, points.astype(np.float32))
    assert np.array_equal(m.faces, np.vstack([tris, [[0, 3, 2], [0, 2, 1]]]))
    back = m.to_meshio()
    assert np.array_equal(back.points, m.vertices)
    assert [c.type for c in back.cells] == ["triangle"]
    assert np.array_equal(back.cells[0].data, m.faces)
    assert litpipe.Mesh.from_meshio(back) == m
    # Through a file written by meshio and read by litpipe's OBJ reader.
    path = tmp_path / "m.obj"
    meshio.write(path, back)
    from_file = litpipe.Mesh.from_file(path)
    # The OBJ reader numbers vertices in the order the faces first use them, so compare the
    # triangles' corners rather than the arrays.
    assert np.array_equal(from_file.vertices[from_file.faces], m.vertices[m.faces])
    # Normals from point data, by name.
    normals = np.tile([[0, 0, 1.0]], (5, 1))
    withn = litpipe.Mesh.from_meshio(meshio.Mesh(points, [("triangle", tris)], point_data={"Normals": normals}), normals="Normals")
    assert np.allclose(withn.normals, normals)
    with pytest.raises(ValueError, match=r'the meshio mesh has no point_data "nope"; it has: \[Normals\]'):
        litpipe.Mesh.from_meshio(meshio.Mesh(points, [("triangle", tris)], point_data={"Normals": normals}), normals="nope")
    with pytest.raises(ValueError, match="the meshio mesh has no triangle or quad cells"):
        litpipe.Mesh.from_meshio(meshio.Mesh(points, [("line", np.array([[0, 1]]))]))


def test_primitives():
    assert set(litpipe.PRIMITIVES) == {"sphere", "icosphere", "cube", "plane", "cylinder", "cone", "torus", "teapot"}
    for name in litpipe.PRIMITIVES:
        m = litpipe.Mesh.primitive(name)
        assert m.kind == "primitive" and m.primitive_name == name and m.n_faces > 0
        assert m.normals is not None and np.allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-5)
    s = litpipe.Mesh.primitive("sphere", segments=8, rings=4, radius=2.0)
    assert s.parameters == {"radius": 2.0, "segments": 8, "rings": 4}
    lo, hi = s.bounds
    assert np.allclose(lo, (-2, -2, -2), atol=1e-5) and np.allclose(hi, (2, 2, 2), atol=1e-5)
    assert litpipe.Mesh.primitive("cylinder", caps=False).n_faces < litpipe.Mesh.primitive("cylinder").n_faces
    assert "sphere" in repr(s) and "segments=8" in repr(s)
    facets = s.with_normals("face")
    assert facets.n_vertices == 3 * facets.n_faces and facets.kind == "arrays"


def test_file_mesh(pyramid_obj):
    m = litpipe.Mesh.from_file(pyramid_obj)
    assert m.kind == "file" and m.path.name == "pyramid.obj" and m.path.is_absolute()
    assert m.n_vertices == 5 and m.n_faces == 6  # the quad is split
    assert m.normals is None
    assert litpipe.Object(str(pyramid_obj)).mesh == m
