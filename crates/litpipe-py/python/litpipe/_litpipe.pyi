"""Type stubs of the native module ``litpipe._litpipe`` (re-exported by ``litpipe``)."""

import os
import pathlib
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union, final, overload

import numpy as np
import numpy.typing as npt

from ._types import Frame, Image

__all__ = [
    "__version__",
    "PRIMITIVES",
    "Mesh",
    "Camera",
    "Light",
    "Material",
    "Object",
    "Scene",
    "encode_png",
    "write_png",
]

__version__: str
PRIMITIVES: Tuple[str, ...]

_Vec3 = Union[Sequence[float], npt.NDArray[Any]]
_Color = _Vec3
_PathLike = Union[str, "os.PathLike[str]"]
_Shading = Literal["flat", "gouraud", "phong"]
_Cull = Literal["back", "front", "none"]
_Interpolation = Literal["perspective", "screen"]
_Specular = Literal["phong", "blinn"]
_Viewer = Literal["local", "infinite"]
_Encoding = Literal["linear", "srgb"]
_Normals = Literal["average", "area", "angle", "face", "file"]
_Projection = Literal["perspective", "orthographic"]
_DType = Union[Literal["uint8", "float32"], type, np.dtype[Any]]
_MeshLike = Union["Mesh", str, "os.PathLike[str]", Any]

@final
class Mesh:
    """A triangle mesh: positions, optional unit vertex normals, linear RGB vertex colours and
    texture coordinates, counter-clockwise triangles. Immutable; remembers whether it is a
    primitive, a file or arrays."""

    def __new__(
        cls,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        colors: Optional[npt.ArrayLike] = None,
        uvs: Optional[npt.ArrayLike] = None,
    ) -> Mesh:
        """The same as ``Mesh.from_arrays``."""
    @staticmethod
    def from_arrays(
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        colors: Optional[npt.ArrayLike] = None,
        uvs: Optional[npt.ArrayLike] = None,
    ) -> Mesh:
        """(N, 3) numbers, (M, 3) integers, optional (N, 3) normals, (N, 3) linear RGB colours
        (floats, or uint8 over 255) and (N, 2) texture coordinates. TypeError for wrong
        dtypes, ValueError for wrong shapes, NaN/inf or indices out of range."""
    @staticmethod
    def from_file(path: _PathLike) -> Mesh:
        """Reads .obj (+.mtl), .ply, .stl, .gltf or .glb by the extension
        (FileNotFoundError / ValueError with file:line:col or the byte), with the file's own
        materials (``materials``, ``material_ids``); what the file warns of (a missing .mtl)
        is a UserWarning."""
    @staticmethod
    def from_trimesh(mesh: Any, vertex_normals: bool = False) -> Mesh:
        """From a trimesh.Trimesh or a trimesh.Scene (its geometries placed by their nodes
        and concatenated), with its vertex colours, texture coordinates and uniform
        material colour (as ``material``)."""
    @staticmethod
    def from_meshio(mesh: Any, normals: Optional[str] = None) -> Mesh:
        """From a meshio.Mesh: triangle cells, quads split in two; ``normals`` names a
        point_data entry to use as vertex normals. Vertex colours from point_data
        red/green/blue (r g b, diffuse_red ...; integers over their type's maximum), texture
        coordinates from u/v (s t, texture_u texture_v, texture_s texture_t, obj:vt)."""
    @staticmethod
    def primitive(name: str, **params: Union[int, float, bool]) -> Mesh:
        """A built-in primitive ("sphere", "icosphere", "cube", "plane", "cylinder", "cone",
        "torus", "teapot") with scene-file parameters (segments=, rings=, radius=, ...)."""
    @property
    def vertices(self) -> npt.NDArray[np.float32]:
        """(N, 3) float32 positions, read-only."""
    @property
    def faces(self) -> npt.NDArray[np.int64]:
        """(M, 3) int64 vertex indices, read-only."""
    @property
    def normals(self) -> Optional[npt.NDArray[np.float32]]:
        """(N, 3) float32 unit normals, read-only, or None."""
    @property
    def colors(self) -> Optional[npt.NDArray[np.float32]]:
        """(N, 3) float32 linear RGB vertex colours, read-only, or None."""
    @property
    def uvs(self) -> Optional[npt.NDArray[np.float32]]:
        """(N, 2) float32 texture coordinates ((0, 0) at the bottom-left), read-only, or None."""
    @property
    def material(self) -> Optional[Material]:
        """The material the mesh's source gave it (a trimesh's uniform colour), or None; an
        object given the mesh and no material uses it."""
    @property
    def materials(self) -> List[Material]:
        """The mesh file's own materials (MTL, glTF) as new Materials named as in the file,
        in the order ``material_ids`` counts them; empty for other meshes."""
    @property
    def material_ids(self) -> Optional[npt.NDArray[np.int64]]:
        """(M,) int64 index into ``materials`` per triangle, read-only, -1 where the file
        gives the triangle none (the default material); None without file materials."""
    @property
    def n_vertices(self) -> int: ...
    @property
    def n_faces(self) -> int: ...
    @property
    def bounds(self) -> Optional[Tuple[Tuple[float, float, float], Tuple[float, float, float]]]: ...
    @property
    def kind(self) -> Literal["primitive", "file", "arrays"]: ...
    @property
    def primitive_name(self) -> Optional[str]: ...
    @property
    def parameters(self) -> Dict[str, Union[int, float, bool]]: ...
    @property
    def path(self) -> Optional[pathlib.Path]: ...
    def with_normals(self, mode: _Normals) -> Mesh:
        """A new (array) mesh with normals computed by ``mode``."""
    def to_trimesh(self) -> Any:
        """A trimesh.Trimesh (process=False)."""
    def to_meshio(self) -> Any:
        """A meshio.Mesh with one triangle cell block and point_data "normals" (N, 3),
        "red", "green", "blue" (float32 linear RGB) and "u", "v", as far as the mesh has them."""
    def __eq__(self, other: object, /) -> bool: ...

