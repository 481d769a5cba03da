"""Environment mapping for the numba backend (docs/spec.md, "Environment mapping"), float32:
the eye-space reflection, OpenGL's sphere-map coordinates and bump offsets; the look-up itself
(a sphere map's 2d texture, or a cube texture at the reflected direction: the face table of
§8.13 is the sampler's) goes through the one sampler (sampler.py). Written from the spec, not
shared with any other renderer.

A draw's row (records.DRAW "env", float32): mapping (1 sphere, 2 cube), sampler, bump sampler
(−1: none), the 2×2 bump matrix row-major.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import sampler


@njit(cache=True, inline="always")
def lookup(bank, env, n, p, uv, scr):
    """env(R) into scr.texel[0:4]; n = N unit, p = P the view-space position (the eye at the
    origin), uv the mesh's (u, v) (the bump texture's coordinates)."""
    nx, ny, nz = n
    px, py, pz = p
    ln = math.sqrt(px * px + py * py + pz * pz)
    inv = np.float32(1.0) / np.float32(ln) if ln > 0 else np.float32(0.0)
    ex = px * inv
    ey = py * inv
    ez = pz * inv
    d = np.float32(2.0) * (nx * ex + ny * ey + nz * ez)
    rx = ex - d * nx
    ry = ey - d * ny
    rz = -(ez - d * nz)                  # GL's eye space looks along -z
    out = scr.texel
    if env[0] != np.float32(1.0):
        sampler.sample(bank, int(env[1]), rx, ry, rz, scr.zero, out, scr.work)
        return
    m = np.float32(2.0) * np.float32(math.sqrt(rx * rx + ry * ry + (rz + np.float32(1.0)) ** 2))
    if not m > 0:
        m = np.float32(1.0)
    s = rx / m + np.float32(0.5)
    t = ry / m + np.float32(0.5)
    if env[2] >= 0:
        sampler.sample(bank, int(env[2]), uv[0], uv[1], 0.0, scr.zero, out, scr.work)
        du = np.float32(2.0) * np.float32(out[0]) - np.float32(1.0)
        dv = np.float32(2.0) * np.float32(out[1]) - np.float32(1.0)
        s = s + env[3] * du + env[4] * dv
        t = t + env[5] * du + env[6] * dv
    sampler.sample(bank, int(env[1]), s, t, 0.0, scr.zero, out, scr.work)
