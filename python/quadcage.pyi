# Type stub of the quadcage extension module (python/quadcage_module.cpp, python/py_io.cpp).
# Installed next to the compiled module (build/python/, or site-packages by pip). docs/python.md.
from os import PathLike
from typing import Any, Callable, Iterator, Literal, Optional, Sequence, Tuple, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Points = npt.NDArray[np.float64]            # (n, 3) float64
FaceArray = npt.NDArray[np.int64]           # (m, 3) or (m, 4) int64
FaceList = list[list[int]]
Faces = Union[FaceArray, FaceList]          # read()/Cage: an array when every face has 3 (or 4) corners
FacesIn = Union[ArrayLike, Sequence[Sequence[int]]]
Crease = Tuple[int, int, float]             # (v0, v1, sharpness); 10 = infinitely sharp
Creases = list[Crease]
StrPath = Union[str, PathLike[str]]
ProgressCallback = Callable[[str, int, int], Optional[bool]]

class InputError(ValueError):
    """Bad input data or file ("FILE:LINE: what"). A ValueError."""

class UsageError(ValueError):
    """Invalid option value, unsupported extension, unwritable output folder. A ValueError."""

class MeshTags(TypedDict):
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
    def V(self) -> Points: ...
    @property
    def faces(self) -> Faces: ...
    @property
    def creases(self) -> Creases: ...
    @property
    def t_vertices(self) -> list[int]: ...
    @property
    def report(self) -> Optional[dict[str, Any]]: ...
    def __iter__(self) -> Iterator[Any]: ...
    def __len__(self) -> int: ...

@overload
def read(path: StrPath, *, return_tags: Literal[False] = ...) -> Tuple[Points, Faces, Creases]: ...
@overload
def read(path: StrPath, *, return_tags: Literal[True]) -> Tuple[Points, Faces, Creases, MeshTags]: ...

def write(path: StrPath, V: ArrayLike, faces: FacesIn, creases: Optional[Sequence[Crease]] = None, *,
          t_vertices: Optional[Sequence[int]] = None, corners: Optional[Sequence[Tuple[int, float]]] = None,
          holes: Optional[Sequence[int]] = None, normals: Union[None, bool, ArrayLike] = None,
          precision: int = 17, binary: bool = False, levels: Optional[int] = None, cage: bool = False,
          scale: float = 1.0) -> None: ...

@overload
def remesh(V: ArrayLike, F: FacesIn, *, target_faces: int = 0, omega: float = 0.0, iterations: Optional[int] = None,
           post: bool = True, feature_angle: float = 35.0, feature_scale: Optional[float] = None,
           pure_quad: bool = False, fit_limit: bool = False, threads: int = 1, return_stats: Literal[False] = ...,
           return_cage: Literal[False] = ..., progress: Optional[ProgressCallback] = None,
           progress_interval: float = 0.1) -> Tuple[Points, FaceList]: ...
@overload
def remesh(V: ArrayLike, F: FacesIn, *, target_faces: int = 0, omega: float = 0.0, iterations: Optional[int] = None,
           post: bool = True, feature_angle: float = 35.0, feature_scale: Optional[float] = None,
           pure_quad: bool = False, fit_limit: bool = False, threads: int = 1, return_stats: Literal[True],
           return_cage: Literal[False] = ..., progress: Optional[ProgressCallback] = None,
           progress_interval: float = 0.1) -> Tuple[Points, FaceList, dict[str, Any]]: ...
@overload
def remesh(V: ArrayLike, F: FacesIn, *, target_faces: int = 0, omega: float = 0.0, iterations: Optional[int] = None,
           post: bool = True, feature_angle: float = 35.0, feature_scale: Optional[float] = None,
           pure_quad: bool = False, fit_limit: bool = False, threads: int = 1, return_stats: bool = False,
           return_cage: Literal[True], progress: Optional[ProgressCallback] = None,
           progress_interval: float = 0.1) -> Cage: ...

def subdivide(V: ArrayLike, faces: FacesIn, *, levels: int = 1, limit: bool = False,
              creases: Optional[Sequence[Crease]] = None) -> Tuple[Points, FaceList, Optional[Points]]: ...

def limit(V: ArrayLike, faces: FacesIn, *, levels: int = 2,
          creases: Optional[Sequence[Crease]] = None) -> Tuple[Points, FaceList, Points]: ...

def export_gltf(V: ArrayLike, faces: FacesIn, path: str, *, levels: int = 2, cage: bool = False,
                creases: Optional[Sequence[Crease]] = None, scale: float = 1.0) -> dict[str, Any]: ...

def stats(V: ArrayLike, faces: FacesIn, ref_V: Optional[ArrayLike] = None, ref_F: Optional[FacesIn] = None, *,
          samples: int = 200000, seed: int = 1, threads: int = 0) -> dict[str, Any]: ...

# Functions registered by other sources of the module that this stub does not list yet.
def __getattr__(name: str) -> Any: ...
