"""Scenes built in Python equal the same scenes read from TOML; to_toml round trips; outputs."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

import litpipe

SCENE_TOML = """
[render]
width = 200
height = 150
shading = "gouraud"
background = [0.05, 0.05, 0.1]
cull = "none"
two_sided = true
interpolation = "screen"
specular = "blinn"
viewer = "infinite"
encoding = "srgb"
attenuate_specular = false

[camera]
eye = [0.5, 2.0, 6.0]
target = [0.0, 0.3, 0.0]
up = [0.0, 1.0, 0.0]
fov_y = 40.0
near = 0.5
far = 30.0

[ambient]
intensity = [0.2, 0.2, 0.25]

[[lights]]
kind = "point"
position = [2.0, 3.0, 4.0]
intensity = [1.0, 0.95, 0.9]
attenuation = [1.0, 0.05, 0.01]

[[lights]]
kind = "directional"
direction = [-1.0, -1.0, -1.0]
diffuse = [0.3, 0.3, 0.4]
specular = [0.0, 0.0, 0.0]

[[lights]]
kind = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
cutoff = 25.0
exponent = 8.0
intensity = [1.5, 1.4, 1.2]

[materials.red_plastic]
color = [0.8, 0.1, 0.1]
ka = 0.2
kd = 0.7
ks = 0.6
shininess = 64.0

[materials.brass]
ambient_color = [0.33, 0.22, 0.03]
diffuse_color = [0.78, 0.57, 0.11]
specular_color = [0.99, 0.94, 0.81]
emission = [0.01, 0.0, 0.0]
shininess = 27.9

[[objects]]
mesh = "sphere"
segments = 24
rings = 12
radius = 0.8
material = "red_plastic"
translate = [-1.2, 0.8, 0.0]
normals = "area"

[[objects]]
mesh = "torus"
material = "brass"
translate = [1.2, 0.6, 0.0]
rotate = [60.0, 30.0, 10.0]
scale = [1.0, 0.8, 1.0]

[[objects]]
mesh = "cylinder"
caps = false
segments = 16
material = "brass"
translate = [0.0, 0.5, -1.5]
scale = 0.5
normals = "face"

