"""A mesh file's own materials (MTL, glTF) in Python, as the scene contract gives them to a scene
file's object without ``material``: ``Object(path)``, ``Object(Mesh.from_file(path))`` and
``Scene.add(path)`` draw each triangle with its file's material, one core object per material,
exactly as ``litpipe render`` draws the same file in a scene file (compared byte for byte); a
``material`` overrides them all; ``Scene.to_toml`` and ``Scene.from_toml`` keep that meaning.
Also ``Mesh.to_meshio`` / ``from_meshio`` with vertex colours and texture coordinates."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import litpipe
from conftest import read_png, run_cli

meshio = pytest.importorskip("meshio")

# Two unit quads side by side in the z = 0 plane, facing +z (the camera): the left one in
# material "red" (Kd red), the right one in "blue" (Kd blue). No ambient or specular colour,
# so a lit pixel is Kd times the light.
QUADS_OBJ = """\
mtllib quads.mtl
v -2.1 -1 0
v -0.1 -1 0
v -0.1 1 0
v -2.1 1 0
v 0.1 -1 0
v 2.1 -1 0
v 2.1 1 0
v 0.1 1 0
usemtl red
f 1 2 3 4
usemtl blue
f 5 6 7 8
"""
QUADS_MTL = """\
newmtl red
Ka 0 0 0
Kd 1 0 0
Ks 0 0 0
newmtl blue
Ka 0 0 0
Kd 0 0 1
Ks 0 0 0
"""

W, H = 160, 80

# The scene both sides render: a camera on +z, one light from the camera, no ambient light.
SCENE_HEAD = f"""\
[render]
width = {W}
height = {H}

[camera]
eye = [0.0, 0.0, 6.0]
target = [0.0, 0.0, 0.0]
fov_y = 40.0

[[lights]]
kind = "directional"
direction = [0.0, 0.0, -1.0]
intensity = [0.9, 0.9, 0.9]
"""


def python_scene(*objects: litpipe.Object) -> litpipe.Scene:
    """The scene of SCENE_HEAD, built in Python."""
    return litpipe.Scene(
        width=W,
        height=H,
        camera=litpipe.Camera(eye=(0, 0, 6), target=(0, 0, 0), fov_y=40),
        lights=[litpipe.Light.directional(direction=(0, 0, -1), intensity=(0.9, 0.9, 0.9))],
        objects=list(objects),
    )


def cli_render(cli: Path, tmp_path: Path, *args: str) -> np.ndarray:
    out = tmp_path / "cli.png"
    run_cli(cli, "render", *args, "-o", str(out))
    return read_png(out)


@pytest.fixture
def quads(tmp_path: Path) -> Path:
    (tmp_path / "quads.mtl").write_text(QUADS_MTL)
    path = tmp_path / "quads.obj"
    path.write_text(QUADS_OBJ)
    return path


def write_scene(tmp_path: Path, objects_toml: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(SCENE_HEAD + objects_toml)
    return path


def halves(image: np.ndarray):
    """The quads' pixels: the left quad's centre region and the right one's."""
    # The quads cover columns 42..78 and 82..118, rows 22..58 (x from -4.37 to 4.37 and y from
    # -2.18 to 2.18 across the image).
    left = image[30:50, 48:72].reshape(-1, 3)
    right = image[30:50, 88:112].reshape(-1, 3)
    return left, right


def test_mesh_exposes_the_file_materials(quads):
    mesh = litpipe.Mesh.from_file(quads)
    names = [m.name for m in mesh.materials]
    assert names == ["red", "blue"]
    red, blue = mesh.materials
    assert red.diffuse_color == (1.0, 0.0, 0.0) and red.kd == 1.0
    assert blue.diffuse_color == (0.0, 0.0, 1.0)
    ids = mesh.material_ids
    assert ids.dtype == np.int64 and ids.shape == (mesh.n_faces,) == (4,)
    assert ids.tolist() == [0, 0, 1, 1]
    assert not ids.flags.writeable
    # Copies: editing one changes nothing the mesh draws.
    red.diffuse_color = (0, 1, 0)
    assert mesh.materials[0].diffuse_color == (1.0, 0.0, 0.0)
    assert "2 file materials" in repr(mesh)
    # Meshes without file materials.
    sphere = litpipe.Mesh.primitive("sphere")
    assert sphere.materials == [] and sphere.material_ids is None


