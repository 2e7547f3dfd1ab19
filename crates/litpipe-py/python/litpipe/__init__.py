"""litpipe: the lit rasterization pipeline of the lecture *Illumination and Shading*, on the CPU.

Ambient, diffuse and Phong specular light; flat, Gouraud and Phong shading. The classes mirror
the scene contract (the TOML scene format of the ``litpipe`` command line) key for key::

    import litpipe

    scene = litpipe.Scene(width=320, height=240, shading="phong", ambient=(0.2, 0.2, 0.2))
    scene.lights.append(litpipe.Light.point((2, 3, 4)))
    scene.add(litpipe.Mesh.primitive("teapot"), litpipe.Material(color=(0.8, 0.1, 0.1)))
    image = scene.render()          # (240, 320, 3) uint8 numpy array, a litpipe.Image

``litpipe.render(x)`` is the one-call quick look for a mesh, a mesh file, a scene file, a
trimesh or a meshio mesh. Rendering is done by the Rust core with the GIL released.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Optional, Union

import numpy as _np  # noqa: F401  (numpy must be importable before the extension uses it)

from ._litpipe import (
    PRIMITIVES,
    Camera,
    Light,
    Material,
    Mesh,
    Object,
    Scene,
    __version__,
    encode_png,
    write_png,
)
from ._batch import batch
from ._types import Frame, Image

__all__ = [
    "PRIMITIVES",
    "Camera",
    "Frame",
    "Image",
    "Light",
    "Material",
    "Mesh",
    "Object",
    "Scene",
    "__version__",
    "batch",
    "encode_png",
    "render",
    "write_png",
]

def _is_trimesh(x: Any) -> bool:
    module = type(x).__module__ or ""
    return module.startswith("trimesh") or (hasattr(x, "vertices") and hasattr(x, "faces"))


def _is_meshio(x: Any) -> bool:
    module = type(x).__module__ or ""
    return module.startswith("meshio") or (hasattr(x, "points") and hasattr(x, "cells"))


def _as_scene(source: Any, settings: Dict[str, Any]) -> Scene:
    if isinstance(source, Scene):
        scene = source.copy()
        for key, value in settings.items():
            setattr(scene, key, value)
        return scene
    if isinstance(source, (str, os.PathLike)):
        return Scene.load(source, **settings)
    if isinstance(source, Mesh):
        return Scene.from_mesh(source, **settings)
    if _is_trimesh(source):
        return Scene.from_mesh(Mesh.from_trimesh(source), **settings)
    if _is_meshio(source):
        return Scene.from_mesh(Mesh.from_meshio(source), **settings)
    raise TypeError(
        "litpipe.render expects a Scene, a Mesh, a path to a .toml scene or a mesh file, "
        f"a trimesh or a meshio mesh; got {type(source).__name__}"
    )


def render(
    source: Any,
    *,
    shading: Optional[str] = None,
    width: Optional[int] = None,
    height: Optional[int] = None,
    interpolation: Optional[str] = None,
    specular: Optional[str] = None,
    encoding: Optional[str] = None,
    samples: Optional[int] = None,
    alpha: Optional[bool] = None,
    dtype: Any = "uint8",
    depth: bool = False,
    coverage: bool = False,
    position: bool = False,
    normal: bool = False,
    threads: int = 0,
) -> Union[Image, Frame]:
    """Renders anything in one call, like ``litpipe render SOURCE``.

    ``source`` is a ``Scene``, a ``Mesh``, a path to a ``.toml`` scene or a mesh file, a
    ``trimesh.Trimesh`` / ``trimesh.Scene`` or a ``meshio.Mesh``. A mesh is framed
    automatically (camera on its bounding sphere, a key and a fill light, a neutral material),
    at 640 x 480 with Phong shading and 4 samples per pixel unless ``width``, ``height``,
    ``shading`` or ``samples`` say otherwise (a scene file or a ``Scene`` keeps its own
    ``samples``). The keyword arguments override the scene's render settings as the CLI's
    flags do (``alpha=True`` gives an RGBA image, as ``--alpha``); the rest are those of
    ``Scene.render``.

    >>> img = litpipe.render(litpipe.Mesh.primitive("teapot"), width=160, height=120)
    >>> img.shape
    (120, 160, 3)
    """
    settings = {
        key: value
        for key, value in (
            ("shading", shading),
            ("width", width),
            ("height", height),
            ("interpolation", interpolation),
            ("specular", specular),
            ("encoding", encoding),
            ("samples", samples),
            ("alpha", alpha),
        )
        if value is not None
    }
    scene = _as_scene(source, settings)
    return scene.render(
        dtype, depth=depth, coverage=coverage, position=position, normal=normal, threads=threads
    )
