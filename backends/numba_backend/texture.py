"""Texturing for the numba rasterizer (docs/spec.md, "Texturing"), written from the spec.

Deferred, as a visibility-buffer renderer does it: the rasterizer draws the scene once with a
float colour target (the shaded colour every stage starts from) and once with each triangle's
number as its colour; then every pixel evaluates its triangle's coordinates from the triangle's
own clip-space plane equations in float32, perspective-correct, and so does every pixel of its
2×2 quad (helper pixels, extrapolated like a GPU's), which gives the derivatives as the coarse
quad differences hardware uses. Lookups read real mip chains (box-reduced here, or given),
anisotropic footprints, ripmaps, summed-area tables (float64, as the lecture asks for more
precision) and 3D textures; procedural patterns are evaluated per pixel.

The planted-bug flags (all 0 when correct, `Config`) are runtime arguments of the same kernels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit, prange

from backends.base import Unsupported
from conformance.contract.scene import Draw, Material, Mesh, Scene

F32 = np.float32
WRAP = {"repeat": 0, "clamp": 1, "mirror": 2}
FILT = {"nearest": 0, "linear": 1}
MIPF = {"none": 0, "nearest": 1, "linear": 2}
FOOT = {"mip": 0, "ripmap": 1, "sat": 2}
PATTERN = {"checker": 0, "sine": 1, "rings": 2}
COMBINE = {"replace": 0, "modulate": 1, "decal": 2, "add": 3}
ID_BASE = 4096.0                 # the id pass encodes triangle n as (n mod 4096, n div 4096)/4096


@dataclass(frozen=True)
class Config:
    """Planted texture bugs: affine uv, mip level + offset, nearest level instead of a blend,
    clamp where repeat is asked, anisotropy ignored, colour + bias steps after texturing."""
    affine: int = 0
    level_offset: int = 0
    mip_nearest: int = 0
    repeat_as_clamp: int = 0
    no_anisotropy: int = 0
    bias_steps: int = 0


# ---------------------------------------------------------------- tables (python side)

def _halve(level, axes):
    for axis in axes:
        n = level.shape[axis]
        if n > 1:
            m = n // 2
            a = np.take(level, np.arange(0, 2 * m, 2), axis=axis)
            b = np.take(level, np.arange(1, 2 * m, 2), axis=axis)
            level = (a + b) * 0.5
    return level


def _stored(level, fmt):
    if fmt == "rgba8":
        return (np.floor(level * 255.0 + 0.5) / 255.0).astype(F32)
    return level.astype(F32)


def _as_f32(arr, fmt):
    return (arr.astype(np.float64) / 255.0).astype(F32) if fmt == "rgba8" else arr.astype(F32)


def _levels(texture, sampler):
    """List of float32 levels shaped (d, h, w, 4) (2D: d = 1) and, for ripmaps, the grid shape."""
    base = _as_f32(texture.texels, texture.format)
    if texture.kind == "2d":
        base = base[None]
    if sampler.footprint == "ripmap":
        w, h = texture.size
        na, nb = int(math.log2(w)) + 1, int(math.log2(h)) + 1
        out, col = [], base
        for a in range(na):
            if a:
                col = _stored(_halve(col.astype(np.float64), (2,)), texture.format)
            lvl = col
            for b in range(nb):
                if b:
                    lvl = _stored(_halve(lvl.astype(np.float64), (1,)), texture.format)
                out.append(lvl)
        return out, (na, nb)
    chain = [base]
    if sampler.mip_filter != "none":
        if isinstance(texture.mipmaps, str):          # "auto"
            axes = (0, 1, 2) if texture.kind == "3d" else (1, 2)
            while any(s > 1 for s in chain[-1].shape[:3]):
                chain.append(_stored(_halve(chain[-1].astype(np.float64), axes), texture.format))
        else:
            chain += [_as_f32(lv, texture.format)[None] if texture.kind == "2d" else _as_f32(lv, texture.format)
                      for lv in texture.mipmaps]
    return chain, (len(chain), 1)


def _pack(levels):
    d = max(lv.shape[0] for lv in levels)
    h = max(lv.shape[1] for lv in levels)
    w = max(lv.shape[2] for lv in levels)
    out = np.zeros((len(levels), d, h, w, 4), F32)
    sizes = np.zeros((len(levels), 3), np.int64)
    for i, lv in enumerate(levels):
        out[i, :lv.shape[0], :lv.shape[1], :lv.shape[2]] = lv
        sizes[i] = (lv.shape[2], lv.shape[1], lv.shape[0])
    return out, sizes


def _sat_table(texture, wrap):
    base = (texture.texels.astype(np.float64) / 255.0 if texture.format == "rgba8"
            else texture.texels.astype(np.float64))
    if wrap[0] == "mirror":
        base = np.concatenate([base, base[:, ::-1]], axis=1)
    if wrap[1] == "mirror":
        base = np.concatenate([base, base[::-1]], axis=0)
    t = np.zeros((base.shape[0] + 1, base.shape[1] + 1, 4))
    t[1:, 1:] = np.cumsum(np.cumsum(base, axis=0), axis=1)
    return t


class Stage:
    """One stage's tables and codes, built once per texture and sampler."""

    def __init__(self, texture, sampler, config: Config):
        self.procedural = texture.procedural
        self.dims = 3 if texture.kind == "3d" else 2
        wrap = [WRAP[m] for m in sampler.wrap]
        if config.repeat_as_clamp:
            wrap = [1 if m == 0 else m for m in wrap]
        self.ints = np.array([self.dims, FILT[sampler.min_filter], FILT[sampler.mag_filter],
                              MIPF[sampler.mip_filter], FOOT[sampler.footprint], wrap[0], wrap[1], wrap[2],
                              1 if config.no_anisotropy else int(math.floor(sampler.max_anisotropy)),
                              PATTERN.get(texture.pattern, -1), config.level_offset,
                              config.mip_nearest, 0, 0], np.int64)
        self.freq = np.asarray(texture.frequency, F32)
        self.colors = np.asarray(texture.colors, F32)
        if texture.procedural:
            self.levels, self.sizes = np.zeros((1, 1, 1, 1, 4), F32), np.ones((1, 3), np.int64)
            self.sat = np.zeros((2, 2, 4))
            return
        levels, grid = _levels(texture, sampler)
        self.levels, self.sizes = _pack(levels)
        self.ints[12], self.ints[13] = grid
        self.sat = _sat_table(texture, sampler.wrap) if sampler.footprint == "sat" else np.zeros((2, 2, 4))


