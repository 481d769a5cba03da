"""The first two steps of the numba backend's fragment pipeline (docs/spec.md), per sample:
shading (flat / Gouraud / Phong, bump-mapped normals, environment look-ups, the lecture's
program) and then the texture stages with their combines, every texture through the one
sampler (sampler.py). float32 like the rest of the pipeline.

Attributes are interpolated perspective-correctly from the triangle's three vertices (the
varyings' columns: kernels.V_*); texture footprints come from the sample's 2×2 quad, as a GPU's
coarse derivatives: the quad's top-left sample against its right and lower neighbours, helper
samples extrapolated from the same edge functions.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from . import bump, envmap, sampler
from . import fragment as F
from .bugs import AFFINE, AFFINE_UV, COMBINE_UNCLAMPED, FOG_BEFORE_TEXTURE, NO_RENORMALIZE, TEXTURE_BIAS
from .kernels import (SHADE_BUMP, SHADE_ENV, SHADE_SEED, SUBPIXEL, V_COLOR, V_EYE, V_NORMAL, V_POS, V_SPEC,
                      V_STAGE, V_UV, clamp01, normalize3, shade)


@njit(cache=True, inline="always")
def _weights(t, l, tris, affine):
    """Perspective-correct weights (q0, q1, q2, 1/Σq) of the sample with barycentrics l."""
    q0, q1, q2 = l
    if not affine:
        q0 = q0 * tris.tiw[t, 0]
        q1 = q1 * tris.tiw[t, 1]
        q2 = q2 * tris.tiw[t, 2]
    return q0, q1, q2, np.float32(1.0) / (q0 + q1 + q2)


@njit(cache=True, inline="always")
def _at(tvar, t, k, w):
    q0, q1, q2, rs = w
    return (q0 * tvar[t, 0, k] + q1 * tvar[t, 1, k] + q2 * tvar[t, 2, k]) * rs


@njit(cache=True, _nrt=False)
def _quad(t, i, j, e, tris, affine, quad):
    """quad[m] = the normalised weights at the quad's top-left sample (m = 0), its right (1)
    and lower (2) neighbours."""
    qi = i - (i & 1)
    qj = j - (j & 1)
    for m in range(3):
        di = qi - i + (1 if m == 1 else 0)
        dj = qj - j + (1 if m == 2 else 0)
        x0 = e[0] + (tris.ea[t, 0] * di + tris.eb[t, 0] * dj) * SUBPIXEL
        x1 = e[1] + (tris.ea[t, 1] * di + tris.eb[t, 1] * dj) * SUBPIXEL
        x2 = e[2] + (tris.ea[t, 2] * di + tris.eb[t, 2] * dj) * SUBPIXEL
        inva = np.float32(1.0) / np.float32(tris.area[t])
        l = (np.float32(x0) * inva, np.float32(x1) * inva, np.float32(x2) * inva)
        q0, q1, q2, rs = _weights(t, l, tris, affine)
        quad[m, 0] = q0 * rs
        quad[m, 1] = q1 * rs
        quad[m, 2] = q2 * rs


@njit(cache=True, _nrt=False)
def _coords(t, base, n, w, quad, tris, scr):
    """scr.coords[0:n] at the sample and scr.jac (∂/∂x, ∂/∂y) from the quad, for the n
    varyings from column `base`."""
    tv = tris.tvar
    for c in range(3):
        scr.coords[c] = 0.0
        scr.jac[c] = 0.0
        scr.jac[3 + c] = 0.0
    for c in range(n):
        k = base + c
        v00 = quad[0, 0] * tv[t, 0, k] + quad[0, 1] * tv[t, 1, k] + quad[0, 2] * tv[t, 2, k]
        v10 = quad[1, 0] * tv[t, 0, k] + quad[1, 1] * tv[t, 1, k] + quad[1, 2] * tv[t, 2, k]
        v01 = quad[2, 0] * tv[t, 0, k] + quad[2, 1] * tv[t, 1, k] + quad[2, 2] * tv[t, 2, k]
        scr.coords[c] = _at(tv, t, k, w)
        scr.jac[c] = v10 - v00
        scr.jac[3 + c] = v01 - v00


@njit(cache=True, inline="always")
def _lit(t, w, tris, rec, lights, bank, cfg, scr):
    """Phong, bump-mapped Phong or an environment look-up at the sample, into scr.cval."""
    tv = tris.tvar
    cval = scr.cval
    nx = _at(tv, t, V_NORMAL, w)
    ny = _at(tv, t, V_NORMAL + 1, w)
    nz = _at(tv, t, V_NORMAL + 2, w)
    uv = (_at(tv, t, V_UV, w), _at(tv, t, V_UV + 1, w))
    if rec.shading == SHADE_BUMP:
        nx, ny, nz = bump.perturbed_normal(rec.bump, uv[0], uv[1], cfg.plant, bank, scr)
    p = (_at(tv, t, V_POS, w), _at(tv, t, V_POS + 1, w), _at(tv, t, V_POS + 2, w))
    if (cfg.plant & NO_RENORMALIZE) == 0:
        nx, ny, nz = normalize3(nx, ny, nz)
    if rec.shading == SHADE_ENV:
        envmap.lookup(bank, rec.env, (nx, ny, nz), p, uv, scr)
        for c in range(4):
            cval[c] = cval[c] * np.float32(scr.texel[c])
        return
    r, g, b, a = shade(p, (nx, ny, nz), (cval[0], cval[1], cval[2], cval[3]), rec.material, lights, cfg.plant)
    cval[0] = r
    cval[1] = g
    cval[2] = b
    cval[3] = a


@njit(cache=True, _nrt=False)
def _program(t, at, w, tris, rec, bank, cfg, scr):
    """The lecture's pixel shader: clamp(texture(u, v)·Diff + Spec), alpha the texel's."""
    i, j, e, _ = at
    _quad(t, i, j, e, tris, (cfg.plant & AFFINE) != 0, scr.quad)
    _coords(t, V_UV, 2, w, scr.quad, tris, scr)
    sampler.sample(bank, rec.program, scr.coords[0], scr.coords[1], 0.0, scr.jac, scr.texel, scr.work)
    for c in range(3):
        sp = _at(tris.tvar, t, V_SPEC + c, w)
        scr.cval[c] = clamp01(np.float32(scr.texel[c]) * scr.cval[c] + sp)
    scr.cval[3] = np.float32(scr.texel[3])


@njit(cache=True, _nrt=False)
def _combine(op, col, tex, clamp):
    """OpenGL's texture environment: replace, modulate, decal, add; each result clamped."""
    if op == 0:
        for c in range(4):
            col[c] = np.float32(tex[c])
    elif op == 1:
        for c in range(4):
            col[c] = col[c] * np.float32(tex[c])
    elif op == 2:
        a = np.float32(tex[3])
        for c in range(3):
            col[c] = col[c] * (np.float32(1.0) - a) + np.float32(tex[c]) * a
    else:
        for c in range(3):
            col[c] = col[c] + np.float32(tex[c])
        col[3] = col[3] * np.float32(tex[3])
    if clamp:
        for c in range(4):
            col[c] = clamp01(col[c])


