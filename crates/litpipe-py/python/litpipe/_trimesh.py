"""The arrays of a trimesh object, for ``Mesh.from_trimesh`` (which is written in Rust and calls
``arrays`` here): positions, faces, normals, linear RGB colours, texture coordinates and a
uniform material colour, with a ``trimesh.Scene``'s geometries placed by their nodes'
transforms and concatenated."""

from __future__ import annotations

from typing import Any, List, Optional, Tuple

import numpy as np

_Arrays = Tuple[np.ndarray, np.ndarray, Optional[np.ndarray], Optional[np.ndarray], Optional[np.ndarray], Optional[np.ndarray]]


def _rgb(color: Any) -> Optional[np.ndarray]:
    """An RGB(A) colour as linear RGB floats: integers over 255, floats as they are."""
    if color is None:
        return None
    c = np.asarray(color)
    if c.ndim != 1 or c.shape[0] < 3:
        return None
    rgb = c[:3].astype(np.float64)
    return rgb / 255.0 if c.dtype.kind in "ui" else rgb


def _material_color(material: Any) -> Optional[np.ndarray]:
    """A trimesh material's colour: a PBR material's ``baseColorFactor`` (glTF's default,
    white, when it has none: no colour), another material's ``main_color`` (an MTL's Kd)."""
    if material is None:
        return None
    if hasattr(material, "baseColorFactor"):
        return _rgb(material.baseColorFactor)
    return _rgb(getattr(material, "main_color", None))


def _geometry(g: Any, vertex_normals: bool) -> _Arrays:
    """One Trimesh: (vertices, faces, normals, colors, uvs, material colour)."""
    vertices = np.asarray(g.vertices, dtype=np.float64)
    faces = np.asarray(g.faces)
    normals = np.asarray(g.vertex_normals, dtype=np.float64) if vertex_normals else None
    colors = uvs = material = None
    visual = getattr(g, "visual", None)
    kind = getattr(visual, "kind", None)
    if kind == "vertex":
        colors = np.asarray(visual.vertex_colors)[:, :3].astype(np.float64) / 255.0
    elif kind == "face":
        face_colors = np.asarray(visual.face_colors)[:, :3]
        if len(face_colors) and (face_colors == face_colors[0]).all():
            material = face_colors[0].astype(np.float64) / 255.0
        elif len(face_colors):
            # Differing face colours: one vertex per corner, each with its face's colour.
            corners = faces.reshape(-1)
            vertices = vertices[corners]
            normals = normals[corners] if normals is not None else None
            faces = np.arange(len(corners)).reshape(-1, 3)
            colors = np.repeat(face_colors.astype(np.float64) / 255.0, 3, axis=0)
    elif kind == "texture" or hasattr(visual, "material"):
        uv = getattr(visual, "uv", None)
        if uv is not None and len(uv) == len(vertices):
            uvs = np.asarray(uv, dtype=np.float64)[:, :2]
        material = _material_color(getattr(visual, "material", None))
    return vertices, faces, normals, colors, uvs, material


def _parts(obj: Any, vertex_normals: bool) -> List[_Arrays]:
    if hasattr(obj, "faces") and hasattr(obj, "vertices"):
        return [_geometry(obj, vertex_normals)]
    graph = getattr(obj, "graph", None)
    geometry = getattr(obj, "geometry", None)
    if graph is None or geometry is None:
        raise TypeError(f"from_trimesh expects a trimesh.Trimesh or trimesh.Scene, got {type(obj).__name__}")
    parts = []
    for node in graph.nodes_geometry:
        transform, name = graph[node]
        g = geometry.get(name)
        if g is None or not hasattr(g, "faces"):
            continue  # point clouds and paths have no triangles
        parts.append(_placed(_geometry(g, vertex_normals), np.asarray(transform, dtype=np.float64)))
    return parts


def _placed(part: _Arrays, transform: np.ndarray) -> _Arrays:
    """A part's arrays moved by a 4 x 4 transform, as trimesh's ``apply_transform`` moves them
    (without copying the trimesh, which needs scipy for some visuals): normals by the inverse
    transpose, and the winding reversed by a mirroring transform."""
    vertices, faces, normals, colors, uvs, material = part
    linear = transform[:3, :3]
    vertices = vertices @ linear.T + transform[:3, 3]
    if normals is not None:
        normals = normals @ np.linalg.inv(linear)
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    if np.linalg.det(linear) < 0:
        faces = np.asarray(faces)[:, ::-1]
    return vertices, faces, normals, colors, uvs, material


def arrays(obj: Any, vertex_normals: bool = False) -> _Arrays:
    """(vertices, faces, normals, colors, uvs, material colour) of a Trimesh or a Scene; every
    entry after faces may be None. A Scene's parts are concatenated: colours are kept when any
    part has colours or a material colour of its own (a part with a material colour gives it
    to its vertices, one with neither gives white, which leaves the object's material as it
    is); texture coordinates when every part has them; a material colour when every part has
    the same one and none has vertex colours."""
    parts = _parts(obj, vertex_normals)
    if len(parts) == 1:
        return parts[0]
    if not parts:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64), None, None, None, None
    offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
    vertices = np.vstack([p[0] for p in parts])
    faces = np.vstack([np.asarray(p[1], dtype=np.int64) + o for p, o in zip(parts, offsets)])
    normals = np.vstack([p[2] for p in parts]) if vertex_normals else None
    uvs = np.vstack([p[4] for p in parts]) if all(p[4] is not None for p in parts) else None
    materials = [p[5] for p in parts]
    same = all(m is not None and np.array_equal(m, materials[0]) for m in materials)
    if all(p[3] is None for p in parts) and (same or all(m is None for m in materials)):
        return vertices, faces, normals, None, uvs, materials[0] if same else None
    colors = []
    for v, _, _, c, _, m in parts:
        if c is not None:
            colors.append(c)
        else:
            colors.append(np.tile(m if m is not None else np.ones(3), (len(v), 1)))
    return vertices, faces, normals, np.vstack(colors), uvs, None
