"""libdeafilm, deasim's native library (fmu_src/library/): the film's C
(the specimen and the Ogden law, deasim.film.library) and the step loop of a
Co-Simulation run (deasim.runtime.fmu), shipped in the wheel and loaded once
through ctypes."""

from __future__ import annotations

import ctypes
import os
from functools import lru_cache
from pathlib import Path

import numpy as np

from deasim.runtime.resources import data_dir

ENV_LIBRARY = "DEASIM_FILM_LIBRARY"
ABI_VERSION = 3
MODES = {"pure-shear": 0, "uniaxial": 1, "equibiaxial": 2}

_DOUBLES = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
_BYTES = np.ctypeslib.ndpointer(dtype=np.uint8, flags="C_CONTIGUOUS")


class FilmLibraryError(RuntimeError):
    """libdeafilm is missing or refused a value (its message says which)."""


def library_path() -> Path:
    """$DEASIM_FILM_LIBRARY, else the one the package carries."""
    env = os.environ.get(ENV_LIBRARY)
    path = Path(env) if env else data_dir() / "libdeafilm.so"
    if not path.exists():
        raise FilmLibraryError(f"{path} is missing: the package was installed without its film library "
                               "(run ./build.sh in a checkout, or install the wheel build/dist/deasim-*.whl)")
    return path


@lru_cache(maxsize=None)
def _load(path: str) -> ctypes.CDLL:
    lib = ctypes.CDLL(path)
    lib.deafilm_abi_version.restype = ctypes.c_int
    if lib.deafilm_abi_version() != ABI_VERSION:
        raise FilmLibraryError(f"{path}: ABI version {lib.deafilm_abi_version()}, this deasim needs {ABI_VERSION}")
    lib.deafilm_max_ogden_terms.restype = ctypes.c_int
    lib.deafilm_max_prony_terms.restype = ctypes.c_int
    size_t = ctypes.c_size_t
    lib.deafilm_specimen_run.restype = ctypes.c_int
    lib.deafilm_specimen_run.argtypes = [
        ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_double,
        ctypes.c_int, _DOUBLES, _DOUBLES, ctypes.c_int, _DOUBLES, _DOUBLES,
        size_t, _DOUBLES, _DOUBLES, _DOUBLES, _DOUBLES, _BYTES, ctypes.c_char_p, size_t]
    lib.deafilm_elastic.restype = ctypes.c_int
    lib.deafilm_elastic.argtypes = [
        ctypes.c_int, ctypes.c_double, ctypes.c_int, _DOUBLES, _DOUBLES, size_t, _DOUBLES, _DOUBLES, _DOUBLES,
        ctypes.c_char_p, size_t]
    lib.deasim_step_loop.restype = size_t
    lib.deasim_step_loop.argtypes = [
        ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, size_t,
        ctypes.c_void_p, size_t, size_t, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
        ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_int)]
    return lib


def library() -> ctypes.CDLL:
    return _load(str(library_path()))