@njit(cache=True, _nrt=False)
def _stages(t, at, tris, rec, bank, cfg, scr):
    """The draw's texture stages in order, each combining its texel with the colour so far."""
    i, j, e, l = at
    affine = (cfg.plant & (AFFINE | AFFINE_UV)) != 0
    w = _weights(t, l, tris, affine)
    _quad(t, i, j, e, tris, affine, scr.quad)
    late = (cfg.plant & COMBINE_UNCLAMPED) != 0     # planted: the last result clamped at the write
    for s in range(rec.n_stages):
        _coords(t, V_STAGE + 3 * s, 3, w, scr.quad, tris, scr)
        sampler.sample(bank, rec.stage_sampler[s], scr.coords[0], scr.coords[1], scr.coords[2], scr.jac,
                       scr.texel, scr.work)
        _combine(rec.stage_combine[s], scr.cval, scr.texel, not (late and s == rec.n_stages - 1))
    if cfg.plant & TEXTURE_BIAS:                 # planted: one 8-bit step after texturing
        for c in range(4):
            scr.cval[c] = clamp01(scr.cval[c] + np.float32(1.0 / 255.0))


@njit(cache=True, inline="always")
def colour(t, at, tris, rec, lights, bank, cfg, scr):
    """Shading, then the texture stages, into scr.cval (scr.base keeps the shaded colour), for
    the sample at = (i, j, edge values, barycentrics) of triangle t; returns the eye distance
    |z_view| for fog."""
    i, j, e, l = at
    w = _weights(t, l, tris, (cfg.plant & AFFINE) != 0)
    tv = tris.tvar
    cval = scr.cval
    for c in range(4):
        cval[c] = tris.tflat[t, c] if rec.shading == 1 else _at(tv, t, V_COLOR + c, w)
    if rec.shading == SHADE_SEED:
        _program(t, at, w, tris, rec, bank, cfg, scr)
    elif rec.shading >= 3:
        _lit(t, w, tris, rec, lights, bank, cfg, scr)
    eye = _at(tv, t, V_EYE, w)
    for c in range(4):
        scr.base[c] = cval[c]
    if cfg.plant & FOG_BEFORE_TEXTURE and rec.fog_mode != 0:     # planted: fog, then the stages
        f = F.fog_factor(rec.fog_mode, abs(eye), rec.fog, cfg.plant)
        for c in range(3):
            cval[c] = f * clamp01(cval[c]) + (np.float32(1.0) - f) * rec.fog[c]
    if rec.n_stages:
        _stages(t, at, tris, rec, bank, cfg, scr)
    return eye