# ---------------------------------------------------------------- lookups (numba)

@njit(cache=True, inline="always")
def _wrap(i, n, mode):
    if mode == 0:
        r = i % n
        return r + n if r < 0 else r
    if mode == 1:
        return 0 if i < 0 else (n - 1 if i > n - 1 else i)
    m = i % (2 * n)
    if m < 0:
        m += 2 * n
    return m if m < n else 2 * n - 1 - m


@njit(cache=True)
def _filter(levels, sizes, lvl, u, v, w, filt, ints, out):
    """Nearest or bi/trilinear lookup in level lvl; adds weight-1 colour into out (overwrites)."""
    dims = ints[0]
    nw, nh, nd = sizes[lvl, 0], sizes[lvl, 1], sizes[lvl, 2]
    s = u * nw
    t = v * nh
    r = w * nd
    for c in range(4):
        out[c] = 0.0
    if filt == 0:
        i = _wrap(int(math.floor(s)), nw, ints[5])
        j = _wrap(int(math.floor(t)), nh, ints[6])
        k = _wrap(int(math.floor(r)), nd, ints[7]) if dims == 3 else 0
        for c in range(4):
            out[c] = levels[lvl, k, j, i, c]
        return
    s -= 0.5
    t -= 0.5
    r -= 0.5
    i0 = int(math.floor(s)); j0 = int(math.floor(t)); k0 = int(math.floor(r))
    fs = s - i0; ft = t - j0; fr = r - k0
    nk = 2 if dims == 3 else 1
    for dk in range(nk):
        wk = (fr if dk else 1.0 - fr) if dims == 3 else 1.0
        kk = _wrap(k0 + dk, nd, ints[7]) if dims == 3 else 0
        for dj in range(2):
            wj = ft if dj else 1.0 - ft
            jj = _wrap(j0 + dj, nh, ints[6])
            for di in range(2):
                wi = fs if di else 1.0 - fs
                ii = _wrap(i0 + di, nw, ints[5])
                wt = wi * wj * wk
                for c in range(4):
                    out[c] += wt * levels[lvl, kk, jj, ii, c]