def test_a_missing_mtl_is_a_warning(tmp_path):
    path = tmp_path / "lost.obj"
    path.write_text(QUADS_OBJ.replace("quads.mtl", "lost.mtl"))
    with pytest.warns(UserWarning, match=r"lost\.mtl.*default material"):
        mesh = litpipe.Mesh.from_file(path)
    assert mesh.materials == [] and mesh.material_ids is None
    assert litpipe.Object(mesh).material == litpipe.Material()
    scene_file = write_scene(tmp_path, '\n[[objects]]\nmesh = "lost.obj"\n')
    with pytest.warns(UserWarning, match=r"lost\.mtl"):
        litpipe.Scene.from_toml(scene_file)


def test_object_without_material_draws_the_file_materials_as_the_cli_does(cli, quads, tmp_path):
    scene_file = write_scene(tmp_path, '\n[[objects]]\nmesh = "quads.obj"\n')
    expected = cli_render(cli, tmp_path, str(scene_file))

    # The two colours, each on its own quad.
    left, right = halves(expected)
    assert (left[:, 0] > 100).all() and (left[:, 1:] == 0).all()
    assert (right[:, 2] > 100).all() and (right[:, :2] == 0).all()

    obj = litpipe.Object(quads)
    assert obj.material is None
    for image in (
        python_scene(obj).render(),
        python_scene(litpipe.Object(str(quads))).render(),
        python_scene(litpipe.Object(litpipe.Mesh.from_file(quads))).render(),
        litpipe.Scene.from_toml(scene_file).render(),
    ):
        assert image.shape == expected.shape
        assert np.array_equal(image, expected)
    scene = python_scene()
    added = scene.add(quads)
    assert added.material is None
    assert np.array_equal(scene.render(), expected)


def test_material_overrides_the_file_materials(cli, quads, tmp_path):
    scene_file = write_scene(
        tmp_path,
        '\n[materials.green]\ncolor = [0.0, 1.0, 0.0]\nks = 0.0\n\n[[objects]]\nmesh = "quads.obj"\nmaterial = "green"\n',
    )
    expected = cli_render(cli, tmp_path, str(scene_file))
    green = litpipe.Material(color=(0, 1, 0), ks=0)
    image = python_scene(litpipe.Object(quads, material=green)).render()
    assert np.array_equal(image, expected)
    for half in halves(image):
        assert (half[:, 1] > 50).all() and (half[:, [0, 2]] == 0).all()

    # Setting a material overrides; setting None gives the file's materials back.
    obj = litpipe.Object(quads)
    obj.material = green
    assert np.array_equal(python_scene(obj).render(), expected)
    obj.material = None
    assert obj.material is None
    left, right = halves(python_scene(obj).render())
    assert (left[:, 0] > 100).all() and (right[:, 2] > 100).all()
    # A mesh without file materials still gets a default Material for None.
    sphere = litpipe.Object("sphere")
    sphere.material = None
    assert sphere.material == litpipe.Material()


def test_scene_file_objects_stay_one_object_each(quads, tmp_path):
    scene_file = write_scene(
        tmp_path,
        '\n[materials.gold]\ncolor = [1.0, 0.8, 0.2]\n'
        '\n[[objects]]\nmesh = "quads.obj"\n'
        '\n[[objects]]\nmesh = "sphere"\nmaterial = "gold"\ntranslate = [0.0, 0.0, -3.0]\n'
        '\n[[objects]]\nmesh = "quads.obj"\nmaterial = "gold"\ntranslate = [0.0, 0.0, -1.0]\n',
    )
    scene = litpipe.Scene.from_toml(scene_file)
    # Three entries, however many materials the file has.
    assert len(scene.objects) == 3
    file_obj, sphere, gold_quads = scene.objects
    assert file_obj.material is None and file_obj.mesh.kind == "file"
    assert [m.name for m in file_obj.mesh.materials] == ["red", "blue"]
    assert sphere.material.name == "gold" and gold_quads.material.name == "gold"
    assert sphere.material is gold_quads.material
    assert gold_quads.translate == (0.0, 0.0, -1.0)


