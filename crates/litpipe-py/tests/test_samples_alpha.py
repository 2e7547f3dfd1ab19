"""The ``samples`` and ``alpha`` render settings: multisampled and RGBA renders equal the CLI's
``--samples`` / ``--alpha`` PNGs byte for byte, a mesh's quick look takes 4 samples as the
CLI's does, bad values raise the scene file's message, and ``to_toml`` keeps both."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import litpipe
from conftest import run_cli


def cli_png(cli: Path, tmp_path: Path, *args: str) -> Path:
    out = tmp_path / "cli.png"
    run_cli(cli, "render", *args, "-o", str(out))
    return out


def read_rgba(path: Path) -> np.ndarray:
    """A PNG decoded with Pillow keeping its mode: (H, W, 4) for RGBA, (H, W, 3) for RGB."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im)


def test_samples_4_matches_cli(cli, scenes, tmp_path):
    path = scenes / "teapot.toml"
    expected = read_rgba(cli_png(cli, tmp_path, str(path), "--samples", "4"))
    assert expected.shape == (360, 480, 3)
    scene = litpipe.Scene.from_toml(path)
    assert scene.samples == 1  # the file leaves the key out
    one = scene.render()
    scene.samples = 4
    image = scene.render()
    assert image.shape == expected.shape and np.array_equal(image, expected)
    assert not np.array_equal(image, one), "4 samples should smooth the edges"
    assert np.array_equal(litpipe.render(path, samples=4), expected)
    assert np.array_equal(litpipe.Scene.load(path, samples=4).render(), expected)


def test_scene_file_keeps_its_samples(cli, scenes, tmp_path):
    """A scene file keeps its own render.samples (1 when left out), as the CLI does."""
    path = scenes / "teapot.toml"
    expected = read_rgba(cli_png(cli, tmp_path, str(path)))
    assert litpipe.Scene.load(path).samples == 1
    assert np.array_equal(litpipe.render(path), expected)
    text = path.read_text().replace("[render]\n", "[render]\nsamples = 8\n", 1)
    eight = tmp_path / "teapot8.toml"
    eight.write_text(text)
    assert litpipe.Scene.load(eight).samples == 8
    expected8 = read_rgba(cli_png(cli, tmp_path, str(eight)))
    assert np.array_equal(litpipe.render(eight), expected8)


def test_quick_look_takes_4_samples(cli, pyramid_obj, tmp_path):
    size = ("--width", "200", "--height", "150")
    expected = read_rgba(cli_png(cli, tmp_path, str(pyramid_obj), *size))
    mesh = litpipe.Mesh.from_file(pyramid_obj)
    for scene in (
        litpipe.Scene.load(pyramid_obj, width=200, height=150),
        litpipe.Scene.from_mesh(mesh, width=200, height=150),
    ):
        assert scene.samples == 4
        assert np.array_equal(scene.render(), expected)
    assert np.array_equal(litpipe.render(pyramid_obj, width=200, height=150), expected)
    # samples= overrides the quick look's 4, as --samples does.
    one = read_rgba(cli_png(cli, tmp_path, str(pyramid_obj), *size, "--samples", "1"))
    assert not np.array_equal(one, expected)
    assert litpipe.Scene.load(pyramid_obj, samples=1).samples == 1
    assert np.array_equal(litpipe.render(pyramid_obj, width=200, height=150, samples=1), one)
    assert np.array_equal(litpipe.Scene.from_mesh(mesh, width=200, height=150, samples=1).render(), one)
    # A Scene built by hand keeps the contract's default of 1.
    assert litpipe.Scene().samples == 1


def test_alpha_render_matches_cli_rgba(cli, pyramid_obj, tmp_path):
    size = ("--width", "200", "--height", "150")
    expected = read_rgba(cli_png(cli, tmp_path, str(pyramid_obj), *size, "--alpha"))
    assert expected.shape == (150, 200, 4), "the CLI writes RGBA with --alpha"
    scene = litpipe.Scene.load(pyramid_obj, width=200, height=150, alpha=True)
    assert scene.alpha is True and scene.samples == 4
    image = scene.render()
    assert isinstance(image, litpipe.Image)
    assert image.dtype == np.uint8 and image.shape == (150, 200, 4)
    assert np.array_equal(image, expected)
    assert np.array_equal(litpipe.render(pyramid_obj, width=200, height=150, alpha=True), expected)

    a = image[..., 3]
    assert a[0, 0] == 0 and a[-1, -1] == 0, "the background is transparent"
    assert a[75, 100] == 255, "the pyramid's middle is opaque"
    assert (a == 0).sum() > 0 and (a == 255).sum() > 0
    partial = (a > 0) & (a < 255)
    assert partial.any(), "4 samples give edge pixels partial coverage"
    # With 4 samples the alpha is round(255 k / 4) for k covered samples.
    assert set(np.unique(a)) <= {0, 64, 128, 191, 255}

    # One sample: alpha is 0 or 255 only.
    hard = litpipe.render(pyramid_obj, width=200, height=150, alpha=True, samples=1)
    assert set(np.unique(hard[..., 3])) <= {0, 255}

    # The colour without alpha is the same render's RGB where the pixel is fully covered.
    rgb = scene.copy()
    rgb.alpha = False
    plain = rgb.render()
    assert plain.shape == (150, 200, 3)
    full = a == 255
    assert np.array_equal(plain[full], image[..., :3][full])


