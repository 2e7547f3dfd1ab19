"""Every bad input raises the right exception with a useful one-line message, never a panic."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import litpipe
from conftest import run_cli

NAN = float("nan")
TRI = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)


def scene_with(**kwargs):
    scene = litpipe.Scene(width=32, height=24, **kwargs)
    scene.add("sphere")
    return scene


CASES = [
    # Meshes from arrays: dtypes, shapes, NaN, indices.
    ("float faces", lambda: litpipe.Mesh.from_arrays(TRI, [[0.0, 1.0, 2.0]]), TypeError,
     "faces must be an array of integers, got dtype float64"),
    ("string vertices", lambda: litpipe.Mesh.from_arrays([["a", "b", "c"]], [[0, 0, 0]]), TypeError,
     "vertices must be an array of floats, got dtype str"),
    ("bool faces", lambda: litpipe.Mesh.from_arrays(TRI, np.ones((1, 3), dtype=bool)), TypeError,
     "faces must be an array of integers, got dtype bool"),
    ("vertex shape", lambda: litpipe.Mesh.from_arrays(np.zeros((3, 2)), [[0, 1, 2]]), ValueError,
     "vertices must have shape (N, 3), got [3, 2]"),
    ("face shape", lambda: litpipe.Mesh.from_arrays(TRI, [0, 1, 2]), ValueError,
     "faces must have shape (M, 3), got [3]"),
    ("ragged", lambda: litpipe.Mesh.from_arrays([[0, 0, 0], [1, 0]], [[0, 1, 1]]), ValueError,
     "vertices cannot be read as an array"),
    ("NaN vertex", lambda: litpipe.Mesh.from_arrays([[0, 0, 0], [NAN, 0, 0], [0, 1, 0]], [[0, 1, 2]]), ValueError,
     "position 1 is not finite: [NaN, 0.0, 0.0]"),
    ("infinite vertex", lambda: litpipe.Mesh.from_arrays([[0, 0, 0], [1e300, 0, 0], [0, 1, 0]], [[0, 1, 2]]), ValueError,
     "position 1 is not finite"),
    ("index out of range", lambda: litpipe.Mesh.from_arrays(TRI, [[0, 1, 3]]), ValueError,
     "triangle 0 refers to vertex 3, but the mesh has 3 vertices"),
    ("huge index", lambda: litpipe.Mesh.from_arrays(TRI, np.array([[0, 1, 2**40]], dtype=np.uint64)), ValueError,
     "triangle 0 refers to vertex 1099511627776, but the mesh has 3 vertices"),
    ("negative index", lambda: litpipe.Mesh.from_arrays(TRI, [[0, -1, 2]]), ValueError,
     "triangle 0 refers to vertex -1; vertex indices must not be negative"),
    ("normal count", lambda: litpipe.Mesh.from_arrays(TRI, [[0, 1, 2]], normals=np.ones((2, 3))), ValueError,
     "normals must have one row per vertex: 3 vertices but 2 normals"),
    ("NaN normal", lambda: litpipe.Mesh.from_arrays(TRI, [[0, 1, 2]], normals=[[0, 0, 1], [0, 0, NAN], [0, 0, 1]]), ValueError,
     "normal 1 is not finite"),
    ("not trimesh", lambda: litpipe.Mesh.from_trimesh(42), TypeError,
     "from_trimesh expects a trimesh.Trimesh or trimesh.Scene, got int"),
    ("not meshio", lambda: litpipe.Mesh.from_meshio("x"), TypeError,
     "from_meshio expects a meshio.Mesh, got str"),
    # Primitives.
    ("unknown primitive", lambda: litpipe.Mesh.primitive("spher"), ValueError,
     'unknown primitive "spher"; the built-in primitives are: sphere, icosphere, cube'),
    ("primitive range", lambda: litpipe.Mesh.primitive("sphere", segments=2), ValueError,
     'parameter `segments` of "sphere" must be an integer from 3 to 4096, not 2'),
    ("primitive NaN", lambda: litpipe.Mesh.primitive("torus", radius=NAN), ValueError,
     'parameter `radius` of "torus" must be a positive number from 1e-6 to 1e6, not NaN'),
    ("primitive parameter", lambda: litpipe.Mesh.primitive("sphere", segmnts=8), TypeError,
     'primitive "sphere" has no parameter `segmnts`; it takes: radius, segments, rings'),
    ("primitive type", lambda: litpipe.Mesh.primitive("sphere", segments="8"), TypeError,
     'parameter `segments` of "sphere" must be a number, got str'),
    # Render settings.
    ("width zero", lambda: litpipe.Scene(width=0), ValueError, "render.width must be in 1..=16384, got 0"),
    ("width huge", lambda: litpipe.Scene(height=10**30), ValueError, "render.height must be in 1..=16384, got 1000000000000000000000000000000"),
    ("width float", lambda: litpipe.Scene(width=640.5), TypeError, "render.width must be an integer, got float"),
    ("width bool", lambda: litpipe.Scene(width=True), TypeError, "render.width must be an integer, got bool"),
    ("shading name", lambda: litpipe.Scene(shading="phon"), ValueError,
     'render.shading must be one of "flat", "gouraud", "phong"; got "phon"'),
    ("shading type", lambda: litpipe.Scene(shading=3), TypeError, "render.shading must be a string, got int"),
    ("encoding", lambda: litpipe.Scene(encoding="gamma"), ValueError, 'render.encoding must be one of "linear", "srgb"; got "gamma"'),
    ("background NaN", lambda: litpipe.Scene(background=(NAN, 0, 0)), ValueError,
     "render.background: must be finite numbers, not [NaN, 0.0, 0.0]"),
    ("background size", lambda: litpipe.Scene(background=(0, 0)), ValueError, "render.background must have 3 components, got 2"),
    ("two_sided", lambda: litpipe.Scene(two_sided=1), TypeError, "render.two_sided must be True or False, got int"),
    ("ambient", lambda: litpipe.Scene(ambient=(-1, 0, 0)), ValueError,
     "ambient.intensity: must not be negative, got [-1.0, 0.0, 0.0]"),
    ("lights type", lambda: litpipe.Scene(lights=[1]), TypeError, "scene.lights[0] must be a litpipe.Light, got int"),
    ("objects type", lambda: litpipe.Scene(objects=["sphere"]), TypeError, "scene.objects[0] must be a litpipe.Object, got str"),
    ("camera type", lambda: litpipe.Scene(camera="front"), TypeError, "camera must be a litpipe.Camera, got str"),
    ("unknown setting", lambda: litpipe.Scene.from_mesh("cube", widht=3), TypeError,
     "unexpected keyword argument 'widht'; the render settings are: width, height"),
    # Camera.
    ("near", lambda: litpipe.Camera(near=0), ValueError, "camera.near: must be > 0, got 0"),
    ("far", lambda: litpipe.Camera(near=2, far=1), ValueError, "camera.far: must be greater than near (2), got 1"),
    ("fov NaN", lambda: litpipe.Camera(fov_y=NAN), ValueError, "camera.fov_y: must be a finite number, not NaN"),
    ("fov range", lambda: litpipe.Camera(fov_y=180), ValueError, "camera.fov_y: must be in (0, 180) degrees, got 180"),
    ("eye size", lambda: litpipe.Camera(eye=(1, 2)), ValueError, "camera.eye must have 3 components, got 2"),
    ("eye type", lambda: litpipe.Camera(eye="abc"), TypeError, "camera.eye must be a sequence of 3 numbers, got str"),
    ("eye items", lambda: litpipe.Camera(eye=(1, "x", 3)), TypeError, "camera.eye component must be a number, got str"),
    ("eye = target", lambda: litpipe.Camera(eye=(0, 0, 0)), ValueError, "camera.target: must differ from camera.eye"),
    ("up parallel", lambda: litpipe.Camera(eye=(0, 5, 0)), ValueError,
     "camera.up: must not be zero or parallel to the view direction"),
    ("projection", lambda: litpipe.Camera(projection="fisheye"), ValueError,
     'camera.projection must be one of "perspective", "orthographic"; got "fisheye"'),
    ("height on perspective", lambda: litpipe.Camera(height=3), ValueError,
     "camera.height: applies to orthographic cameras only"),
    ("ortho height", lambda: litpipe.Camera(projection="orthographic", height=-1), ValueError,
     "camera.height: must be > 0, got -1"),
    # Lights.
    ("attenuation", lambda: litpipe.Light.point((0, 0, 0), attenuation=(0, 0, 0)), ValueError,
     "light.attenuation: [a, b, c] must be non-negative and not all zero, got [0.0, 0.0, 0.0]"),
    ("direction zero", lambda: litpipe.Light.directional((0, 0, 0)), ValueError, "light.direction: must not be zero"),
    ("cutoff", lambda: litpipe.Light.spot((0, 1, 0), (0, -1, 0), cutoff=100), ValueError,
     "light.cutoff: must be in 0..=90 degrees, got 100"),
    ("negative intensity", lambda: litpipe.Light.point((0, 0, 0), intensity=(1, -1, 1)), ValueError,
     "light.diffuse: must not be negative, got [1.0, -1.0, 1.0]"),
    ("kind", lambda: litpipe.Light("laser"), ValueError, 'light.kind must be one of "point", "directional", "spot"; got "laser"'),
    ("missing position", lambda: litpipe.Light("point"), ValueError, "light: a point light needs `position`"),
    ("extra field", lambda: litpipe.Light("directional", direction=(0, -1, 0), position=(0, 1, 0)), ValueError,
     "light.position: a directional light has no `position`"),
    # Materials and objects.
    ("kd", lambda: litpipe.Material(kd=-1), ValueError, "material.kd: must be >= 0, got -1"),
    ("color NaN", lambda: litpipe.Material(color=(NAN, 0, 0)), ValueError, "material.ambient_color: must be finite numbers"),
    ("ka type", lambda: litpipe.Material(ka="x"), TypeError, "material.ka must be a number, got str"),
    ("scale zero", lambda: litpipe.Object("sphere", scale=0), ValueError,
     "object.scale: must not be zero on any axis, got [0.0, 0.0, 0.0]"),
    ("scale type", lambda: litpipe.Object("sphere", scale="big"), TypeError,
     "object.scale must be a number or a sequence of 3 numbers, got str"),
    ("normals", lambda: litpipe.Object("sphere", normals="smooth"), ValueError,
     'object.normals must be one of "average", "area", "angle", "face", "file"; got "smooth"'),
    ("mesh type", lambda: litpipe.Object(42), TypeError, "expected a litpipe.Mesh, a primitive name, a mesh file path"),
    ("material type", lambda: litpipe.Object("sphere", material="red"), TypeError,
     "material must be a litpipe.Material, got str"),
    ("unknown primitive object", lambda: litpipe.Scene().add("teapott"), ValueError, 'unknown primitive "teapott"'),
    # Rendering.
    ("dtype name", lambda: scene_with().render("int16"), ValueError, 'dtype must be "uint8" or "float32", got "int16"'),
    ("dtype numpy", lambda: scene_with().render(np.float64), ValueError, 'dtype must be "uint8" or "float32", got "float64"'),
    ("dtype type", lambda: scene_with().render(object()), TypeError, 'dtype must be "uint8" or "float32", got object'),
    ("threads", lambda: scene_with().render(threads=-1), ValueError, "threads must be in 0..=4096, got -1"),
    ("quick look type", lambda: litpipe.render(42), TypeError, "litpipe.render expects a Scene, a Mesh"),
    # Images.
    ("png dtype", lambda: litpipe.encode_png(np.zeros((2, 2, 3), np.float64)), TypeError, "image must be uint8, got dtype float64"),
    ("png shape", lambda: litpipe.encode_png(np.zeros((2, 2), np.uint8)), ValueError, "image must have shape (H, W, 3)"),
]


@pytest.mark.parametrize("make, error, message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_raises(make, error, message):
    with pytest.raises(error) as info:
        make()
    text = str(info.value)
    assert message in text, text
    assert "\n" not in text, "messages are one line"
    assert "panicked" not in text


def test_bad_values_set_later_are_caught_at_render():
    scene = scene_with()
    scene.camera.near = -1.0
    with pytest.raises(ValueError, match=r"^camera.near: must be > 0, got -1$"):
        scene.render()
    scene.camera.near = 0.1
    scene.lights.append("a light")
    with pytest.raises(TypeError, match=r"scene.lights\[0\] must be a litpipe.Light, got str"):
        scene.render()
    scene.lights[0] = litpipe.Light.point((1, 1, 1))
    with pytest.raises(ValueError, match="light.cutoff: a point light has no `cutoff`"):
        scene.lights[0].cutoff = 10
    scene.objects[0].material.shininess = math.inf
    with pytest.raises(ValueError, match=r"objects\[0\].material.shininess: must be a finite number, not inf"):
        scene.render()
    scene.objects[0].material.shininess = 8
    assert scene.render().shape == (24, 32, 3)
    with pytest.raises(ValueError, match="render.width must be in 1..=16384, got 20000"):
        scene.width = 20000


def test_light_setters_check_the_kind():
    light = litpipe.Light.directional((0, -1, 0))
    with pytest.raises(ValueError, match="light.position: a directional light has no `position`"):
        light.position = (1, 2, 3)
    assert light.position is None and light.direction == (0.0, -1.0, 0.0)


def test_missing_files(tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(FileNotFoundError) as info:
        litpipe.Scene.from_toml(missing)
    assert str(info.value) == f"{missing}: no such file"
    with pytest.raises(FileNotFoundError, match="nope.obj: no such file"):
        litpipe.Mesh.from_file(tmp_path / "nope.obj")
    with pytest.raises(FileNotFoundError, match="nope.obj: no such file"):
        litpipe.render(tmp_path / "nope.obj")
    with pytest.raises(FileNotFoundError, match="the folder does not exist"):
        scene_with().render().save(tmp_path / "no" / "such" / "dir.png")
    scene = tmp_path / "s.toml"
    scene.write_text('[[objects]]\nmesh = "gone.obj"\n')
    with pytest.raises(FileNotFoundError, match=r"s.toml:2:8: objects\[0\]: mesh file .*gone.obj not found"):
        litpipe.Scene.from_toml(scene)


BAD_FILES = {
    "unknown key": ("[render]\nwidht = 3\n", ValueError),
    "wrong type": ('[render]\nwidth = "big"\n', TypeError),
    "out of range": ("[render]\nwidth = 0\n", ValueError),
    "nan": ("[camera]\nfov_y = nan\n", ValueError),
    "unknown material": ('[[objects]]\nmesh = "cube"\nmaterial = "gold"\n', ValueError),
    "unknown primitive": ('[[objects]]\nmesh = "cub"\n', ValueError),
    "malformed": ("[render\nwidth = 3\n", ValueError),
    "bad attenuation": ('[[lights]]\nkind = "point"\nposition = [0, 1, 0]\nattenuation = [0, 0, 0]\n', ValueError),
}


@pytest.mark.parametrize("name", list(BAD_FILES))
def test_bad_scene_files_give_the_cli_message(cli, tmp_path, name):
    text, error = BAD_FILES[name]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(error) as info:
        litpipe.Scene.from_toml(path)
    result = run_cli(cli, "render", str(path), "-o", str(tmp_path / "out.png"), check=False)
    assert result.returncode != 0
    cli_line = result.stderr.strip()
    assert cli_line.startswith("litpipe: error: ")
    assert str(info.value) == cli_line[len("litpipe: error: "):]
    assert str(info.value).startswith(f"{path}:")
    assert not (tmp_path / "out.png").exists()


def test_bad_obj_gives_the_cli_message(cli, tmp_path):
    path = tmp_path / "bad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    with pytest.raises(ValueError) as info:
        litpipe.Mesh.from_file(path)
    assert str(info.value) == f"{path}:4:7: face refers to vertex 4, but only 3 are defined before this line"
    result = run_cli(cli, "render", str(path), "-o", str(tmp_path / "o.png"), check=False)
    assert result.stderr.strip() == f"litpipe: error: {info.value}"
    with pytest.raises(ValueError, match=r'unsupported mesh format "fbx"; litpipe reads \.obj, \.ply, \.stl, \.gltf, \.glb files'):
        litpipe.Mesh.from_file(tmp_path / "x.fbx")
    with pytest.raises(FileNotFoundError, match="x.ply: no such file"):
        litpipe.Mesh.from_file(tmp_path / "x.ply")


def test_array_scene_without_path():
    scene = litpipe.Scene()
    scene.add(litpipe.Mesh.from_arrays(TRI, [[0, 1, 2]]))
    with pytest.raises(ValueError, match="pass a path to to_toml"):
        scene.to_toml()


def test_extreme_values_never_panic():
    """Huge but finite coordinates and odd settings either render or raise a normal error."""
    big = litpipe.Mesh.from_arrays(TRI * 1e30, [[0, 1, 2]])
    for mesh in (big, litpipe.Mesh.from_arrays(np.zeros((3, 3)), [[0, 1, 2]]), litpipe.Mesh.from_arrays(np.zeros((0, 3)), np.zeros((0, 3), int))):
        try:
            scene = litpipe.Scene(width=16, height=16, lights=[litpipe.Light.point((0, 0, 1e30))])
            scene.add(mesh, scale=1e-12)
            scene.render(dtype="float32", depth=True)
            litpipe.render(mesh, width=8, height=8)
        except ValueError:
            pass
    scene = litpipe.Scene(width=1, height=16384, camera=litpipe.Camera(fov_y=179.9, near=1e-6, far=1e30))
    scene.add("teapot")
    assert scene.render().shape == (16384, 1, 3)