[[objects]]
mesh = "plane"
size = 8.0
subdivisions = 4
"""


def build_in_python() -> litpipe.Scene:
    scene = litpipe.Scene(
        width=200,
        height=150,
        shading="gouraud",
        background=(0.05, 0.05, 0.1),
        cull="none",
        two_sided=True,
        interpolation="screen",
        specular="blinn",
        viewer="infinite",
        encoding="srgb",
        attenuate_specular=False,
        camera=litpipe.Camera(eye=(0.5, 2.0, 6.0), target=(0.0, 0.3, 0.0), fov_y=40.0, near=0.5, far=30.0),
        ambient=(0.2, 0.2, 0.25),
        lights=[
            litpipe.Light.point((2.0, 3.0, 4.0), intensity=(1.0, 0.95, 0.9), attenuation=(1.0, 0.05, 0.01)),
            litpipe.Light.directional((-1, -1, -1), diffuse=(0.3, 0.3, 0.4), specular=(0, 0, 0)),
        ],
    )
    scene.lights.append(litpipe.Light.spot((0, 4, 0), (0, -1, 0), cutoff=25, exponent=8, intensity=(1.5, 1.4, 1.2)))
    red = litpipe.Material(color=(0.8, 0.1, 0.1), ka=0.2, kd=0.7, ks=0.6, shininess=64, name="red_plastic")
    brass = litpipe.Material(
        ambient_color=(0.33, 0.22, 0.03),
        diffuse_color=(0.78, 0.57, 0.11),
        specular_color=(0.99, 0.94, 0.81),
        emission=(0.01, 0.0, 0.0),
        shininess=27.9,
        name="brass",
    )
    sphere = litpipe.Mesh.primitive("sphere", segments=24, rings=12, radius=0.8)
    scene.add(sphere, red, translate=(-1.2, 0.8, 0), normals="area")
    scene.add("torus", brass, translate=(1.2, 0.6, 0), rotate=(60, 30, 10), scale=(1, 0.8, 1))
    scene.add(litpipe.Mesh.primitive("cylinder", caps=False, segments=16), brass, translate=(0, 0.5, -1.5), scale=0.5, normals="face")
    scene.objects.append(litpipe.Object(litpipe.Mesh.primitive("plane", size=8.0, subdivisions=4)))
    return scene


def test_python_scene_equals_toml_scene():
    ours = build_in_python()
    loaded = litpipe.Scene.parse_toml(SCENE_TOML)
    assert ours == loaded
    assert np.array_equal(ours.render(), loaded.render())
    assert ours.render().any()


def test_to_toml_round_trip_of_a_primitive_scene(tmp_path):
    ours = build_in_python()
    text = ours.to_toml()
    again = litpipe.Scene.parse_toml(text)
    assert again == ours
    assert again.to_toml() == text
    # Written to a file and read back, too; material names survive.
    path = tmp_path / "scene.toml"
    assert ours.to_toml(path) == text
    loaded = litpipe.Scene.from_toml(path)
    assert loaded == ours
    assert np.array_equal(loaded.render(), ours.render())
    assert "[materials.red_plastic]" in text and "[materials.brass]" in text
    assert 'mesh = "sphere"\nradius = 0.8\nsegments = 24\nrings = 12' in text
    assert "caps = false" in text


def test_loaded_scenes_round_trip(scenes):
    for name in ("teapot.toml", "room.toml"):
        loaded = litpipe.Scene.from_toml(scenes / name)
        assert litpipe.Scene.parse_toml(loaded.to_toml()) == loaded, name
    room = litpipe.Scene.room()
    assert litpipe.Scene.parse_toml(room.to_toml()) == room


def test_orthographic_camera_round_trips():
    scene = litpipe.Scene(camera=litpipe.Camera(projection="orthographic", height=3.5, eye=(0, 0, 5)))
    scene.add("cube", rotate=(30, 45, 0))
    text = scene.to_toml()
    assert 'projection = "orthographic"\nheight = 3.5' in text and "fov_y" not in text
    assert litpipe.Scene.parse_toml(text) == scene


def test_file_meshes_round_trip(tmp_path, pyramid_obj):
    scene = litpipe.Scene(ambient=(0.3, 0.3, 0.3), lights=[litpipe.Light.directional((0, -1, -1))])
    scene.add(litpipe.Mesh.from_file(pyramid_obj), normals="face")
    out = tmp_path / "with_file.toml"
    text = scene.to_toml(out)
    assert 'mesh = "pyramid.obj"' in text  # relative to the scene file
    assert litpipe.Scene.from_toml(out) == scene
    # Without a path the file is named absolutely.
    assert litpipe.Scene.parse_toml(scene.to_toml()) == scene


def test_array_meshes_are_written_as_obj_next_to_the_scene(tmp_path):
    verts = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float64)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    quad = litpipe.Mesh.from_arrays(verts, faces)
    scene = litpipe.Scene(width=64, height=48, ambient=(1, 1, 1))
    scene.add(quad, litpipe.Material(color=(0.2, 0.6, 0.9)))
    scene.add(quad, translate=(0, 0, -1))
    with pytest.raises(ValueError, match=r"objects\[0\]: the mesh was built from arrays .* pass a path to to_toml"):
        scene.to_toml()
    path = tmp_path / "arrays.toml"
    text = scene.to_toml(path)
    assert text.count('mesh = "arrays.mesh0.obj"') == 2  # one file for the shared mesh
    assert (tmp_path / "arrays.mesh0.obj").exists()
    loaded = litpipe.Scene.from_toml(path)
    assert np.array_equal(loaded.render(), scene.render())
    assert np.array_equal(loaded.objects[0].mesh.vertices, quad.vertices)


def test_scene_attributes_are_live_references(scenes):
    scene = litpipe.Scene.from_toml(scenes / "teapot.toml")
    before = scene.render()
    scene.camera.fov_y = 20.0  # the camera is shared, not copied
    zoomed = scene.render()
    assert not np.array_equal(before, zoomed)
    scene.camera.fov_y = 35.0
    assert np.array_equal(scene.render(), before)
    scene.objects[0].material.color = (0.1, 0.8, 0.1)
    assert not np.array_equal(scene.render(), before)
    assert scene.objects[0].mesh.primitive_name == "teapot"
    assert scene.objects[0].mesh.parameters == {"tessellation": 6}
    copy = scene.copy()
    copy.width = 100
    assert scene.width == 480 and copy.render().shape == (360, 100, 3)


def test_float32_and_aovs(scenes):
    scene = litpipe.Scene.from_toml(scenes / "teapot.toml")
    scene.width, scene.height = 160, 120
    color = scene.render()
    linear = scene.render(dtype="float32")
    assert linear.dtype == np.float32 and linear.shape == (120, 160, 3)
    assert np.isfinite(linear).all() and linear.min() >= 0.0
    # Linear encoding: byte = round(255 * clamp(I, 0, 1)).
    expect = np.floor(np.clip(linear, 0, 1) * 255 + 0.5)
    assert np.abs(expect - color).max() <= 1
    frame = scene.render(depth=True, coverage=True, position=True, normal=True)
    assert isinstance(frame, litpipe.Frame)
    assert np.array_equal(frame.color, color)
    assert frame.depth.shape == (120, 160) and frame.depth.dtype == np.float32
    background = (color == color[0, 0]).all(axis=2)
    assert (frame.depth[0, 0] == 1.0) and frame.depth.min() < 1.0
    assert frame.coverage.dtype == np.uint32 and frame.coverage.max() >= 1
    assert frame.position.shape == (120, 160, 3) and frame.normal.shape == (120, 160, 3)
    assert frame.stats["triangles"] > 0 and frame.stats["pixels_shaded"] > 0
    assert (frame.depth[~background] < 1.0).mean() > 0.9
    fl = scene.render(np.float32, depth=True)
    assert fl.color.dtype == np.float32 and fl.coverage is None


def test_term_images_add_up_to_the_unclamped_image(scenes):
    scene = litpipe.Scene.from_toml(scenes / "teapot.toml")
    scene.width, scene.height = 96, 72
    frame = scene.render(np.float32, terms=True, light=0, depth=True)
    total = frame.emission + frame.ambient + frame.diffuse + frame.specular
    assert total.shape == (72, 96, 3) and total.dtype == np.float32
    # On the teapot; the background is the background colour, not a sum of terms.
    on = frame.depth < 1.0
    assert on.sum() > 500
    assert np.abs(total - frame.color)[on].max() < 1e-5
    assert (total[~on] == 0).all()
    assert frame.specular.max() > 0.1 and frame.light.max() > 0.1
    # Light 0's contribution is part of the diffuse + specular of all lights.
    assert (frame.light <= frame.diffuse + frame.specular + 1e-6).all()
    with pytest.raises(ValueError, match="no light 7"):
        scene.render(light=7)


def test_jupyter_pillow_and_matplotlib(scenes, tmp_path):
    scene = litpipe.Scene.from_toml(scenes / "teapot.toml")
    scene.width, scene.height = 96, 72
    image = scene.render()
    png = image._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert scene._repr_png_() == png
    from PIL import Image

    pil = Image.fromarray(image)
    assert pil.size == (96, 72) and pil.mode == "RGB"
    assert np.array_equal(np.asarray(pil), image)
    import io

    assert np.array_equal(np.asarray(Image.open(io.BytesIO(png)).convert("RGB")), image)
    assert image[10:20]._repr_png_() is not None and image[:, :, 0]._repr_png_() is None
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.imshow(image)
    fig.savefig(tmp_path / "plot.png")
    plt.close(fig)
    assert (tmp_path / "plot.png").stat().st_size > 0


def test_render_releases_the_gil():
    """A ticker thread sleeping 1 ms at a time keeps ticking while renders run. With the GIL
    held during a render it could tick at most about once per render. The renders are big
    enough (about 10 ms each here) that a free ticker ticks several times during each: with
    800 x 600 renders of 3 ms and a 1 ms sleep that lasts 1.07 ms, three ticks per render
    was more than the ticker could manage, GIL or not."""
    scene = litpipe.Scene.from_mesh(litpipe.Mesh.primitive("teapot", tessellation=24), width=1600, height=1200)
    ticks = 0
    stop = threading.Event()

    def tick():
        nonlocal ticks
        while not stop.is_set():
            time.sleep(0.001)
            ticks += 1

    t = threading.Thread(target=tick)
    t.start()
    try:
        time.sleep(0.02)
        before = ticks
        start = time.perf_counter()
        renders = 0
        while time.perf_counter() - start < 0.4:
            scene.render(threads=1)
            renders += 1
        during = ticks - before
    finally:
        stop.set()
        t.join()
    # Held, the GIL would allow about `renders` ticks; released, one per 1-1.1 ms.
    assert during >= max(2 * renders + 10, 40), (during, renders)


def test_renders_from_threads_agree():
    from concurrent.futures import ThreadPoolExecutor

    scene = litpipe.Scene.from_mesh("torus", width=160, height=120)
    first = scene.render()
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: scene.render(), range(8)))
    assert all(np.array_equal(first, r) for r in results)


def test_one_call_quick_look(tmp_path, pyramid_obj):
    teapot = litpipe.Mesh.primitive("teapot")
    image = litpipe.render(teapot, width=320, height=240)
    assert image.shape == (240, 320, 3) and image.any()
    assert litpipe.render(teapot).shape == (480, 640, 3)
    flat = litpipe.render(teapot, shading="flat", width=320, height=240)
    assert not np.array_equal(flat, image)
    assert np.array_equal(litpipe.render(str(pyramid_obj), width=64, height=48), litpipe.render(pyramid_obj, width=64, height=48))
    scene = litpipe.Scene.from_mesh(teapot, width=320, height=240)
    assert np.array_equal(litpipe.render(scene), image)
    frame = litpipe.render(teapot, width=32, height=24, depth=True)
    assert frame.depth.shape == (24, 32)
