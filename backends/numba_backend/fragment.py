"""The numba rasterizer's per-fragment operations (docs/spec.md, "Per-fragment operations"):
fog, alpha test, stencil, blending per sample, and the accumulation buffer between passes.

float32 arithmetic like the rest of the pipeline; RGBA8 blending reads the stored byte and
writes round(result·255), as a GPU's blender does. The state is the draw's record
(records.py: fog, blend, stencil fields; codes are the indices of the contract's tuples,
conformance.contract.fragment). `plant` is the planted bug's bit (bugs.py); 0 is correct.
pipeline.py calls these in the spec's order.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .bugs import FOG_INVERTED, INCR_WRAPS, PREMULT_AS_STRAIGHT


@njit(cache=True, inline="always")
def fog_factor(mode, z, fog, plant):
    """f of the fog row [r, g, b, start, end, density] at eye distance z, clamped."""
    one = np.float32(1.0)
    if mode == 1:
        span = fog[4] - fog[3]
        f = (fog[4] - z) / span
    elif mode == 2:
        f = np.float32(math.exp(-fog[5] * z))
    else:
        dz = fog[5] * z
        f = np.float32(math.exp(-dz * dz))
    f = min(max(f, np.float32(0.0)), one)
    if plant & FOG_INVERTED:
        f = one - f
    return f


@njit(cache=True, inline="always")
def compare(func, a, b):
    """a FUNC b for the contract's compare codes (never … always)."""
    if func == 1:
        return a < b
    if func == 2:
        return a == b
    if func == 3:
        return a <= b
    if func == 4:
        return a > b
    if func == 5:
        return a != b
    if func == 6:
        return a >= b
    return func == 7


@njit(cache=True, inline="always")
def stencil_op(op, s, ref, plant):
    if op == 1:
        return 0
    if op == 2:
        return ref
    if op == 3:
        if plant & INCR_WRAPS:
            return (s + 1) & 255
        return min(s + 1, 255)
    if op == 4:
        return max(s - 1, 0)
    if op == 5:
        return 255 - s
    if op == 6:
        return (s + 1) & 255
    if op == 7:
        return (s - 1) & 255
    return s


@njit(cache=True, inline="always")
def _factor(code, c, s, d, const):
    """Blend factor `code` for channel c of source s and destination d (4-arrays)."""
    one = np.float32(1.0)
    if code == 0:
        return np.float32(0.0)
    if code == 1:
        return one
    if code == 2:
        return s[c]
    if code == 3:
        return one - s[c]
    if code == 4:
        return d[c]
    if code == 5:
        return one - d[c]
    if code == 6:
        return s[3]
    if code == 7:
        return one - s[3]
    if code == 8:
        return d[3]
    if code == 9:
        return one - d[3]
    if code == 10:
        return const[c]
    if code == 11:
        return one - const[c]
    if code == 12:
        return const[3]
    if code == 13:
        return one - const[3]
    if c == 3:                   # src_alpha_saturate
        return one
    return min(s[3], one - d[3])


@njit(cache=True, inline="always")
def blend_channel(c, s, d, codes, const, plant):
    """Channel c of the blend; codes = [src_rgb, dst_rgb, src_a, dst_a, eq_rgb, eq_a]."""
    if c < 3:
        fs_code, fd_code, eq = codes[0], codes[1], codes[4]
        if fs_code == 1 and plant & PREMULT_AS_STRAIGHT:
            fs_code = 6
    else:
        fs_code, fd_code, eq = codes[2], codes[3], codes[5]
    if eq == 3:
        return min(s[c], d[c])
    if eq == 4:
        return max(s[c], d[c])
    a = s[c] * _factor(fs_code, c, s, d, const)
    b = d[c] * _factor(fd_code, c, s, d, const)
    if eq == 1:
        return a - b
    if eq == 2:
        return b - a
    return a + b


def accumulate(ops, color, acc, color8):
    """A pass's accumulation ops on the whole (supersampled) buffer, float32 like an RGBA32F
    accumulation target; `color` holds stored values (0..255 for RGBA8)."""
    scale = np.float32(255.0) if color8 else np.float32(1.0)
    for op, value in ops:
        v = np.float32(value)
        if op == "accum":
            acc += v * (color / scale)
        elif op == "load":
            acc[...] = v * (color / scale)
        elif op == "mult":
            acc *= v
        elif op == "add":
            acc += v
        else:                                  # return: written to the colour buffer as stored
            out = v * acc
            if color8:
                x = np.clip(out.astype(np.float64), 0.0, 1.0) * 255.0
                f = np.floor(x)
                color[...] = np.where(x - f >= 0.5, f + 1.0, f).astype(np.float32)
            else:
                color[...] = out
