"""Result types of ``Scene.render``: ``Image`` (a numpy array) and ``Frame``."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Union

import numpy as np

__all__ = ["Image", "Frame"]


class Image(np.ndarray):
    """A rendered image: an ``(H, W, 3)`` numpy array (uint8 bytes, or float32 linear
    intensities), row 0 at the top; ``(H, W, 4)`` with the ``alpha`` setting, the fourth
    channel the straight alpha (uint8 bytes, or 0..1 in a float32 image).

    Being an ``ndarray`` it works wherever arrays do: ``PIL.Image.fromarray(img)``,
    ``matplotlib.pyplot.imshow(img)``, ``numpy.array_equal``. In Jupyter it shows itself
    (``_repr_png_``), and ``save(path)`` writes a PNG atomically, as the CLI does.

    A float32 image is shown and saved as ``round(255 * clamp(I, 0, 1))``, the linear
    encoding, whatever the scene's ``encoding``.
    """

    def __new__(cls, data: Any) -> "Image":
        return np.asarray(data).view(cls)

    def to_uint8(self) -> np.ndarray:
        """The image as a plain ``(H, W, 3)`` (or ``(H, W, 4)``) uint8 array (float images clamped to [0, 1] and
        scaled by 255 with rounding)."""
        a = np.asarray(self).view(np.ndarray)
        if a.dtype == np.uint8:
            return np.ascontiguousarray(a)
        if a.dtype.kind == "f":
            return np.floor(np.clip(a, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
        raise TypeError(f"an Image must be uint8 or float to be encoded, got dtype {a.dtype}")

    def png(self) -> bytes:
        """The image encoded as PNG (RGBA if it has an alpha channel)."""
        from ._litpipe import encode_png

        return encode_png(self.to_uint8())

    def save(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the image to ``path`` as PNG (atomically: a temporary file renamed into
        place, so a failed write leaves no partial file)."""
        from ._litpipe import write_png

        write_png(os.fspath(path), self.to_uint8())

    def _repr_png_(self) -> Optional[bytes]:
        if self.ndim == 3 and self.shape[2] in (3, 4) and self.shape[0] > 0 and self.shape[1] > 0:
            return self.png()
        return None


@dataclass(eq=False)
class Frame:
    """A render with extra planes (``Scene.render(depth=True, ...)``).

    ``color`` is the ``Image`` (uint8, or float32 with ``dtype="float32"``); ``depth`` the
    ``(H, W)`` float32 window depth in [0, 1], 1 where nothing was drawn; ``coverage`` the
    ``(H, W)`` uint32 count of triangles covering each pixel centre before the depth test;
    ``position`` and ``normal`` ``(H, W, 3)`` float32 eye-space positions and shading
    normals (0 where nothing was drawn); with ``terms=True``, ``emission``, ``ambient``,
    ``diffuse`` and ``specular`` ``(H, W, 3)`` float32, which add up to the unclamped image, and
    with ``light=K`` that light's diffuse + specular as ``light``. Planes that were not asked
    for are None. ``stats``
    has ``triangles``, ``triangles_rasterized`` and ``pixels_shaded``.
    """

    color: Image
    depth: Optional[np.ndarray] = None
    coverage: Optional[np.ndarray] = None
    position: Optional[np.ndarray] = None
    normal: Optional[np.ndarray] = None
    emission: Optional[np.ndarray] = None
    ambient: Optional[np.ndarray] = None
    diffuse: Optional[np.ndarray] = None
    specular: Optional[np.ndarray] = None
    light: Optional[np.ndarray] = None
    stats: Dict[str, int] = field(default_factory=dict)

    def _repr_png_(self) -> Optional[bytes]:
        return self.color._repr_png_()

    def save(self, path: Union[str, "os.PathLike[str]"]) -> None:
        """Writes the colour image to ``path`` as PNG."""
        self.color.save(path)