def test_to_toml_round_trip_keeps_the_file_materials(cli, quads, tmp_path):
    gold = litpipe.Material(color=(1, 0.8, 0.2), name="gold")
    scene = python_scene(
        litpipe.Object(quads),
        litpipe.Object(quads, material=gold, translate=(0, 0, -1)),
    )
    path = tmp_path / "written.toml"
    text = scene.to_toml(path)
    # The first object names no material: it reads back with the file's.
    blocks = text.split("[[objects]]")[1:]
    assert len(blocks) == 2
    assert "material" not in blocks[0] and 'material = "gold"' in blocks[1]
    assert "[materials.gold]" in text and "[materials.red]" not in text

    back = litpipe.Scene.from_toml(path)
    assert len(back.objects) == 2
    assert back.objects[0].material is None
    assert back.objects[1].material.name == "gold"
    assert back == scene
    image = scene.render()
    assert np.array_equal(back.render(), image)
    # And the CLI reads the written file the same way.
    assert np.array_equal(cli_render(cli, tmp_path, str(path)), image)
    # Written again, the same text.
    assert back.to_toml(path) == text


def test_quick_look_is_one_object_with_the_file_materials(cli, quads, tmp_path):
    expected = cli_render(cli, tmp_path, str(quads), "--width", "200", "--height", "150")
    scene = litpipe.Scene.load(quads, width=200, height=150)
    assert len(scene.objects) == 1 and scene.objects[0].material is None
    assert np.array_equal(scene.render(), expected)
    mesh = litpipe.Mesh.from_file(quads)
    assert np.array_equal(litpipe.Scene.from_mesh(mesh, width=200, height=150).render(), expected)
    assert np.array_equal(litpipe.render(quads, width=200, height=150), expected)
    # Its TOML has one object, without material.
    text = scene.to_toml(tmp_path / "look.toml")
    assert text.count("[[objects]]") == 1 and "\nmaterial" not in text


def test_errors_name_the_python_object(quads):
    shiny = litpipe.Material()
    scene = python_scene(litpipe.Object(quads), litpipe.Object("sphere", material=shiny))
    shiny.shininess = math.inf
    # objects[1] is the sphere, though the quads before it are two core objects.
    with pytest.raises(ValueError, match=r"objects\[1\]\.material\.shininess"):
        scene.render()
    with pytest.raises(ValueError, match=r"objects\[1\]\.material\.shininess"):
        scene.to_toml()


def framing_toml(mesh: litpipe.Mesh, objects_toml: str) -> str:
    """A scene file looking at the mesh's bounds from the front, above and to the right."""
    lo, hi = (np.array(b) for b in mesh.bounds)
    centre = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo)) / 2
    eye = centre + radius * 2.8 * np.array([0.5, 0.4, 0.77])
    f = lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]"  # noqa: E731
    return f"""\
[render]
width = 240
height = 180

[camera]
eye = {f(eye)}
target = {f(centre)}
fov_y = 40.0
near = {radius * 0.2!r}
far = {radius * 8!r}

[ambient]
intensity = [0.3, 0.3, 0.3]

[[lights]]
kind = "directional"
direction = [-0.4, -0.8, -0.5]
intensity = [0.9, 0.9, 0.9]
{objects_toml}"""