def test_alpha_png_outputs(cli, pyramid_obj, tmp_path):
    from PIL import Image

    expected = read_rgba(cli_png(cli, tmp_path, str(pyramid_obj), "--width", "120", "--height", "90", "--alpha"))
    scene = litpipe.Scene.load(pyramid_obj, width=120, height=90, alpha=True)
    png = tmp_path / "ours.png"
    scene.render().save(png)
    with Image.open(png) as im:
        assert im.mode == "RGBA"
    assert np.array_equal(read_rgba(png), expected)
    import io

    for data in (scene._repr_png_(), scene.render()._repr_png_(), litpipe.encode_png(expected)):
        with Image.open(io.BytesIO(data)) as im:
            assert im.mode == "RGBA"
            assert np.array_equal(np.asarray(im), expected)


def test_alpha_float32(pyramid_obj):
    scene = litpipe.Scene.load(pyramid_obj, width=120, height=90, alpha=True)
    linear = scene.render("float32")
    assert linear.dtype == np.float32 and linear.shape == (90, 120, 4)
    alpha = scene.render()[..., 3]
    assert np.array_equal(linear[..., 3], alpha.astype(np.float32) / 255.0)
    assert linear[..., 3].min() == 0.0 and linear[..., 3].max() == 1.0
    # The Frame's colour carries the alpha too.
    frame = scene.render(depth=True)
    assert frame.color.shape == (90, 120, 4)
    assert np.array_equal(frame.color[..., 3], alpha)


@pytest.mark.parametrize("bad", [3, 0, 32, -4])
def test_bad_samples_raise(bad, pyramid_obj):
    message = rf"^render.samples must be 1, 2, 4, 8 or 16, got {bad}$"
    with pytest.raises(ValueError, match=message):
        litpipe.Scene(samples=bad)
    with pytest.raises(ValueError, match=message):
        litpipe.Scene.from_mesh(litpipe.Mesh.primitive("sphere"), samples=bad)
    with pytest.raises(ValueError, match=message):
        litpipe.Scene.load(pyramid_obj, samples=bad)
    with pytest.raises(ValueError, match=message):
        litpipe.render(pyramid_obj, samples=bad)
    scene = litpipe.Scene()
    with pytest.raises(ValueError, match=message):
        scene.samples = bad
    assert scene.samples == 1


def test_bad_types_raise():
    with pytest.raises(TypeError, match="render.samples must be an integer, got float"):
        litpipe.Scene(samples=4.0)
    with pytest.raises(TypeError, match="render.samples must be an integer, got str"):
        litpipe.Scene().samples = "4"
    with pytest.raises(TypeError, match="render.alpha must be True or False, got int"):
        litpipe.Scene(alpha=1)


def test_scene_file_error_message_matches(cli, tmp_path):
    """The scene file's own check of render.samples gives the CLI's message."""
    bad = tmp_path / "bad.toml"
    bad.write_text("[render]\nsamples = 3\n")
    cli_result = run_cli(cli, "render", str(bad), "-o", str(tmp_path / "x.png"), check=False)
    assert cli_result.returncode != 0
    with pytest.raises(ValueError) as info:
        litpipe.Scene.from_toml(bad)
    assert "render.samples must be 1, 2, 4, 8 or 16, got 3" in str(info.value)
    assert str(info.value) in cli_result.stderr


def test_to_toml_round_trip_keeps_samples_and_alpha(tmp_path):
    scene = litpipe.Scene(width=64, height=48, samples=8, alpha=True)
    scene.add("sphere")
    text = scene.to_toml()
    assert "samples = 8" in text and "alpha = true" in text
    back = litpipe.Scene.parse_toml(text)
    assert back.samples == 8 and back.alpha is True
    assert back == scene
    assert np.array_equal(back.render(), scene.render())
    path = tmp_path / "s.toml"
    scene.to_toml(path)
    again = litpipe.Scene.from_toml(path)
    assert (again.samples, again.alpha) == (8, True)
    # The defaults are written too and read back.
    plain = litpipe.Scene.parse_toml(litpipe.Scene().to_toml())
    assert (plain.samples, plain.alpha) == (1, False)


def test_copy_and_settings_list():
    scene = litpipe.Scene(samples=2, alpha=True)
    c = scene.copy()
    assert (c.samples, c.alpha) == (2, True)
    c.samples = 16
    assert scene.samples == 2
    with pytest.raises(TypeError, match="samples, alpha"):
        litpipe.Scene.from_mesh(litpipe.Mesh.primitive("sphere"), sample=4)
