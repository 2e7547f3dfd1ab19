"""The Python render of a scene equals the CLI's PNG of it, byte for byte."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import litpipe
from conftest import read_png, run_cli


def cli_render(cli: Path, tmp_path: Path, *args: str) -> np.ndarray:
    out = tmp_path / "cli.png"
    run_cli(cli, "render", *args, "-o", str(out))
    return read_png(out)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_teapot_scene_matches_cli(cli, scenes, tmp_path, shading):
    path = scenes / "teapot.toml"
    expected = cli_render(cli, tmp_path, str(path), "--shading", shading)
    scene = litpipe.Scene.from_toml(path)
    scene.shading = shading
    image = scene.render()
    assert isinstance(image, litpipe.Image)
    assert image.dtype == np.uint8 and image.shape == (360, 480, 3)
    assert image.shape == expected.shape
    assert np.array_equal(image, expected)
    # The one-call form and the CLI flag agree too.
    assert np.array_equal(litpipe.render(path, shading=shading), expected)


def test_room_scene_matches_cli(cli, scenes, tmp_path):
    args = ("--width", "320", "--height", "240", "--specular", "blinn", "--encoding", "srgb")
    expected = cli_render(cli, tmp_path, str(scenes / "room.toml"), *args)
    image = litpipe.render(scenes / "room.toml", width=320, height=240, specular="blinn", encoding="srgb")
    assert np.array_equal(image, expected)


def test_built_in_room_matches_cli(cli, tmp_path):
    expected = cli_render(cli, tmp_path)  # no scene: the built-in room
    assert np.array_equal(litpipe.Scene.room().render(), expected)


def test_mesh_file_matches_cli(cli, pyramid_obj, tmp_path):
    expected = cli_render(cli, tmp_path, str(pyramid_obj), "--width", "200", "--height", "150")
    assert np.array_equal(litpipe.render(pyramid_obj, width=200, height=150), expected)
    mesh = litpipe.Mesh.from_file(pyramid_obj)
    assert np.array_equal(litpipe.render(mesh, width=200, height=150), expected)
    assert np.array_equal(litpipe.Scene.from_mesh(mesh, width=200, height=150).render(), expected)


def test_saved_png_equals_cli_png(cli, scenes, tmp_path):
    path = scenes / "teapot.toml"
    cli_png = tmp_path / "cli.png"
    run_cli(cli, "render", str(path), "-o", str(cli_png))
    ours = tmp_path / "python.png"
    litpipe.Scene.from_toml(path).render().save(ours)
    assert np.array_equal(read_png(ours), read_png(cli_png))
    assert not list(tmp_path.glob(".*.tmp")), "the atomic write left a temporary file"


def test_threads_do_not_change_the_image(scenes):
    scene = litpipe.Scene.from_toml(scenes / "teapot.toml")
    one = scene.render(threads=1)
    assert np.array_equal(one, scene.render(threads=2))
    assert np.array_equal(one, scene.render())
