"""Scalar helpers shared by the compiled kernels, with numpy's semantics (NaN propagates)."""

from __future__ import annotations

import math
from pathlib import Path

from controllers._jit import cached_jit

jit = cached_jit((Path(__file__),))


@jit
def maximum(a: float, b: float) -> float:
    """Return numpy.maximum of two floats: NaN if either is NaN."""
    if math.isnan(a) or math.isnan(b):
        return math.nan
    return a if a >= b else b


@jit
def minimum(a: float, b: float) -> float:
    """Return numpy.minimum of two floats: NaN if either is NaN."""
    if math.isnan(a) or math.isnan(b):
        return math.nan
    return a if a <= b else b