@njit(cache=True)
def _mip(levels, sizes, u, v, w, lam, ints, out, tmp):
    """GL level selection at λ: magnification at λ ≤ 0, else nearest level or two blended."""
    q = sizes.shape[0] - 1
    mipf = ints[3]
    if ints[11] != 0 and mipf == 2:
        mipf = 1
    if lam <= 0.0:
        _filter(levels, sizes, 0, u, v, w, ints[2], ints, out)
        return
    if mipf == 0:
        _filter(levels, sizes, 0, u, v, w, ints[1], ints, out)
        return
    if mipf == 1:
        d = int(math.ceil(lam + 0.5)) - 1 + ints[10]
        d = 0 if d < 0 else (q if d > q else d)
        _filter(levels, sizes, d, u, v, w, ints[1], ints, out)
        return
    lc = min(max(lam, 0.0), float(q))
    d1 = int(math.floor(lc))
    f = lc - d1
    d1 = min(d1 + ints[10], q)
    d2 = min(d1 + 1, q)
    _filter(levels, sizes, d1, u, v, w, ints[1], ints, out)
    _filter(levels, sizes, d2, u, v, w, ints[1], ints, tmp)
    for c in range(4):
        out[c] = (1.0 - f) * out[c] + f * tmp[c]


@njit(cache=True)
def _sat_read(table, x, y, out):
    h = table.shape[0] - 1
    w = table.shape[1] - 1
    x0 = min(max(int(math.floor(x)), 0), w - 1)
    y0 = min(max(int(math.floor(y)), 0), h - 1)
    fx = x - x0
    fy = y - y0
    for c in range(4):
        out[c] = ((1 - fy) * ((1 - fx) * table[y0, x0, c] + fx * table[y0, x0 + 1, c])
                  + fy * ((1 - fx) * table[y0 + 1, x0, c] + fx * table[y0 + 1, x0 + 1, c]))


@njit(cache=True)
def _sat_integral(table, x, y, clamp, out):
    """Signed integral of the wrapped texture over [0, x] × [0, y] (texels)."""
    h = table.shape[0] - 1
    w = table.shape[1] - 1
    a = np.empty(4)
    b = np.empty(4)
    if clamp == 0:
        qx = math.floor(x / w)
        qy = math.floor(y / h)
        rx = x - w * qx
        ry = y - h * qy
        _sat_read(table, rx, ry, out)
        _sat_read(table, w, ry, a)
        for c in range(4):
            out[c] += qx * a[c]
        _sat_read(table, rx, h, a)
        for c in range(4):
            out[c] += qy * a[c]
        _sat_read(table, w, h, a)
        for c in range(4):
            out[c] += qx * qy * a[c]
        return
    cx = min(max(x, 0.0), float(w))
    cy = min(max(y, 0.0), float(h))
    ex = x - cx
    ey = y - cy
    col = 0 if x < 0 else w - 1
    row = 0 if y < 0 else h - 1
    _sat_read(table, cx, cy, out)
    _sat_read(table, col + 1.0, cy, a)
    _sat_read(table, float(col), cy, b)
    for c in range(4):
        out[c] += ex * (a[c] - b[c])
    _sat_read(table, cx, row + 1.0, a)
    _sat_read(table, cx, float(row), b)
    for c in range(4):
        corner = (table[row + 1, col + 1, c] - table[row, col + 1, c] - table[row + 1, col, c]
                  + table[row, col, c])
        out[c] += ey * (a[c] - b[c]) + ex * ey * corner


