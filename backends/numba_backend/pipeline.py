"""The numba backend's fragment pipeline: tiles in parallel, each triangle's covered samples, and
one per-sample function in docs/spec.md's order for every family:

  shading → texture stages and their combines (shading.colour) → alpha test → stencil test →
  depth test → stencil op and depth write → fog (RGB only) → blend → colour write

with supersampling (the sample grid) and the accumulation buffer (between passes) around it.
A draw's state is its record (records.DRAW); the planted bug is one bit of cfg.plant (bugs.py).

Buffers: color holds the stored values (0..255 for rgba8, float for rgba32f); depth the stored
depth (the integer k for d16/d24, the float32 value for d32f); stencil the stored byte.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange

from . import fragment as F
from . import sampler, shading
from .bugs import (ALPHA_BEFORE_TEXTURE, COMBINE_UNCLAMPED, DEPTH_OFF_IS_FAIL, FOG_BEFORE_TEXTURE,
                   PERSPECTIVE_DEPTH, TRUNCATE)
from .kernels import (HALF, SUBPIXEL, TILE, clamp01, depth_lower_bound, depth_pass, round_half_up, row_span,
                      tile_max_depth)

# assemble()'s triangles and the draw each comes from
Tris = namedtuple("Tris", "ea eb ec eth area bbox tz tiw tvar tflat draw")
Buffers = namedtuple("Buffers", "color depth stencil")
# the target: sample grid, formats, w-buffer range, depth scale, the planted bug
Raster = namedtuple("Raster", "ws hs color8 depth_kind depth_mode w_near w_range dscale plant")
Scratch = namedtuple("Scratch", "cval base src dst texel coords jac zero quad work")


@njit(cache=True)
def _scratch():
    return Scratch(np.empty(4, np.float32), np.empty(4, np.float32), np.empty(4, np.float32),
                   np.empty(4, np.float32), np.empty(4), np.empty(3), np.empty(6), np.zeros(6),
                   np.empty((3, 3), np.float32), np.empty(sampler.WORK_SHAPE))


@njit(cache=True, parallel=True)
def rasterize(tris, start, idx, draws, lights, bank, buf, cfg, threads):
    """Tiles in parallel (`threads`: numba's thread count); inside a tile, triangles in
    submission order (API order per sample)."""
    ntx = (cfg.ws + TILE - 1) // TILE
    ntiles = ntx * ((cfg.hs + TILE - 1) // TILE)
    # one chunk of consecutive tiles per thread (what prange's static schedule gives each
    # thread anyway), so the scratch arrays are made once per thread, not once per tile
    chunks = max(min(threads, ntiles), 1)
    for chunk in prange(chunks):
        scr = _scratch()
        for tile in range(chunk * ntiles // chunks, (chunk + 1) * ntiles // chunks):
            _tile(tile % ntx, tile // ntx, start[tile:tile + 2], idx, tris, draws, lights, bank, buf, cfg, scr)


@njit(cache=True, _nrt=False)
def _tile(tx, ty, span, idx, tris, draws, lights, bank, buf, cfg, scr):
    """One tile's triangles idx[span[0]:span[1]] in order. Compiled without reference counting
    (_nrt=False: nothing here allocates), whose increfs of the arrays taken from the record and
    the named tuples would cost more than a sample's arithmetic; the per-sample steps inline.

    Before a triangle's samples in a tile, a bound on its depth against the tile's largest
    stored depth skips the tile when no sample could pass a less/lequal/equal test. Exact only
    while a fragment that fails the depth test changes nothing, so never for a draw with the
    stencil test on (a depth-failed fragment runs the dpfail op); the alpha test, fog, blending
    and accumulation act only on fragments that pass the depth test, so they do not matter to
    it. Each row walks only the columns inside all three edges (row_span, exact integers).
    """
    hz = 0.0                     # the largest depth stored in the tile (valid unless hz_dirty)
    hz_dirty = True
    for k in range(span[0], span[1]):
        t = idx[k]
        box = (max(tris.bbox[t, 0], tx * TILE), min(tris.bbox[t, 1], tx * TILE + TILE - 1),
               max(tris.bbox[t, 2], ty * TILE), min(tris.bbox[t, 3], ty * TILE + TILE - 1))
        if box[0] > box[1] or box[2] > box[3]:
            continue
        rec = draws[tris.draw[t]]
        if (rec.depth_test != 0 and rec.stencil_on == 0 and cfg.depth_mode == 0
                and (cfg.plant & PERSPECTIVE_DEPTH) == 0 and 1 <= rec.depth_func <= 3
                and tris.eth[t, 0] >= 0 and tris.eth[t, 1] >= 0 and tris.eth[t, 2] >= 0):
            if hz_dirty:
                hz = tile_max_depth(buf.depth, tx, ty, cfg.ws, cfg.hs)
                hz_dirty = False
            ql = depth_lower_bound(tris.tz[t, 0], tris.tz[t, 1], tris.tz[t, 2], cfg.depth_kind, cfg.dscale)
            if ql > hz or (rec.depth_func == 1 and ql >= hz):
                continue                 # no sample of this tile can pass: nothing to do
        if _triangle(t, box, tris, rec, lights, bank, buf, cfg, scr):
            hz_dirty = True


@njit(cache=True, inline="always")
def _triangle(t, box, tris, rec, lights, bank, buf, cfg, scr):
    """Triangle t's covered samples in box (i0, i1, j0, j1) by incremental edge stepping;
    True when it wrote depth."""
    i0, i1, j0, j1 = box
    a0 = tris.ea[t, 0]
    a1 = tris.ea[t, 1]
    a2 = tris.ea[t, 2]
    th0 = tris.eth[t, 0]
    th1 = tris.eth[t, 1]
    th2 = tris.eth[t, 2]
    px = i0 * SUBPIXEL + HALF
    py = j0 * SUBPIXEL + HALF
    r0 = a0 * px + tris.eb[t, 0] * py + tris.ec[t, 0]
    r1 = a1 * px + tris.eb[t, 1] * py + tris.ec[t, 1]
    r2 = a2 * px + tris.eb[t, 2] * py + tris.ec[t, 2]
    sx0 = a0 * SUBPIXEL
    sx1 = a1 * SUBPIXEL
    sx2 = a2 * SUBPIXEL
    inva = np.float32(1.0) / np.float32(tris.area[t])
    wrote = False
    for j in range(j0, j1 + 1):
        lo, hi = row_span(i0, i1, r0, r1, r2, sx0, sx1, sx2, th0, th1, th2)
        e0 = r0 + sx0 * (lo - i0)
        e1 = r1 + sx1 * (lo - i0)
        e2 = r2 + sx2 * (lo - i0)
        for i in range(lo, hi + 1):
            if e0 >= th0 and e1 >= th1 and e2 >= th2:
                l = (np.float32(e0) * inva, np.float32(e1) * inva, np.float32(e2) * inva)
                if fragment(t, i, j, (e0, e1, e2), l, tris, rec, lights, bank, buf, cfg, scr):
                    wrote = True
            e0 += sx0
            e1 += sx1
            e2 += sx2
        r0 += tris.eb[t, 0] * SUBPIXEL
        r1 += tris.eb[t, 1] * SUBPIXEL
        r2 += tris.eb[t, 2] * SUBPIXEL
    return wrote


@njit(cache=True, inline="always")
def fragment(t, i, j, e, l, tris, rec, lights, bank, buf, cfg, scr):
    """One covered sample (i, j) of triangle t, edge values e (barycentrics l), in the spec's
    order; True when
    it wrote depth. Without an alpha test nothing before the depth test reads the colour, so
    shading and texturing wait until the sample passes (early depth, as hardware)."""
    eye = np.float32(0.0)
    shaded = rec.alpha_func != 7
    if shaded:
        eye = shading.colour(t, (i, j, e, l), tris, rec, lights, bank, cfg, scr)
        a = scr.base[3] if cfg.plant & ALPHA_BEFORE_TEXTURE else scr.cval[3]   # planted: untextured alpha
        if not F.compare(rec.alpha_func, clamp01(a), rec.alpha_ref):
            return False
    passed, wrote = _tests(t, i, j, l, tris, rec, buf, cfg)
    if passed:
        if not shaded:
            eye = shading.colour(t, (i, j, e, l), tris, rec, lights, bank, cfg, scr)
        _write(i, j, eye, rec, buf, cfg, scr)
    return wrote


@njit(cache=True, inline="always")
def _depth(t, l, tris, cfg):
    """The sample's depth, clamped and quantised to the format (window-linear z/w, or w)."""
    one = np.float32(1.0)
    l0, l1, l2 = l
    z0 = tris.tz[t, 0]
    if cfg.depth_mode == 0 and (cfg.plant & PERSPECTIVE_DEPTH) != 0:
        pw0 = l0 * tris.tiw[t, 0]
        pw1 = l1 * tris.tiw[t, 1]
        pw2 = l2 * tris.tiw[t, 2]
        dv = (pw0 * z0 + pw1 * tris.tz[t, 1] + pw2 * tris.tz[t, 2]) / (pw0 + pw1 + pw2)
    elif cfg.depth_mode == 0:
        dv = z0 + l1 * (tris.tz[t, 1] - z0) + l2 * (tris.tz[t, 2] - z0)
    else:
        sw = l0 * tris.tiw[t, 0] + l1 * tris.tiw[t, 1] + l2 * tris.tiw[t, 2]
        dv = ((one / sw) - np.float32(cfg.w_near)) / np.float32(cfg.w_range)
    dv = clamp01(dv)
    if cfg.depth_kind == 3:
        return np.float64(dv)
    return np.float64(round_half_up(np.float64(dv) * cfg.dscale))


@njit(cache=True, inline="always")
def _tests(t, i, j, l, tris, rec, buf, cfg):
    """Stencil test, depth test, stencil op, depth write: (passed both, wrote depth)."""
    st = rec.stencil
    s_ok = True
    sv = 0
    if rec.stencil_on != 0:
        sv = np.int64(buf.stencil[j, i])
        s_ok = F.compare(st[0], st[1] & st[2], sv & st[2])
    z_ok = True
    q = 0.0
    if cfg.depth_kind != 0:
        q = _depth(t, l, tris, cfg)
        if rec.depth_test != 0 and s_ok:
            z_ok = depth_pass(rec.depth_func, q, buf.depth[j, i])
    if rec.stencil_on != 0:
        if not s_ok:
            op = st[4]
        elif not z_ok or (rec.depth_test == 0 and (cfg.plant & DEPTH_OFF_IS_FAIL) != 0):
            op = st[5]
        else:
            op = st[6]
        ns = F.stencil_op(op, sv, st[1], cfg.plant)
        buf.stencil[j, i] = (sv & (255 - st[3])) | (ns & st[3])
    if not (s_ok and z_ok):
        return False, False
    if rec.depth_test != 0 and rec.depth_write != 0:
        buf.depth[j, i] = q
        return True, True
    return True, False


@njit(cache=True, inline="always")
def _write(i, j, eye, rec, buf, cfg, scr):
    """Fog (RGB), blend with the stored colour, colour write (RGBA8: rounded)."""
    one = np.float32(1.0)
    src = scr.src
    dst = scr.dst
    late = (cfg.plant & COMBINE_UNCLAMPED) != 0 and rec.n_stages > 0   # planted: clamped at the write
    for c in range(4):
        src[c] = scr.cval[c] if late else clamp01(scr.cval[c])
    if rec.fog_mode != 0 and (cfg.plant & FOG_BEFORE_TEXTURE) == 0:
        f = F.fog_factor(rec.fog_mode, abs(eye), rec.fog, cfg.plant)
        for c in range(3):
            src[c] = f * src[c] + (one - f) * rec.fog[c]
    if rec.blend_on != 0:
        for c in range(4):
            dst[c] = buf.color[j, i, c] / np.float32(255.0) if cfg.color8 != 0 else buf.color[j, i, c]
    for c in range(4):
        v = src[c]
        if rec.blend_on != 0:
            v = F.blend_channel(c, src, dst, rec.blend, rec.blend_color, cfg.plant)
        if cfg.color8 != 0:
            v = clamp01(v)
            if cfg.plant & TRUNCATE:
                v = np.float32(math.floor(np.float64(v) * 255.0))
            else:
                v = np.float32(round_half_up(np.float64(v) * 255.0))
        buf.color[j, i, c] = v
