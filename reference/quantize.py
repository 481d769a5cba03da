"""Storage formats (spec §Output, §Depth): what a buffer keeps of a float64 value.

The same formulas serve numpy (output images) and jax.numpy (the depth test quantises the
incoming value before comparing, as GL does), hence the `xp` argument.
"""
from __future__ import annotations

import numpy as np

DEPTH_CODES = {"none": 0, "d16": 1, "d24": 2, "d32f": 3}
_FIXED_BITS = {"d16": 16, "d24": 24}


def depth_fixed_step(fmt: str) -> float:
    """Spacing of a fixed-point depth format; for d32f the spacing just below 1.0; 0 for none."""
    if fmt in _FIXED_BITS:
        return 1.0 / float(2 ** _FIXED_BITS[fmt] - 1)
    if fmt == "d32f":
        return 2.0 ** -24
    return 0.0


def ulp32(xp, x):
    """Spacing of float32 at |x| (the step of a float32 store), as float64."""
    x32 = xp.abs(x).astype(np.float32)
    return (xp.nextafter(x32, np.float32(np.inf)) - x32).astype(np.float64)


def quantize_depth(xp, d, code):
    """Round depth to the stored format; `code` from DEPTH_CODES (may be a traced value)."""
    d = xp.clip(d, 0.0, 1.0)
    q16 = xp.floor(d * 65535.0 + 0.5) / 65535.0
    q24 = xp.floor(d * 16777215.0 + 0.5) / 16777215.0
    q32 = d.astype(np.float32).astype(np.float64)
    return xp.where(code == 1, q16, xp.where(code == 2, q24, xp.where(code == 3, q32, d)))


def depth_step(xp, d, fmt: str):
    """Spacing of the depth format at the stored value d (array)."""
    if fmt == "d32f":
        return ulp32(xp, d)
    return xp.full_like(d, depth_fixed_step(fmt))


def quantize_color(c: np.ndarray, fmt: str) -> np.ndarray:
    """rgba8: round(c·255)/255 (halves up); rgba32f: nearest float32. Values clamped to [0, 1]."""
    c = np.clip(c, 0.0, 1.0)
    if fmt == "rgba8":                   # in place: the same operations, no temporaries
        c *= 255.0
        c += 0.5
        np.floor(c, out=c)
        c /= 255.0
        return c
    return c.astype(np.float32).astype(np.float64)


def color_step(fmt: str) -> float | None:
    """The fixed-point step of a colour format (1/255 for rgba8); None for float formats."""
    return 1.0 / 255.0 if fmt == "rgba8" else None


def color_half_step(c: np.ndarray, fmt: str) -> np.ndarray:
    """Half the output format's step at c: 0.5/255 for rgba8, half a float32 ulp for rgba32f."""
    if fmt == "rgba8":
        return np.full_like(c, 0.5 / 255.0)
    return 0.5 * ulp32(np, c)