@njit(cache=True)
def _lookup(levels, sizes, sat, freq, colors, ints, u, v, w, dudx, dvdx, dwdx, dudy, dvdy, dwdy, out, tmp, acc):
    dims = ints[0]
    if ints[9] >= 0:                                # procedural
        fu = freq[0] * u; fv = freq[1] * v; fw = freq[2] * w if dims == 3 else 0.0
        if ints[9] == 0:
            t = (math.floor(fu) + math.floor(fv) + math.floor(fw)) % 2.0
        elif ints[9] == 1:
            t = 0.5 + 0.5 * math.sin(2.0 * math.pi * (fu + fv + fw))
        else:
            t = 0.5 + 0.5 * math.sin(2.0 * math.pi * math.sqrt(fu * fu + fv * fv))
        for c in range(4):
            out[c] = colors[0, c] * (1.0 - t) + colors[1, c] * t
        return
    W0, H0, D0 = sizes[0, 0], sizes[0, 1], sizes[0, 2]
    sx = dudx * W0; tx = dvdx * H0; rx = dwdx * D0 if dims == 3 else 0.0
    sy = dudy * W0; ty = dvdy * H0; ry = dwdy * D0 if dims == 3 else 0.0
    foot = ints[4]
    if foot == 2:                                   # summed-area table
        hu = max(0.5 * (abs(sx) + abs(sy)), 0.5)
        hv = max(0.5 * (abs(tx) + abs(ty)), 0.5)
        s = u * W0
        t = v * H0
        clamp = 1 if ints[5] == 1 else 0
        a = np.empty(4)
        _sat_integral(sat, s + hu, t + hv, clamp, out)
        _sat_integral(sat, s - hu, t + hv, clamp, a)
        for c in range(4):
            out[c] -= a[c]
        _sat_integral(sat, s + hu, t - hv, clamp, a)
        for c in range(4):
            out[c] -= a[c]
        _sat_integral(sat, s - hu, t - hv, clamp, a)
        for c in range(4):
            out[c] = (out[c] + a[c]) / (4.0 * hu * hv)
        return
    if foot == 1:                                   # ripmap
        na, nb = ints[12], ints[13]
        la = math.log2(max(max(abs(sx), abs(sy)), 1e-30))
        lb = math.log2(max(max(abs(tx), abs(ty)), 1e-30))
        filt = ints[1] if max(la, lb) > 0.0 else ints[2]
        mipf = ints[3]
        if mipf == 0:
            _filter(levels, sizes, 0, u, v, w, filt, ints, out)
            return
        if mipf == 1 or ints[11] != 0:
            a_ = min(max(int(math.ceil(la + 0.5)) - 1, 0), na - 1)
            b_ = min(max(int(math.ceil(lb + 0.5)) - 1, 0), nb - 1)
            _filter(levels, sizes, a_ * nb + b_, u, v, w, filt, ints, out)
            return
        ca = min(max(la, 0.0), na - 1.0)
        cb = min(max(lb, 0.0), nb - 1.0)
        a1 = int(math.floor(ca)); b1 = int(math.floor(cb))
        fa = ca - a1; fb = cb - b1
        a2 = min(a1 + 1, na - 1); b2 = min(b1 + 1, nb - 1)
        for c in range(4):
            acc[c] = 0.0
        for ia in range(2):
            for ib in range(2):
                wt = (fa if ia else 1.0 - fa) * (fb if ib else 1.0 - fb)
                _filter(levels, sizes, (a2 if ia else a1) * nb + (b2 if ib else b1), u, v, w, filt, ints, tmp)
                for c in range(4):
                    acc[c] += wt * tmp[c]
        for c in range(4):
            out[c] = acc[c]
        return
    lx = math.sqrt(sx * sx + tx * tx + rx * rx)
    ly = math.sqrt(sy * sy + ty * ty + ry * ry)
    cap = ints[8]
    if cap <= 1:
        _mip(levels, sizes, u, v, w, math.log2(max(max(lx, ly), 1e-30)), ints, out, tmp)
        return
    pmax = max(lx, ly)
    pmin = min(lx, ly)
    n = int(math.ceil(pmax / max(pmin, 1e-30) - 1e-6))
    n = 1 if n < 1 else (cap if n > cap else n)
    lam = math.log2(max(max(pmin, pmax / cap), 1e-30))
    if lx >= ly:
        mu, mv, mw = dudx, dvdx, dwdx
    else:
        mu, mv, mw = dudy, dvdy, dwdy
    for c in range(4):
        acc[c] = 0.0
    for i in range(n):
        k = (i + 0.5) / n - 0.5
        _mip(levels, sizes, u + k * mu, v + k * mv, w + k * mw, lam, ints, out, tmp)
        for c in range(4):
            acc[c] += out[c]
    for c in range(4):
        out[c] = acc[c] / n


@njit(cache=True, inline="always")
def _coords(tri, cv, x, y, ww, hh, affine, n, out):
    """Coordinates at window (x, y) from the triangle's rows M⁻¹ (perspective-correct), or
    screen-linear weights (planted affine bug: the weights times each vertex's w)."""
    xn = 2.0 * x / ww - 1.0
    yn = 1.0 - 2.0 * y / hh
    b0 = xn * tri[0, 0] + yn * tri[1, 0] + tri[2, 0]
    b1 = xn * tri[0, 1] + yn * tri[1, 1] + tri[2, 1]
    b2 = xn * tri[0, 2] + yn * tri[1, 2] + tri[2, 2]
    if affine != 0:
        b0 = b0 * tri[3, 0]
        b1 = b1 * tri[3, 1]
        b2 = b2 * tri[3, 2]
    s = b0 + b1 + b2
    for k in range(n):
        out[k] = (b0 * cv[0, k] + b1 * cv[1, k] + b2 * cv[2, k]) / s


