"""numba's ``njit(cache=True)`` with a cache folder that cannot go stale, for any kernel family.

numba checks a cached function against the time stamp of its own source file only, so a kernel
that calls a compiled function of another file could load stale machine code after that file
changed. A family of kernels therefore names its cache folder by a hash of every one of its
source files (and of this one): an edit to any of them starts a fresh folder.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

try:
    import numba
except ImportError:  # pragma: no cover - numba is a dependency; this keeps the reference usable
    numba = None  # type: ignore[assignment]

AVAILABLE: bool = numba is not None and not getattr(numba.config, "DISABLE_JIT", False)
"""Whether kernels are compiled (else their callers use the numpy reference)."""


def user_cache_base() -> str:
    """Return ``$FLIGHTSIM_CACHE`` or the user cache folder's ``flightsim`` (~/.cache/flightsim).

    Outside the source tree: an installed package may not be writable, and a checkout should
    not collect compiled files.
    """
    return os.environ.get("FLIGHTSIM_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "flightsim")


def cache_dir(sources: Sequence[Path]) -> str:
    """Return ``<user cache>/numba/<hash of sources and this file>``."""
    digest = hashlib.sha256()
    for path in (*sources, Path(__file__)):
        digest.update(Path(path).read_bytes())
    return os.path.join(user_cache_base(), "numba", digest.hexdigest()[:12])


def cached_jit(sources: Sequence[Path]) -> Callable[[Callable[..., Any]], Any]:
    """Return a decorator: ``numba.njit(cache=True)`` into :func:`cache_dir` of ``sources``.

    Without numba the decorator returns the function itself. A ``NUMBA_CACHE_DIR`` set by the
    user wins.
    """
    folder: list[str] = []  # computed at the first decoration, once

    def jit(func: Callable[..., Any]) -> Any:
        if numba is None:  # pragma: no cover
            return func
        if not folder:
            folder.append(cache_dir(sources))
        # numba fixes a function's cache folder when it is decorated, from config.CACHE_DIR;
        # set it for these kernels only, so that other numba users keep their own.
        config: Any = numba.config
        saved = config.CACHE_DIR
        config.CACHE_DIR = saved or folder[0]
        try:
            return numba.njit(cache=True)(func)
        finally:
            config.CACHE_DIR = saved

    return jit


def blas_layout(a: np.ndarray) -> np.ndarray:
    """Return ``a`` as numpy keeps it when it is contiguous in either order, else a C copy.

    A product's rounding depends on the operand's memory order (BLAS walks a C and an F matrix
    differently): the kernels get the reference's own layout, so their products are its bits.
    """
    return a if a.flags.c_contiguous or a.flags.f_contiguous else np.ascontiguousarray(a)


def swap_class(obj: object, reference: type, twin: type) -> bool:
    """Make ``obj`` — of exactly the class ``reference`` — a ``twin`` in place, then reset it.

    Every holder of ``obj`` then steps the twin; a subclass of ``reference`` (which may step
    differently) is left alone. Returns whether the swap was made.
    """
    if type(obj) is not reference:
        return False
    obj.__class__ = twin
    obj.reset()  # type: ignore[attr-defined]
    return True