@final
class Camera:
    """A look-at camera: the [camera] table."""

    def __new__(
        cls,
        *,
        eye: Optional[_Vec3] = ...,
        target: Optional[_Vec3] = ...,
        up: Optional[_Vec3] = ...,
        projection: Optional[_Projection] = ...,
        fov_y: Optional[float] = ...,
        height: Optional[float] = ...,
        near: Optional[float] = ...,
        far: Optional[float] = ...,
    ) -> Camera: ...
    eye: Tuple[float, float, float]
    target: Tuple[float, float, float]
    up: Tuple[float, float, float]
    projection: _Projection
    fov_y: float
    height: float
    near: float
    far: float
    def copy(self) -> Camera: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Light:
    """A point, directional or spot light: one [[lights]] entry."""

    def __new__(
        cls,
        kind: Literal["point", "directional", "spot"],
        *,
        position: Optional[_Vec3] = ...,
        direction: Optional[_Vec3] = ...,
        intensity: Optional[_Color] = ...,
        diffuse: Optional[_Color] = ...,
        specular: Optional[_Color] = ...,
        attenuation: Optional[_Vec3] = ...,
        cutoff: Optional[float] = ...,
        exponent: Optional[float] = ...,
    ) -> Light: ...
    @staticmethod
    def point(
        position: _Vec3,
        *,
        intensity: Optional[_Color] = ...,
        diffuse: Optional[_Color] = ...,
        specular: Optional[_Color] = ...,
        attenuation: Optional[_Vec3] = ...,
    ) -> Light: ...
    @staticmethod
    def directional(
        direction: _Vec3,
        *,
        intensity: Optional[_Color] = ...,
        diffuse: Optional[_Color] = ...,
        specular: Optional[_Color] = ...,
    ) -> Light: ...
    @staticmethod
    def spot(
        position: _Vec3,
        direction: _Vec3,
        *,
        cutoff: Optional[float] = ...,
        exponent: Optional[float] = ...,
        intensity: Optional[_Color] = ...,
        diffuse: Optional[_Color] = ...,
        specular: Optional[_Color] = ...,
        attenuation: Optional[_Vec3] = ...,
    ) -> Light: ...
    @property
    def kind(self) -> Literal["point", "directional", "spot"]: ...
    @property
    def position(self) -> Optional[Tuple[float, float, float]]: ...
    @position.setter
    def position(self, value: _Vec3) -> None: ...
    @property
    def direction(self) -> Optional[Tuple[float, float, float]]: ...
    @direction.setter
    def direction(self, value: _Vec3) -> None: ...
    @property
    def attenuation(self) -> Optional[Tuple[float, float, float]]: ...
    @attenuation.setter
    def attenuation(self, value: _Vec3) -> None: ...
    @property
    def cutoff(self) -> Optional[float]: ...
    @cutoff.setter
    def cutoff(self, value: float) -> None: ...
    @property
    def exponent(self) -> Optional[float]: ...
    @exponent.setter
    def exponent(self, value: float) -> None: ...
    @property
    def diffuse(self) -> Tuple[float, float, float]: ...
    @diffuse.setter
    def diffuse(self, value: _Color) -> None: ...
    @property
    def specular(self) -> Tuple[float, float, float]: ...
    @specular.setter
    def specular(self, value: _Color) -> None: ...
    def copy(self) -> Light: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Material:
    """The lecture's material: Oa, Od, Os, E, ka, kd, ks, n."""

    def __new__(
        cls,
        color: Optional[_Color] = ...,
        *,
        ambient_color: Optional[_Color] = ...,
        diffuse_color: Optional[_Color] = ...,
        specular_color: Optional[_Color] = ...,
        emission: Optional[_Color] = ...,
        ka: Optional[float] = ...,
        kd: Optional[float] = ...,
        ks: Optional[float] = ...,
        shininess: Optional[float] = ...,
        name: Optional[str] = ...,
    ) -> Material: ...
    @property
    def color(self) -> Tuple[float, float, float]: ...
    @color.setter
    def color(self, value: _Color) -> None: ...
    @property
    def ambient_color(self) -> Tuple[float, float, float]: ...
    @ambient_color.setter
    def ambient_color(self, value: _Color) -> None: ...
    @property
    def diffuse_color(self) -> Tuple[float, float, float]: ...
    @diffuse_color.setter
    def diffuse_color(self, value: _Color) -> None: ...
    @property
    def specular_color(self) -> Tuple[float, float, float]: ...
    @specular_color.setter
    def specular_color(self, value: _Color) -> None: ...
    @property
    def emission(self) -> Tuple[float, float, float]: ...
    @emission.setter
    def emission(self, value: _Color) -> None: ...
    ka: float
    kd: float
    ks: float
    shininess: float
    name: Optional[str]
    def copy(self) -> Material: ...
    def __eq__(self, other: object, /) -> bool: ...