@njit(cache=True, parallel=True)
def apply_stage(ids, tri_of, tris, cverts, colour, levels, sizes, sat, freq, colors, ints, combine, affine):
    """One texture stage over every pixel whose triangle is textured by it (tri_of[id] ≥ 0)."""
    hh, ww = ids.shape
    n = ints[0]
    for y in prange(hh):
        c0 = np.empty(3); c1 = np.empty(3); c2 = np.empty(3)
        out = np.empty(4); tmp = np.empty(4); acc = np.empty(4)
        for x in range(ww):
            t = tri_of[ids[y, x]]
            if t < 0:
                continue
            for k in range(3):
                c0[k] = 0.0; c1[k] = 0.0; c2[k] = 0.0
            qx = (x // 2) * 2 + 0.5
            qy = (y // 2) * 2 + 0.5
            _coords(tris[t], cverts[t], x + 0.5, y + 0.5, ww, hh, affine, n, c0)
            _coords(tris[t], cverts[t], qx, qy, ww, hh, affine, n, c1)
            # coarse derivatives: the quad's top-left pixel against its right and lower neighbours
            _coords(tris[t], cverts[t], qx + 1.0, qy, ww, hh, affine, n, c2)
            dux, dvx, dwx = c2[0] - c1[0], c2[1] - c1[1], c2[2] - c1[2]
            _coords(tris[t], cverts[t], qx, qy + 1.0, ww, hh, affine, n, c2)
            duy, dvy, dwy = c2[0] - c1[0], c2[1] - c1[1], c2[2] - c1[2]
            _lookup(levels, sizes, sat, freq, colors, ints, c0[0], c0[1], c0[2],
                    dux, dvx, dwx, duy, dvy, dwy, out, tmp, acc)
            col = colour[y, x]
            if combine == 0:
                for c in range(4):
                    col[c] = out[c]
            elif combine == 1:
                for c in range(4):
                    col[c] = col[c] * out[c]
            elif combine == 2:
                a = out[3]
                for c in range(3):
                    col[c] = col[c] * (1.0 - a) + out[c] * a
            else:
                for c in range(3):
                    col[c] = col[c] + out[c]
                col[3] = col[3] * out[3]
            for c in range(4):
                col[c] = min(max(col[c], 0.0), 1.0)


# ---------------------------------------------------------------- the deferred pass (python side)

def _id_colour(n):
    return ((n % 4096) / ID_BASE, (n // 4096) / ID_BASE, 0.0, 1.0)


def _assembled(mesh):
    """(T, 3) vertex indices of the mesh's triangles, strips keeping the first one's winding."""
    s = np.asarray(mesh.sequence(), dtype=np.int64)
    n = s.shape[0]
    if n < 3:
        return np.zeros((0, 3), np.int64)
    if mesh.topology == "triangles":
        return s[: n - n % 3].reshape(-1, 3)
    i = np.arange(n - 2)
    if mesh.topology == "strip":
        odd = i % 2 == 1
        return np.stack([np.where(odd, s[i + 1], s[i]), np.where(odd, s[i], s[i + 1]), s[i + 2]], axis=1)
    return np.stack([np.full_like(i, s[0]), s[i + 1], s[i + 2]], axis=1)


def _vertex_coords(scene, pas, draw, stage):
    mesh = draw.mesh
    if stage.coords == "uv":
        src = np.asarray(mesh.uvs, F32)
    elif stage.coords == "uvw":
        src = np.asarray(mesh.uvw, F32)
    else:
        src = np.asarray(mesh.positions, F32)[:, :3]
        if stage.coords == "eye":
            m = _world(scene, draw) @ np.asarray(pas.view, F32)
            h = np.concatenate([src, np.ones((src.shape[0], 1), F32)], axis=1) @ m
            src = h[:, :3] / h[:, 3:4]
    pad = np.zeros((src.shape[0], 4), F32)
    pad[:, :src.shape[1]] = src
    pad[:, 3] = 1.0
    out = np.zeros((src.shape[0], 3), F32)
    moved = pad @ np.asarray(stage.transform, F32)
    n = 3 if scene.texture(stage.sampler.texture).kind == "3d" else 2
    out[:, :n] = moved[:, :n]
    return out


def _world(scene, draw):
    m = np.asarray(draw.model, F32)
    for node in scene.node_matrices(draw):
        m = m @ np.asarray(node, F32)
    return m


def _triangle_rows(clip):
    """(4, 3): the inverse of the rows (X, Y, W) of a triangle's clip vertices, then the w's."""
    m = clip[:, [0, 1, 3]].astype(np.float64)
    try:
        inv = np.linalg.inv(m)
    except np.linalg.LinAlgError:
        inv = np.linalg.pinv(m)
    if not np.isfinite(inv).all():
        inv = np.linalg.pinv(m)
    return np.concatenate([inv, clip[None, :, 3]], axis=0)


def render_textured(backend, scene, config: Config, draw_plain):
    """Frame of a textured scene: two untextured renders through `draw_plain`, then the stages."""
    target = scene.target
    if target.supersample != 1:
        raise Unsupported("target.supersample: the numba backend textures single-sample targets only")
    if any(t.kind == "cube" for t in scene.textures):
        raise Unsupported("textures: cube textures are not sampled by the numba backend")
    f32 = replace(target, color_format="rgba32f")
    bare = tuple(replace(p, draws=tuple(replace(d, stages=()) for d in p.draws)) for p in scene.passes)
    shaded = draw_plain(Scene(target=f32, passes=bare, nodes=scene.nodes))
    number, passes, owners = 1, [], [None]
    for p in scene.passes:
        draws = []
        for d in p.draws:
            tri = _assembled(d.mesh)
            cols = np.repeat(np.array([_id_colour(number + t) for t in range(tri.shape[0])]).reshape(-1, 4), 3, axis=0)
            for t in range(tri.shape[0]):
                owners.append((p, d, tri[t]))
            number += tri.shape[0]
            mesh = (Mesh(positions=np.asarray(d.mesh.positions)[tri.ravel()], colors=cols)
                    if tri.shape[0] else Mesh(positions=np.zeros((0, 3))))
            draws.append(Draw(mesh=mesh, model=d.model, node=d.node, material=Material(), state=d.state))
        passes.append(replace(p, draws=tuple(draws), lights=()))
    idf = draw_plain(Scene(target=replace(f32, clear_color=(0.0, 0.0, 0.0, 0.0)), passes=tuple(passes),
                           nodes=scene.nodes)).color
    ids = np.where(idf[..., 3] > 0.5, np.rint(idf[..., 0] * ID_BASE) + ID_BASE * np.rint(idf[..., 1] * ID_BASE), 0)
    ids = np.ascontiguousarray(ids.astype(np.int64))
    colour = np.ascontiguousarray(shaded.color.astype(F32))
    present = np.unique(ids)
    stages = {}
    for depth in range(max((len(d.stages) for p in scene.passes for d in p.draws), default=0)):
        groups = {}
        for n in present:
            if n == 0:
                continue
            p, d, tri = owners[n]
            if len(d.stages) > depth:
                groups.setdefault(id(d.stages[depth]), []).append(n)
        for key, numbers in groups.items():
            p, d, _ = owners[numbers[0]]
            stage = d.stages[depth]
            if key not in stages:
                stages[key] = Stage(scene.texture(stage.sampler.texture), stage.sampler, config)
            st = stages[key]
            tri_of = np.full(len(owners), -1, np.int64)
            rows = np.zeros((len(numbers), 4, 3))
            cverts = np.zeros((len(numbers), 3, 3))
            for i, n in enumerate(numbers):
                pn, dn, tri = owners[n]
                clip = backend.clip_positions(scene, pn, dn)[tri]
                rows[i] = _triangle_rows(clip)
                cverts[i] = _vertex_coords(scene, pn, dn, dn.stages[depth])[tri]
                tri_of[n] = i
            apply_stage(ids, tri_of, rows, cverts, colour, st.levels, st.sizes, st.sat, st.freq,
                        st.colors, st.ints, COMBINE[stage.combine], config.affine)
    if target.color_format == "rgba8":
        colour = np.floor(colour.astype(np.float64) * 255.0 + 0.5 + config.bias_steps)
        colour = (np.clip(colour, 0, 255) / 255.0).astype(F32)
    elif config.bias_steps:
        colour = np.clip(colour + config.bias_steps / 255.0, 0, 1).astype(F32)
    shaded.color = np.ascontiguousarray(colour)
    return shaded