@pytest.mark.parametrize(
    "relative, names",
    [
        ("obj/spider/spider.obj", None),
        ("gltf/rgb_cube_with_primitives.gltf", ["Green", "Blue", "Red"]),
    ],
)
def test_real_files_render_as_the_cli_renders_them(cli, real_meshes, tmp_path, relative, names):
    path = (real_meshes / relative).resolve()
    mesh = litpipe.Mesh.from_file(path)
    if names is not None:
        assert [m.name for m in mesh.materials] == names
    ids = mesh.material_ids
    used = sorted(set(ids.tolist()))
    assert len(used) >= 3, f"{relative} should use several materials, uses {used}"

    scene_file = tmp_path / "real.toml"
    scene_file.write_text(framing_toml(mesh, f'\n[[objects]]\nmesh = "{path.as_posix()}"\n'))
    expected = cli_render(cli, tmp_path, str(scene_file))

    from_toml = litpipe.Scene.from_toml(scene_file)
    assert len(from_toml.objects) == 1 and from_toml.objects[0].material is None
    assert np.array_equal(from_toml.render(), expected)
    # The same scene built in Python, with Object(path) and with Object(Mesh).
    scene = from_toml.copy()
    scene.objects = [litpipe.Object(path)]
    assert np.array_equal(scene.render(), expected)
    scene.objects = [litpipe.Object(mesh)]
    assert np.array_equal(scene.render(), expected)

    # The materials show: one material for all draws another image, and the CLI agrees.
    grey = litpipe.Material(color=(0.7, 0.7, 0.7))
    scene.objects = [litpipe.Object(mesh, material=grey)]
    overridden = scene.render()
    assert not np.array_equal(overridden, expected)
    grey_file = tmp_path / "grey.toml"
    grey_file.write_text(
        framing_toml(
            mesh,
            f'\n[materials.grey]\ncolor = [0.7, 0.7, 0.7]\n\n[[objects]]\nmesh = "{path.as_posix()}"\nmaterial = "grey"\n',
        )
    )
    assert np.array_equal(cli_render(cli, tmp_path, str(grey_file)), overridden)

    # The quick look (`litpipe render FILE`) too.
    look = cli_render(cli, tmp_path, str(path), "--width", "200", "--height", "150")
    assert np.array_equal(litpipe.Scene.load(path, width=200, height=150).render(), look)
    assert np.array_equal(litpipe.Scene.from_mesh(mesh, width=200, height=150).render(), look)


def test_to_meshio_carries_colours_and_uvs(tmp_path):
    rng = np.random.default_rng(3)
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    colors = rng.random((4, 3)).astype(np.float32)
    uvs = rng.random((4, 2)).astype(np.float32)
    mesh = litpipe.Mesh(vertices, faces, colors=colors, uvs=uvs)

    m = mesh.to_meshio()
    assert sorted(m.point_data) == ["blue", "green", "red", "u", "v"]
    assert np.array_equal(np.column_stack([m.point_data[k] for k in ("red", "green", "blue")]), colors)
    back = litpipe.Mesh.from_meshio(m)
    assert np.array_equal(back.colors, colors) and np.array_equal(back.uvs, uvs)
    assert back == mesh

    # Through a PLY file meshio writes: litpipe's reader and meshio's reader give them back.
    ply = tmp_path / "colored.ply"
    meshio.write(ply, m)
    from_file = litpipe.Mesh.from_file(ply)
    assert np.array_equal(from_file.colors, colors) and np.array_equal(from_file.uvs, uvs)
    again = litpipe.Mesh.from_meshio(meshio.read(ply))
    assert np.array_equal(again.colors, colors) and np.array_equal(again.uvs, uvs)

    # A mesh without colours or uvs has no such point_data (and none at all).
    plain = litpipe.Mesh(vertices, faces).to_meshio()
    assert dict(plain.point_data) == {}


def test_from_meshio_reads_byte_colours_of_a_real_ply(real_meshes):
    path = real_meshes / "ply" / "test_pos_color_ascii.ply"
    ours = litpipe.Mesh.from_file(path)
    theirs = litpipe.Mesh.from_meshio(meshio.read(path))
    assert ours.colors is not None
    assert np.array_equal(theirs.colors, ours.colors)
    assert np.array_equal(theirs.vertices, ours.vertices) and np.array_equal(theirs.faces, ours.faces)


def test_from_meshio_ignores_per_corner_texture_coordinates():
    # meshio's OBJ reader keeps `vt` lines as obj:vt even when they do not match the points.
    # (meshio.Mesh checks the length only when it is made).
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    m = meshio.Mesh(points, [("triangle", np.array([[0, 1, 2]]))])
    m.point_data["obj:vt"] = np.zeros((5, 2))
    assert litpipe.Mesh.from_meshio(m).uvs is None
    m.point_data["obj:vt"] = np.ones((3, 3))
    assert np.array_equal(litpipe.Mesh.from_meshio(m).uvs, np.ones((3, 2), dtype=np.float32))