@final
class Object:
    """A mesh placed in the world with a material: one [[objects]] entry."""

    def __new__(
        cls,
        mesh: _MeshLike,
        material: Optional[Material] = ...,
        *,
        translate: Optional[_Vec3] = ...,
        rotate: Optional[_Vec3] = ...,
        scale: Union[float, _Vec3, None] = ...,
        normals: Optional[_Normals] = ...,
    ) -> Object: ...
    @property
    def mesh(self) -> Mesh: ...
    @mesh.setter
    def mesh(self, value: _MeshLike) -> None: ...
    @property
    def material(self) -> Optional[Material]:
        """None when the object draws its mesh file's own materials (``mesh.materials``);
        setting None gives it those again (a default Material for a mesh without any)."""
    @material.setter
    def material(self, value: Optional[Material]) -> None: ...
    @property
    def translate(self) -> Tuple[float, float, float]: ...
    @translate.setter
    def translate(self, value: _Vec3) -> None: ...
    @property
    def rotate(self) -> Tuple[float, float, float]: ...
    @rotate.setter
    def rotate(self, value: _Vec3) -> None: ...
    @property
    def scale(self) -> Tuple[float, float, float]: ...
    @scale.setter
    def scale(self, value: Union[float, _Vec3]) -> None: ...
    normals: Optional[_Normals]
    def __eq__(self, other: object, /) -> bool: ...

