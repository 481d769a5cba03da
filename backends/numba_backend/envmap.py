"""Environment mapping for the numba backend (docs/spec.md, "Environment mapping"), float32:
the eye-space reflection, OpenGL's sphere-map coordinates and cube-face table (§8.13), bump
offsets, and a bilinear clamp-to-edge lookup of level 0. Written from the spec, not shared
with any other renderer.

A draw's parameter row (float32): mapping (1 sphere, 2 cube), texture index, w, h, bump
texture index (-1: none), its w, h, the 2×2 bump matrix row-major. Textures come stacked as
(T, 6, S, S, 4) float32 in [0, 1] (a 2d texture is face 0).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

N_PARAMS = 11


def stack(textures) -> np.ndarray:
    side = max([max(t.size) for t in textures] or [1])
    out = np.zeros((max(len(textures), 1), 6, side, side, 4), np.float32)
    for i, t in enumerate(textures):
        texels = np.asarray(t.texels, dtype=np.float32)
        if t.format == "rgba8":
            texels = texels / np.float32(255.0)
        if t.kind == "cube":
            out[i, :, :texels.shape[1], :texels.shape[2]] = texels
        else:
            out[i, 0, :texels.shape[0], :texels.shape[1]] = texels
    return out


@njit(cache=True, inline="always")
def _clampi(i, hi):
    return 0 if i < 0 else (hi if i > hi else i)


@njit(cache=True)
def bilinear(tex, k, face, w, h, s, t, out):
    x = s * np.float32(w) - np.float32(0.5)
    y = t * np.float32(h) - np.float32(0.5)
    fx0 = math.floor(x)
    fy0 = math.floor(y)
    fx = np.float32(x - fx0)
    fy = np.float32(y - fy0)
    i0 = _clampi(int(fx0), w - 1)
    i1 = _clampi(int(fx0) + 1, w - 1)
    j0 = _clampi(int(fy0), h - 1)
    j1 = _clampi(int(fy0) + 1, h - 1)
    one = np.float32(1.0)
    for c in range(4):
        top = (one - fx) * tex[k, face, j0, i0, c] + fx * tex[k, face, j0, i1, c]
        bot = (one - fx) * tex[k, face, j1, i0, c] + fx * tex[k, face, j1, i1, c]
        out[c] = (one - fy) * top + fy * bot


@njit(cache=True)
def lookup(tex, params, nx, ny, nz, px, py, pz, u, v, swap_faces, out):
    """env(R) into out[0:4]; N unit, P the view-space position (the eye at the origin)."""
    ln = math.sqrt(px * px + py * py + pz * pz)
    inv = np.float32(1.0) / np.float32(ln) if ln > 0 else np.float32(0.0)
    ex = px * inv
    ey = py * inv
    ez = pz * inv
    d = np.float32(2.0) * (nx * ex + ny * ey + nz * ez)
    rx = ex - d * nx
    ry = ey - d * ny
    rz = -(ez - d * nz)                  # GL's eye space looks along -z
    k = int(params[1])
    w = int(params[2])
    h = int(params[3])
    if params[0] == np.float32(1.0):
        m = np.float32(2.0) * np.float32(math.sqrt(rx * rx + ry * ry + (rz + np.float32(1.0)) ** 2))
        if not m > 0:
            m = np.float32(1.0)
        s = rx / m + np.float32(0.5)
        t = ry / m + np.float32(0.5)
        b = int(params[4])
        if b >= 0:
            bilinear(tex, b, 0, int(params[5]), int(params[6]), u, v, out)
            du = np.float32(2.0) * out[0] - np.float32(1.0)
            dv = np.float32(2.0) * out[1] - np.float32(1.0)
            s = s + params[7] * du + params[8] * dv
            t = t + params[9] * du + params[10] * dv
        bilinear(tex, k, 0, w, h, s, t, out)
        return
    ax = abs(rx)
    ay = abs(ry)
    az = abs(rz)
    if ax >= ay and ax >= az:
        face = 0 if rx >= 0 else 1
        sc = -rz if rx >= 0 else rz
        tc = -ry
        ma = ax
    elif ay >= az:
        face = 2 if ry >= 0 else 3
        sc = rx
        tc = rz if ry >= 0 else -rz
        ma = ay
    else:
        face = 4 if rz >= 0 else 5
        sc = rx if rz >= 0 else -rx
        tc = -ry
        ma = az
    if swap_faces != 0 and face < 2:     # planted: +x and -x exchanged
        face = 1 - face
    if not ma > 0:
        ma = np.float32(1.0)
    half = np.float32(0.5)
    bilinear(tex, k, face, w, h, half * (sc / ma + np.float32(1.0)), half * (tc / ma + np.float32(1.0)), out)
