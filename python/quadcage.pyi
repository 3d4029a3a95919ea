# Type stub of the quadcage extension module (python/quadcage_module.cpp, python/py_io.cpp).
# Installed next to the compiled module (build/python/, or site-packages by pip). docs/python.md.
from os import PathLike
from typing import Any, Callable, Iterator, Literal, Optional, Sequence, Tuple, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

_ArrayLike = npt.ArrayLike
_Points = npt.NDArray[np.float64]            # (n, 3) float64
_FaceArray = npt.NDArray[np.int64]           # (m, 3) or (m, 4) int64
_FaceList = list[list[int]]
_Faces = Union[_FaceArray, _FaceList]          # read()/Cage: an array when every face has 3 (or 4) corners
_FacesIn = Union[_ArrayLike, Sequence[Sequence[int]]]
_Crease = Tuple[int, int, float]             # (v0, v1, sharpness); 10 = infinitely sharp
_Creases = list[_Crease]
_StrPath = Union[str, PathLike[str]]
_ProgressCallback = Callable[[str, int, int], Optional[bool]]

class InputError(ValueError):
    """Bad input data or file ("FILE:LINE: what"). A ValueError."""

class UsageError(ValueError):
    """Invalid option value, unsupported extension, unwritable output folder. A ValueError."""

class _MeshTags(TypedDict):
    t_vertices: list[int]
    corners: list[Tuple[int, float]]
    holes: list[int]
    boundary: Literal["edge", "corner", "none"]
    boundary_tagged: bool
    crease_method: Literal["uniform", "chaikin"]
    smooth_triangles: bool
    unsupported: list[str]
    warnings: list[str]

class Cage:
    """A quad-dominant cage with its tags and the remesh report; unpacks as V, faces, creases."""
    @property
    def V(self) -> _Points: ...
    @property
    def faces(self) -> _Faces: ...
    @property
    def creases(self) -> _Creases: ...
    @property
    def t_vertices(self) -> list[int]: ...
    @property
    def report(self) -> Optional[dict[str, Any]]: ...
    def __iter__(self) -> Iterator[Any]: ...
    def __len__(self) -> int: ...

@overload
def read(path: _StrPath, *, return_tags: Literal[False] = ...) -> Tuple[_Points, _Faces, _Creases]: ...
@overload
def read(path: _StrPath, *, return_tags: Literal[True]) -> Tuple[_Points, _Faces, _Creases, _MeshTags]: ...

def write(path: _StrPath, V: _ArrayLike, faces: _FacesIn, creases: Optional[Sequence[_Crease]] = None, *,
          t_vertices: Optional[Sequence[int]] = None, corners: Optional[Sequence[Tuple[int, float]]] = None,
          holes: Optional[Sequence[int]] = None, normals: Union[None, bool, _ArrayLike] = None,
          precision: int = 17, binary: bool = False, levels: Optional[int] = None, cage: bool = False,
          scale: float = 1.0) -> None: ...

@overload
def remesh(V: _ArrayLike, F: _FacesIn, *, target_faces: int = 0, omega: float = 0.0, iterations: Optional[int] = None,
           post: bool = True, feature_angle: float = 35.0, feature_scale: Optional[float] = None, crease_spacing: Optional[float] = None, corner_spacing: Optional[float] = None,
           pure_quad: bool = False, lattice: bool = True, fit_limit: bool = False, on_surface: bool = False, threads: int = 1, return_stats: Literal[False] = ...,
           return_cage: Literal[False] = ..., progress: Optional[_ProgressCallback] = None,
           progress_interval: float = 0.1) -> Tuple[_Points, _FaceList]: ...
@overload
def remesh(V: _ArrayLike, F: _FacesIn, *, target_faces: int = 0, omega: float = 0.0, iterations: Optional[int] = None,
           post: bool = True, feature_angle: float = 35.0, feature_scale: Optional[float] = None, crease_spacing: Optional[float] = None, corner_spacing: Optional[float] = None,
           pure_quad: bool = False, lattice: bool = True, fit_limit: bool = False, on_surface: bool = False, threads: int = 1, return_stats: Literal[True],
           return_cage: Literal[False] = ..., progress: Optional[_ProgressCallback] = None,
           progress_interval: float = 0.1) -> Tuple[_Points, _FaceList, dict[str, Any]]: ...
@overload
def remesh(V: _ArrayLike, F: _FacesIn, *, target_faces: int = 0, omega: float = 0.0, iterations: Optional[int] = None,
           post: bool = True, feature_angle: float = 35.0, feature_scale: Optional[float] = None, crease_spacing: Optional[float] = None, corner_spacing: Optional[float] = None,
           pure_quad: bool = False, lattice: bool = True, fit_limit: bool = False, on_surface: bool = False, threads: int = 1, return_stats: bool = False,
           return_cage: Literal[True], progress: Optional[_ProgressCallback] = None,
           progress_interval: float = 0.1) -> Cage: ...

def subdivide(V: _ArrayLike, faces: _FacesIn, *, levels: int = 1, limit: bool = False,
              creases: Optional[Sequence[_Crease]] = None) -> Tuple[_Points, _FaceList, Optional[_Points]]: ...

def limit(V: _ArrayLike, faces: _FacesIn, *, levels: int = 2,
          creases: Optional[Sequence[_Crease]] = None) -> Tuple[_Points, _FaceList, _Points]: ...

def export_gltf(V: _ArrayLike, faces: _FacesIn, path: str, *, levels: int = 2, cage: bool = False,
                creases: Optional[Sequence[_Crease]] = None, scale: float = 1.0) -> dict[str, Any]: ...

def stats(V: _ArrayLike, faces: _FacesIn, ref_V: Optional[_ArrayLike] = None, ref_F: Optional[_FacesIn] = None, *,
          samples: int = 200000, seed: int = 1, threads: int = 0) -> dict[str, Any]: ...

# Functions registered by other sources of the module that this stub does not list yet.
def __getattr__(name: str) -> Any: ...
