"""The vertex colours and texture coordinates of a meshio mesh's ``point_data``, for
``Mesh.from_meshio`` (which is written in Rust and calls ``point_colors`` and ``point_uvs``
here).

meshio keeps a PLY file's vertex properties as one 1-D ``point_data`` array each, under the
file's names: colours as ``red``, ``green``, ``blue`` (or ``r g b``, ``diffuse_red
diffuse_green diffuse_blue``), texture coordinates as ``u``, ``v`` (or ``s t``, ``texture_u
texture_v``, ``texture_s texture_t``); its PLY writer writes every 1-D array back as a property.
Its OBJ reader keeps ``vt`` lines as ``obj:vt``. These are the names litpipe's own PLY reader
takes, with the same rule: integer colours are divided by their type's largest value (a
``uint8`` by 255), float ones taken as they are (linear RGB). Arrays without one row per
point (an OBJ's ``vt`` lines counted per face corner) are not vertex attributes and are left
out.
"""

from __future__ import annotations

from typing import Any, Mapping, Optional

import numpy as np

COLOR_NAMES = (("red", "green", "blue"), ("r", "g", "b"), ("diffuse_red", "diffuse_green", "diffuse_blue"))
UV_NAMES = (("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t"))


def _columns(point_data: Mapping[str, Any], names: tuple, n_points: int) -> Optional[np.ndarray]:
    if not all(n in point_data for n in names):
        return None
    columns = [np.asarray(point_data[n]) for n in names]
    if any(c.ndim != 1 or c.shape[0] != n_points for c in columns):
        return None
    return np.column_stack(columns)


def point_colors(point_data: Mapping[str, Any], n_points: int) -> Optional[np.ndarray]:
    """Linear RGB vertex colours, ``(N, 3)`` float64, or None."""
    for names in COLOR_NAMES:
        c = _columns(point_data, names, n_points)
        if c is None:
            continue
        if c.dtype.kind in "ui":
            return c.astype(np.float64) / float(np.iinfo(c.dtype).max)
        return c.astype(np.float64)
    return None


def point_uvs(point_data: Mapping[str, Any], n_points: int) -> Optional[np.ndarray]:
    """Texture coordinates, ``(N, 2)`` float64, or None."""
    for names in UV_NAMES:
        c = _columns(point_data, names, n_points)
        if c is not None:
            return c.astype(np.float64)
    vt = point_data.get("obj:vt")
    if vt is not None:
        vt = np.asarray(vt)
        if vt.ndim == 2 and vt.shape[0] == n_points and vt.shape[1] >= 2:
            return vt[:, :2].astype(np.float64)
    return None
