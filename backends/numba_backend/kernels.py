"""The numba kernels of the software rasterizer: vertex stage, assembly + clipping + setup,
binning, and the helpers of the tiled rasterization (pipeline.py).

All arithmetic of the pipeline proper is float32 (as a GPU's shader cores) and integer
(fixed-point window coordinates, edge functions). Every behaviour that the planted-bug
variants change is a *runtime argument* (`plant`, bugs.py), so one compiled kernel serves
every variant.

Codes used across the kernels (the backend module maps the Scene's strings to them):
  topology  0 triangles, 1 strip, 2 fan
  shading   0 unlit, 1 flat, 2 gouraud, 3 phong
  cull      0 none, 1 back, 2 front
  fill      0 top-left (correct), 1 bottom-right (planted bug)
  plant     the planted bug's bit (bugs.py); 0 is correct
  depth kind 0 none, 1 d16, 2 d24, 3 d32f; depth mode 0 z, 1 w
  depth func 0 never, 1 less, 2 equal, 3 lequal, 4 greater, 5 notequal, 6 gequal, 7 always
  light row  [type (0 directional, 1 point), r, g, b, x, y, z, 0] in view space; for a
             directional light xyz is already L = -normalize(direction_view)
  material   [r, g, b, a, ka, kd, ks, shininess]
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import bugs

SUBPIXEL_BITS = 8
SUBPIXEL = 1 << SUBPIXEL_BITS          # fixed-point units per sample step
HALF = SUBPIXEL >> 1                   # a sample centre sits half a step in
TILE = 8                               # tile side in samples
# varyings, each at its own columns: colour (the program's Diff), view-space normal and position,
# eye distance, mesh (u, v) (bump, environment bump, the program), the program's Spec, then three
# coordinates per texture stage
V_COLOR, V_NORMAL, V_POS, V_EYE, V_UV, V_SPEC, V_STAGE = 0, 4, 7, 10, 11, 13, 16
NVAR = V_STAGE                         # varyings of a draw without texture stages
SHADE_BUMP = 4                         # the record's shading code of a bump-mapped Phong draw
SHADE_ENV = 5                          # … and of an environment-mapped one
SHADE_SEED = 6                         # … and of the lecture's program
MAX_POLY = 16                          # polygon buffer: 3 vertices + one per clip plane = 9
MAX_FAN = 7                            # triangles a clipped 9-gon fans into


# ---------------------------------------------------------------- shading helpers

@njit(cache=True, inline="always")
def normalize3(x, y, z):
    """Unit vector in float32; a zero or non-finite vector gives (0, 0, 0), never NaN."""
    m = abs(x)
    if abs(y) > m:
        m = abs(y)
    if abs(z) > m:
        m = abs(z)
    if not (m > np.float32(0.0)) or not math.isfinite(m):
        return np.float32(0.0), np.float32(0.0), np.float32(0.0)
    x = x / m
    y = y / m
    z = z / m
    ln = math.sqrt(x * x + y * y + z * z)
    return x / ln, y / ln, z / ln


@njit(cache=True, inline="always")
def round_half_up(x):
    """Nearest integer, ties up, without the floor(x + 0.5) double rounding."""
    f = math.floor(x)
    return f + 1 if x - f >= 0.5 else f


@njit(cache=True, inline="always")
def clamp01(v):
    if v > np.float32(1.0):
        return np.float32(1.0)
    if v >= np.float32(0.0):
        return v
    return np.float32(0.0)           # negative or NaN


@njit(cache=True)
def shade(p, n, c, mat, lights, plant):
    """The spec's Phong model in view space, float32, at the point p = (x, y, z) with unit (or
    zero) normal n and colour c = (r, g, b, a); returns the lit (r, g, b, a)."""
    px, py, pz = p
    nx, ny, nz = n
    cr, cg, cb, ca = c
    zero = np.float32(0.0)
    two = np.float32(2.0)
    vx, vy, vz = normalize3(-px, -py, -pz)
    ka = mat[4]
    kd = mat[5]
    ks = mat[6]
    h = mat[7]
    r = cr * ka
    g = cg * ka
    b = cb * ka
    for li in range(lights.shape[0]):
        if lights[li, 0] == zero:
            lx = lights[li, 4]
            ly = lights[li, 5]
            lz = lights[li, 6]
        else:
            lx, ly, lz = normalize3(lights[li, 4] - px, lights[li, 5] - py, lights[li, 6] - pz)
        ndl = nx * lx + ny * ly + nz * lz
        diff = ndl if ndl > zero else zero
        s = zero
        # no highlight from a light behind the surface (spec, as GL)
        if ndl > zero or (plant & bugs.UNGATED_SPECULAR) != 0:
            rx = two * ndl * nx - lx
            ry = two * ndl * ny - ly
            rz = two * ndl * nz - lz
            rv = rx * vx + ry * vy + rz * vz
            if not (rv > zero):
                rv = zero
            s = math.pow(rv, h)      # powf(0, 0) = 1, as the spec asks
        lr = lights[li, 1]
        lg = lights[li, 2]
        lb = lights[li, 3]
        sr = lr * ks * s
        sg = lg * ks * s
        sb = lb * ks * s
        if (plant & bugs.SPECULAR_TIMES_MATERIAL) != 0:
            sr *= cr
            sg *= cg
            sb *= cb
        r += cr * lr * kd * diff + sr
        g += cg * lg * kd * diff + sg
        b += cb * lb * kd * diff + sb
    return clamp01(r), clamp01(g), clamp01(b), ca


# ---------------------------------------------------------------- vertex stage

@njit(cache=True)
def vertex_stage(verts, wv, proj, nmat, mat, lights, shading, clip, var, plant):
    """Per vertex of verts = (positions, normals, colours, uvs): p_clip = p · WV · P (float32
    row vectors) and the varyings.

    unlit: var = C;  flat/gouraud: var = lit colour at the vertex;  phong: var = C, the
    unit view-space normal (the spec normalises every transformed normal; the interpolated
    one is renormalised per sample) and the view-space position.
    """
    pos, nrm, col, uv = verts
    zero = np.float32(0.0)
    one = np.float32(1.0)
    pv = np.empty(4, np.float32)
    for i in range(pos.shape[0]):
        for j in range(4):
            acc = zero
            for k in range(4):
                acc += pos[i, k] * wv[k, j]
            pv[j] = acc
        for j in range(4):
            acc = zero
            for k in range(4):
                acc += pv[k] * proj[k, j]
            clip[i, j] = acc
        cr = mat[0] * col[i, 0]
        cg = mat[1] * col[i, 1]
        cb = mat[2] * col[i, 2]
        ca = mat[3] * col[i, 3]
        for k in range(var.shape[1]):
            var[i, k] = zero
        var[i, V_UV] = uv[i, 0]
        var[i, V_UV + 1] = uv[i, 1]
        # eye distance for fog: |z| of the view-space point
        var[i, 10] = abs(pv[2] / pv[3]) if pv[3] != zero and pv[3] != one else abs(pv[2])
        if shading == 0:
            var[i, 0] = cr
            var[i, 1] = cg
            var[i, 2] = cb
            var[i, 3] = ca
            continue
        w = pv[3]
        if w != zero and w != one:
            px = pv[0] / w
            py = pv[1] / w
            pz = pv[2] / w
        else:
            px = pv[0]
            py = pv[1]
            pz = pv[2]
        nx = nrm[i, 0] * nmat[0, 0] + nrm[i, 1] * nmat[1, 0] + nrm[i, 2] * nmat[2, 0]
        ny = nrm[i, 0] * nmat[0, 1] + nrm[i, 1] * nmat[1, 1] + nrm[i, 2] * nmat[2, 1]
        nz = nrm[i, 0] * nmat[0, 2] + nrm[i, 1] * nmat[1, 2] + nrm[i, 2] * nmat[2, 2]
        nx, ny, nz = normalize3(nx, ny, nz)
        if shading == 3 or shading == SHADE_BUMP or shading == SHADE_ENV:
            var[i, 0] = cr
            var[i, 1] = cg
            var[i, 2] = cb
            var[i, 3] = ca
            var[i, 4] = nx
            var[i, 5] = ny
            var[i, 6] = nz
            var[i, 7] = px
            var[i, 8] = py
            var[i, 9] = pz
        else:
            r, g, b, a = shade((px, py, pz), (nx, ny, nz), (cr, cg, cb, ca), mat, lights, plant)
            var[i, 0] = r
            var[i, 1] = g
            var[i, 2] = b
            var[i, 3] = a


# ---------------------------------------------------------------- assembly, clipping, setup

@njit(cache=True, inline="always")
def plane_dist(x, y, z, w, plane):
    if plane == 0:
        return z               # near: z >= 0
    if plane == 1:
        return w - z           # far: z <= w
    if plane == 2:
        return w + x
    if plane == 3:
        return w - x
    if plane == 4:
        return w + y
    return w - y


@njit(cache=True, inline="always")
def outcode(clip, v):
    x = clip[v, 0]
    y = clip[v, 1]
    z = clip[v, 2]
    w = clip[v, 3]
    code = 0
    for p in range(6):
        if plane_dist(x, y, z, w, p) < np.float32(0.0):
            code |= 1 << p
    return code


@njit(cache=True)
def _primitives(seq, topology, clip):
    """Per source triangle its vertices and how many output triangles it may give: 0 (not
    drawable: non-finite or wholly outside one plane), 1 (inside every plane) or MAX_FAN."""
    m = seq.shape[0]
    if topology == 0:
        ntri = m // 3
    else:
        ntri = m - 2 if m >= 3 else 0
    tri = np.empty((ntri, 3), np.int64)
    bound = np.zeros(ntri, np.int64)
    for t in range(ntri):
        if topology == 0:
            a = seq[3 * t]
            b = seq[3 * t + 1]
            c = seq[3 * t + 2]
        elif topology == 1:
            if t % 2 == 0:
                a = seq[t]
                b = seq[t + 1]
            else:
                a = seq[t + 1]
                b = seq[t]
            c = seq[t + 2]
        else:
            a = seq[0]
            b = seq[t + 1]
            c = seq[t + 2]
        tri[t, 0] = a
        tri[t, 1] = b
        tri[t, 2] = c
        finite = True
        for v in (a, b, c):
            for k in range(4):
                if not math.isfinite(clip[v, k]):
                    finite = False
        if not finite:
            continue                      # overflowed vertex stage: nothing drawable
        ca = outcode(clip, a)
        cb = outcode(clip, b)
        cc = outcode(clip, c)
        if ca & cb & cc:
            continue                      # wholly outside one plane
        bound[t] = 1 if (ca | cb | cc) == 0 else MAX_FAN
    return tri, bound


@njit(cache=True)
def _facing(clip, a, b, c):
    """(drawable, front): the sign of det[x y w] (= the NDC signed area where w > 0)."""
    x0 = np.float64(clip[a, 0]); y0 = np.float64(clip[a, 1]); w0 = np.float64(clip[a, 3])
    x1 = np.float64(clip[b, 0]); y1 = np.float64(clip[b, 1]); w1 = np.float64(clip[b, 3])
    x2 = np.float64(clip[c, 0]); y2 = np.float64(clip[c, 1]); w2 = np.float64(clip[c, 3])
    det = x0 * (y1 * w2 - y2 * w1) - y0 * (x1 * w2 - x2 * w1) + w0 * (x1 * y2 - x2 * y1)
    if not (det != 0.0) or not math.isfinite(det):
        return False, False                # zero area (or edge-on through the eye)
    return True, det > 0.0                 # counter-clockwise in NDC, y up


@njit(cache=True)
def _clip_polygon(poly, codes):
    """Sutherland–Hodgman against the planes in `codes`, from poly[0] (3 vertices): (buffer, n)."""
    zero = np.float32(0.0)
    nc = poly.shape[2]
    src = 0
    n = 3
    for plane in range(6):
        if not (codes >> plane) & 1:
            continue
        dst = 1 - src
        nout = 0
        for i in range(n):
            j = i + 1 if i + 1 < n else 0
            di = plane_dist(poly[src, i, 0], poly[src, i, 1], poly[src, i, 2], poly[src, i, 3], plane)
            dj = plane_dist(poly[src, j, 0], poly[src, j, 1], poly[src, j, 2], poly[src, j, 3], plane)
            if nout + 2 > MAX_POLY:
                break                      # only a numerically broken polygon gets here
            if di >= zero:
                for q in range(nc):
                    poly[dst, nout, q] = poly[src, i, q]
                nout += 1
            if (di > zero and dj < zero) or (di < zero and dj > zero):
                # always from the inside vertex: a shared edge clips identically
                if di > zero:
                    vi, vo, din, dout = i, j, di, dj
                else:
                    vi, vo, din, dout = j, i, dj, di
                s = din / (din - dout)
                for q in range(nc):
                    pin = poly[src, vi, q]
                    poly[dst, nout, q] = pin + s * (poly[src, vo, q] - pin)
                nout += 1
        src = dst
        n = nout
        if n < 3:
            break
    return src, n


@njit(cache=True)
def _snap(pv, n, ws, hs, win):
    """Project, viewport and snap the polygon pv's n vertices into win = (fx, fy, z, 1/w);
    False when one is not drawable."""
    zero = np.float32(0.0)
    one = np.float32(1.0)
    half = np.float32(0.5)
    fx, fy, pz, piw = win
    for i in range(n):
        w = pv[i, 3]
        if not (w > zero) or not math.isfinite(w):
            return False
        xn = pv[i, 0] / w
        yn = pv[i, 1] / w
        zn = pv[i, 2] / w
        xw = np.float64((xn + one) * half * np.float32(ws))
        yw = np.float64((one - yn) * half * np.float32(hs))
        if not (math.isfinite(xw) and math.isfinite(yw) and math.isfinite(zn)):
            return False
        xw = min(max(xw, -1.0 - ws), 2.0 * ws + 1.0)  # guard only: exact clipping keeps them in view
        yw = min(max(yw, -1.0 - hs), 2.0 * hs + 1.0)
        fx[i] = np.int64(round_half_up(xw * SUBPIXEL))
        fy[i] = np.int64(round_half_up(yw * SUBPIXEL))
        pz[i] = zn
        piw[i] = one / w
    return True


@njit(cache=True)
def _emit(res, out, i, front, win, pv, ws, hs, fill, grow):
    """Set up the fan triangle (0, i, i + 1) of the snapped polygon as output triangle `out` of
    res (assemble's arrays); False when it is degenerate after snapping or off the target."""
    ea, eb, ec, eth, area, bbox, tz, tiw, tvar = res[:9]
    fx, fy, pz, piw = win
    vv0 = 0
    vv1 = i
    vv2 = i + 1
    ar = (fx[vv1] - fx[vv0]) * (fy[vv2] - fy[vv0]) - (fx[vv2] - fx[vv0]) * (fy[vv1] - fy[vv0])
    # window y points down: a front (CCW in NDC) triangle has ar < 0
    if ar == 0 or (ar < 0) != front:
        return False
    if ar < 0:
        vv1, vv2 = vv2, vv1
        ar = -ar
    vs = (vv0, vv1, vv2)
    pad = np.int64(math.ceil(grow * SUBPIXEL))
    i0 = max((min(fx[vv0], min(fx[vv1], fx[vv2])) - pad - HALF + SUBPIXEL - 1) // SUBPIXEL, 0)
    i1 = min((max(fx[vv0], max(fx[vv1], fx[vv2])) + pad - HALF) // SUBPIXEL, ws - 1)
    j0 = max((min(fy[vv0], min(fy[vv1], fy[vv2])) - pad - HALF + SUBPIXEL - 1) // SUBPIXEL, 0)
    j1 = min((max(fy[vv0], max(fy[vv1], fy[vv2])) + pad - HALF) // SUBPIXEL, hs - 1)
    if i0 > i1 or j0 > j1:
        return False
    for e in range(3):
        va = vs[(e + 1) % 3]
        vb = vs[(e + 2) % 3]
        dx = fx[vb] - fx[va]
        dy = fy[vb] - fy[va]
        ea[out, e] = -dy
        eb[out, e] = dx
        ec[out, e] = dy * fx[va] - dx * fy[va]
        top_left = dy < 0 or (dy == 0 and dx > 0)
        if fill == 0:
            eth[out, e] = 0 if top_left else 1
        elif fill == 1:
            eth[out, e] = 1 if top_left else 0
        else:
            eth[out, e] = 1 if fill == 2 else 0
        if grow > 0.0:              # E / |edge| is the distance in subpixel units
            eth[out, e] = -np.int64(grow * SUBPIXEL * math.sqrt(np.float64(dx * dx + dy * dy)))
        vk = vs[e]
        tz[out, e] = pz[vk]
        tiw[out, e] = piw[vk]
        for q in range(tvar.shape[2]):
            tvar[out, e, q] = pv[vk, 4 + q]
    area[out] = ar
    bbox[out, 0] = i0
    bbox[out, 1] = i1
    bbox[out, 2] = j0
    bbox[out, 3] = j1
    return True


@njit(cache=True)
def assemble(seq, topology, clip, var, ws, hs, cull, fill, grow, provoking):
    """Primitive assembly, exact homogeneous clipping, viewport, 8-bit snapping and setup.

    `grow` (pixels, 0 when correct) is a planted bug: samples up to that far outside an edge
    count as inside. So are `fill` other than 0 (1: the bottom-right rule; 2: no sample on an edge
    is covered, cracks; 3: every one is, double hits) and `provoking` 1 (the first vertex).

    Returns per output triangle (T of them): edge coefficients A, B, C (int64, T×3) with
    E_j(x, y) = A_j·x + B_j·y + C_j in fixed point (edge j is opposite vertex j, E_j > 0
    inside), the inclusion threshold (0: E = 0 counts, 1: it does not), the doubled area,
    the bounding box in samples [i0, i1, j0, j1], z_ndc, 1/w and varyings per vertex, the
    provoking vertex's varyings (flat colour) and the sequence number of the source triangle.
    """
    tri, bound = _primitives(seq, topology, clip)
    total = bound.sum()
    nv = var.shape[1]
    res = (np.empty((total, 3), np.int64), np.empty((total, 3), np.int64), np.empty((total, 3), np.int64),
           np.empty((total, 3), np.int64), np.empty(total, np.int64), np.empty((total, 4), np.int64),
           np.empty((total, 3), np.float32), np.empty((total, 3), np.float32),
           np.empty((total, 3, nv), np.float32), np.empty((total, 4), np.float32), np.empty(total, np.int64))
    poly = np.empty((2, MAX_POLY, 4 + nv), np.float32)
    win = (np.empty(MAX_POLY, np.int64), np.empty(MAX_POLY, np.int64), np.empty(MAX_POLY, np.float32),
           np.empty(MAX_POLY, np.float32))
    out = 0
    for t in range(tri.shape[0]):
        if bound[t] == 0:
            continue
        a, b, c = tri[t, 0], tri[t, 1], tri[t, 2]
        ok, front = _facing(clip, a, b, c)
        if not ok or (cull == 1 and not front) or (cull == 2 and front):
            continue
        for k, v in enumerate((a, b, c)):
            for q in range(4):
                poly[0, k, q] = clip[v, q]
            for q in range(nv):
                poly[0, k, 4 + q] = var[v, q]
        src, n = 0, 3
        if bound[t] > 1:
            src, n = _clip_polygon(poly, outcode(clip, a) | outcode(clip, b) | outcode(clip, c))
            if n < 3 or n > MAX_FAN + 2:
                continue                           # (more than 9 vertices: not convex, drop)
        if not _snap(poly[src], n, ws, hs, win):
            continue
        for i in range(1, n - 1):                  # fan the polygon into triangles (0, i, i+1)
            if _emit(res, out, i, front, win, poly[src], ws, hs, fill, grow):
                for q in range(4):
                    res[9][out, q] = var[a if provoking else c, q]   # provoking vertex: the last one
                res[10][out] = t
                out += 1
    return (res[0][:out], res[1][:out], res[2][:out], res[3][:out], res[4][:out], res[5][:out],
            res[6][:out], res[7][:out], res[8][:out], res[9][:out], res[10][:out])


# ---------------------------------------------------------------- binning

@njit(cache=True)
def bin_triangles(bbox, ntx, nty):
    """Per tile, the triangles touching its rectangle, in submission order (CSR layout)."""
    ntiles = ntx * nty
    start = np.zeros(ntiles + 1, np.int64)
    for t in range(bbox.shape[0]):
        for ty in range(bbox[t, 2] // TILE, bbox[t, 3] // TILE + 1):
            for tx in range(bbox[t, 0] // TILE, bbox[t, 1] // TILE + 1):
                start[ty * ntx + tx + 1] += 1
    for i in range(ntiles):
        start[i + 1] += start[i]
    fill = start[:ntiles].copy()
    idx = np.empty(start[ntiles], np.int64)
    for t in range(bbox.shape[0]):
        for ty in range(bbox[t, 2] // TILE, bbox[t, 3] // TILE + 1):
            for tx in range(bbox[t, 0] // TILE, bbox[t, 1] // TILE + 1):
                tile = ty * ntx + tx
                idx[fill[tile]] = t
                fill[tile] += 1
    return start, idx


# ---------------------------------------------------------------- rasterization

@njit(cache=True, inline="always")
def depth_pass(func, incoming, stored):
    if func == 1:
        return incoming < stored
    if func == 2:
        return incoming == stored
    if func == 3:
        return incoming <= stored
    if func == 4:
        return incoming > stored
    if func == 5:
        return incoming != stored
    if func == 6:
        return incoming >= stored
    if func == 7:
        return True
    return False


@njit(cache=True, inline="always")
def row_span(i0, i1, r0, r1, r2, sx0, sx1, sx2, th0, th1, th2):
    """The columns lo..hi of [i0, i1] where all three edges, E = r + sx·(i − i0), reach their
    thresholds: exact integer bounds, so the row's samples outside the triangle cost nothing."""
    lo = i0
    hi = i1
    for r, sx, th in ((r0, sx0, th0), (r1, sx1, th1), (r2, sx2, th2)):
        if sx > 0:
            lo = max(lo, i0 - ((r - th) // sx))          # i0 + ceil((th − r)/sx)
        elif sx < 0:
            hi = min(hi, i0 + ((r - th) // -sx))         # i0 + floor((r − th)/−sx)
        elif r < th:
            return i0, i0 - 1
    return lo, hi


@njit(cache=True)
def tile_max_depth(depth, tx, ty, ws, hs):
    """The largest stored depth of one tile (its samples inside the target)."""
    m = -np.inf
    for j in range(ty * TILE, min(ty * TILE + TILE, hs)):
        for i in range(tx * TILE, min(tx * TILE + TILE, ws)):
            if depth[j, i] > m:
                m = depth[j, i]
    return m


@njit(cache=True)
def depth_lower_bound(z0, z1, z2, depth_kind, dscale):
    """A stored-depth value that no sample of the triangle goes below: its smallest vertex z
    less a margin far above the float32 error of z0 + l1·(z1 − z0) + l2·(z2 − z0) with
    l_i ≥ 0 (inside the triangle), then clamped and quantised as the samples are (monotone).
    """
    z0 = np.float64(z0)
    z1 = np.float64(z1)
    z2 = np.float64(z2)
    lo = min(z0, min(z1, z2)) - 2.0 ** -18 * (abs(z0) + abs(z1 - z0) + abs(z2 - z0))
    lo = min(max(lo, 0.0), 1.0)
    if depth_kind == 3:
        return lo
    return np.float64(round_half_up(lo * dscale))


# ---------------------------------------------------------------- read-back

@njit(cache=True)
def rgba8_to_float(color, lut, out):
    """out = lut[color] per channel (color holds the stored integers 0..255): one pass over the
    target instead of numpy's float64 round trip. Serial: it is memory-bound, and a parallel
    region on a busy machine can wait a scheduler slice for its second thread."""
    for j in range(color.shape[0]):
        for i in range(color.shape[1]):
            for c in range(4):
                out[j, i, c] = lut[np.int64(color[j, i, c])]