@final
class Scene:
    """Everything needed to render an image: [render], [camera], [ambient], lights, objects."""

    def __new__(
        cls,
        *,
        width: Optional[int] = ...,
        height: Optional[int] = ...,
        shading: Optional[_Shading] = ...,
        background: Optional[_Color] = ...,
        cull: Optional[_Cull] = ...,
        two_sided: Optional[bool] = ...,
        interpolation: Optional[_Interpolation] = ...,
        specular: Optional[_Specular] = ...,
        viewer: Optional[_Viewer] = ...,
        encoding: Optional[_Encoding] = ...,
        attenuate_specular: Optional[bool] = ...,
        samples: Optional[int] = ...,
        alpha: Optional[bool] = ...,
        camera: Optional[Camera] = ...,
        ambient: Optional[_Color] = ...,
        lights: Optional[Sequence[Light]] = ...,
        objects: Optional[Sequence[Object]] = ...,
    ) -> Scene: ...
    @staticmethod
    def from_toml(path: _PathLike) -> Scene:
        """Reads a TOML scene file (errors as the CLI: file:line:column: message)."""
    @staticmethod
    def parse_toml(text: str, base_dir: Optional[_PathLike] = None) -> Scene:
        """Parses scene TOML from a string; mesh paths relative to ``base_dir``."""
    @staticmethod
    def room() -> Scene:
        """The built-in default scene, the lecture's room."""
    @staticmethod
    def from_mesh(
        mesh: _MeshLike,
        *,
        width: int = ...,
        height: int = ...,
        shading: _Shading = ...,
        background: _Color = ...,
        cull: _Cull = ...,
        two_sided: bool = ...,
        interpolation: _Interpolation = ...,
        specular: _Specular = ...,
        viewer: _Viewer = ...,
        encoding: _Encoding = ...,
        attenuate_specular: bool = ...,
        samples: int = ...,
        alpha: bool = ...,
    ) -> Scene:
        """A scene that frames ``mesh`` automatically, as ``litpipe render MESH.obj`` (4
        samples per pixel unless ``samples`` says otherwise)."""
    @staticmethod
    def load(path: _PathLike, **settings: Any) -> Scene:
        """What ``litpipe render PATH`` reads: a .toml scene or a mesh file, framed; the
        settings override the render settings like the CLI's flags."""
    def add(
        self,
        mesh: _MeshLike,
        material: Optional[Material] = ...,
        *,
        translate: Optional[_Vec3] = ...,
        rotate: Optional[_Vec3] = ...,
        scale: Union[float, _Vec3, None] = ...,
        normals: Optional[_Normals] = ...,
    ) -> Object:
        """Adds an object and returns it."""
    @overload
    def render(
        self,
        dtype: Optional[_DType] = ...,
        *,
        depth: Literal[False] = ...,
        coverage: Literal[False] = ...,
        position: Literal[False] = ...,
        normal: Literal[False] = ...,
        terms: Literal[False] = ...,
        light: None = ...,
        threads: Optional[int] = ...,
    ) -> Image: ...
    @overload
    def render(
        self,
        dtype: Optional[_DType] = ...,
        *,
        depth: bool = ...,
        coverage: bool = ...,
        position: bool = ...,
        normal: bool = ...,
        terms: bool = ...,
        light: Optional[int] = ...,
        threads: Optional[int] = ...,
    ) -> Union[Image, Frame]: ...
    def _repr_png_(self) -> bytes: ...
    def to_toml(self, path: Optional[_PathLike] = None) -> str:
        """The scene as TOML; with ``path``, also writes it (and array meshes as OBJ)."""
    def copy(self) -> Scene: ...
    def __copy__(self) -> Scene: ...
    width: int
    height: int
    shading: _Shading
    @property
    def background(self) -> Tuple[float, float, float]: ...
    @background.setter
    def background(self, value: _Color) -> None: ...
    cull: _Cull
    two_sided: bool
    interpolation: _Interpolation
    specular: _Specular
    viewer: _Viewer
    encoding: _Encoding
    attenuate_specular: bool
    samples: int
    """1, 2, 4, 8 or 16 samples per pixel."""
    alpha: bool
    """Whether the image is RGBA, with the covered fraction of the samples as alpha."""
    camera: Camera
    @property
    def ambient(self) -> Tuple[float, float, float]: ...
    @ambient.setter
    def ambient(self, value: _Color) -> None: ...
    @property
    def lights(self) -> List[Light]: ...
    @lights.setter
    def lights(self, value: Sequence[Light]) -> None: ...
    @property
    def objects(self) -> List[Object]: ...
    @objects.setter
    def objects(self, value: Sequence[Object]) -> None: ...
    def __eq__(self, other: object, /) -> bool: ...

def encode_png(image: npt.NDArray[np.uint8]) -> bytes:
    """Encodes an (H, W, 3) uint8 array as PNG bytes ((H, W, 4) as RGBA)."""

def write_png(path: _PathLike, image: npt.NDArray[np.uint8]) -> None:
    """Writes an (H, W, 3) uint8 array as PNG ((H, W, 4) as RGBA), atomically."""

class _BatchRenderer:
    """The batch engine with its renderers (one per worker), kept between calls; used by
    ``litpipe.batch``."""
    def __init__(
        self,
        views: str = "orbit:12",
        aovs: Sequence[str] = (),
        workers: int = 0,
        width: int = 512,
        height: int = 512,
        samples: int = 4,
        alpha: bool = False,
        time_limit: Optional[float] = None,
        max_triangles: int = 20000000,
        max_file_bytes: int = 4294967296,
        exr_compression: str = "rle",
        write_results: bool = True,
    ) -> None: ...
    def run(self, items: Sequence[Tuple[_PathLike, str]], out: _PathLike) -> Tuple[List[str], str]:
        """Renders ``(path, name)`` items into ``out``: the rows as JSON lines, the totals as JSON."""

def _batch_expand(inputs: Sequence[_PathLike]) -> List[Tuple[str, str]]:
    """Expands files, folders and .txt/.jsonl lists into ``(path, name)`` pairs."""

def _batch_write_results(out: _PathLike, lines: Sequence[str]) -> None:
    """Writes ``out/results.jsonl`` atomically."""
