"""The numba backend's one texture sampler (docs/spec.md, "Texturing"), written from the spec.

Every texture use samples through `sample`: texture stages, environment maps (a cube map is a
texture kind it samples: face selection of OpenGL 4.6 §8.13, then the face's own chain), bump
height textures and the lecture's program — with every filter, mip level, anisotropic
footprint, ripmap, summed-area table (float64, as the lecture asks for more precision), 3D
texture and procedural pattern.

All of a scene's textures live in one `Bank` (flat arrays, so textures of any size share them):
  ints[s]    one row per sampler use (the S_* columns below)
  flts[s]    its procedural frequency (3) and two colours (8)
  levels[l]  [offset into texels, w, h, d]; a sampler's levels are first .. first + n − 1
             (a cube's face f: first + f·n + level)
  texels     (N, 4) float32 texel values (rgba8 read as k/255)
  sat        (M, 4) float64 summed-area tables, (h + 1)·(w + 1) rows each
Planted texture bugs (bugs.py) are baked into a sampler's row when it is built.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from . import bugs

F32 = np.float32
KIND = {"2d": 0, "3d": 1, "cube": 2}
WRAP = {"repeat": 0, "clamp": 1, "mirror": 2}
FILT = {"nearest": 0, "linear": 1}
MIPF = {"none": 0, "nearest": 1, "linear": 2}
FOOT = {"mip": 0, "ripmap": 1, "sat": 2}
PATTERN = {"checker": 0, "sine": 1, "rings": 2}
(S_KIND, S_MIN, S_MAG, S_MIP, S_FOOT, S_WRAP, S_ANISO, S_PATTERN, S_LEVEL_OFFSET, S_MIP_NEAREST,
 S_FIRST, S_NLEV, S_NA, S_NB, S_SAT, S_SWAP) = (0, 1, 2, 3, 4, 5, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17)
NINT, NFLT = 18, 11
WORK_SHAPE = (6, 6)          # scratch rows of `sample` (float64)

Bank = namedtuple("Bank", "ints flts levels texels sat")
# the fixed samplers of the advanced family: level-0 bilinear clamped (environment maps, bump
# heights), and the lecture's program: trilinear over the box-filtered chain, clamped
BILINEAR = ("linear", "linear", "none", ("clamp",) * 3, 1.0, "mip")
TRILINEAR = ("linear", "linear", "linear", ("clamp",) * 3, 1.0, "mip")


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


def _ripmaps(base, texture):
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


def _levels(texture, mip, footprint, auto):
    """Levels shaped (d, h, w, 4) (2d: d = 1; cube: the 6 faces) and the ripmap grid."""
    base = _as_f32(texture.texels, texture.format)
    if texture.kind == "2d":
        base = base[None]
    if footprint == "ripmap":
        return _ripmaps(base, texture)
    chain = [base]
    if mip != "none":
        if auto or isinstance(texture.mipmaps, str):          # "auto" (or the program's chain)
            axes = (0, 1, 2) if texture.kind == "3d" else (1, 2)
            while any(chain[-1].shape[a] > 1 for a in axes):
                chain.append(_stored(_halve(chain[-1].astype(np.float64), axes), texture.format))
        else:
            chain += [_as_f32(lv, texture.format)[None] if texture.kind == "2d" else _as_f32(lv, texture.format)
                      for lv in texture.mipmaps]
    return chain, (len(chain), 1)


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


class Textures:
    """Collects a scene's sampler uses into one Bank (each texture × settings built once)."""

    def __init__(self, scene, plant: int):
        self._scene, self._plant = scene, plant
        self._index, self._ints, self._flts = {}, [], []
        self._levels, self._texels, self._sat = [], [], []
        self._ntexels = self._nsat = 0

    def stage(self, sampler) -> int:
        """The sampler row of a texture stage's contract Sampler."""
        return self.use(sampler.texture, (sampler.min_filter, sampler.mag_filter, sampler.mip_filter,
                                          tuple(sampler.wrap), float(sampler.max_anisotropy), sampler.footprint))

    def use(self, name, settings, auto=False) -> int:
        key = (name, settings, auto)
        if key not in self._index:
            self._index[key] = len(self._ints)
            self._add(self._scene.texture(name), settings, auto)
        return self._index[key]

    def _add(self, texture, settings, auto):
        min_f, mag_f, mip_f, wrap, aniso, foot = settings
        def has(name):
            return self._plant & bugs.BIT[name]
        codes = [WRAP[m] for m in wrap]
        if has("clamp-for-repeat"):
            codes = [1 if m == 0 else m for m in codes]
        row = np.zeros(NINT, np.int64)
        row[[S_KIND, S_MIN, S_MAG, S_MIP, S_FOOT]] = (KIND[texture.kind], FILT[min_f], FILT[mag_f], MIPF[mip_f],
                                                     FOOT[foot])
        row[S_WRAP:S_WRAP + 3] = codes
        row[S_ANISO] = 1 if has("anisotropy-ignored") else int(math.floor(aniso))
        row[S_PATTERN] = PATTERN.get(texture.pattern, -1)
        row[S_LEVEL_OFFSET] = 1 if has("mip-level-off-by-one") else 0
        row[S_MIP_NEAREST] = 1 if has("nearest-between-levels") else 0
        row[S_SWAP] = 1 if has("cube-faces-swapped") else 0
        flt = np.zeros(NFLT, F32)
        flt[:3] = texture.frequency
        flt[3:] = np.asarray(texture.colors, F32).reshape(8)
        row[S_FIRST], row[S_NLEV], row[S_NA], row[S_NB] = len(self._levels), 1, 1, 1
        if not texture.procedural:
            levels, grid = _levels(texture, mip_f, foot, auto)
            row[S_NLEV] = len(levels)
            row[S_NA], row[S_NB] = grid
            self._pack(levels, texture.kind == "cube")
            if foot == "sat":
                row[S_SAT] = self._add_sat(_sat_table(texture, wrap))
        self._ints.append(row)
        self._flts.append(flt)

    def _pack(self, levels, cube):
        faces = [lv[f:f + 1] for f in range(6) for lv in levels] if cube else levels
        for lv in faces:
            d, h, w = lv.shape[:3]
            self._levels.append((self._ntexels, w, h, d))
            self._texels.append(lv.reshape(-1, 4))
            self._ntexels += d * h * w

    def _add_sat(self, table):
        off = self._nsat
        self._sat.append(np.concatenate([np.array([table.shape[:2] + (0, 0)], np.float64),
                                         table.reshape(-1, 4)]))
        self._nsat += 1 + table.shape[0] * table.shape[1]
        return off

    def bank(self) -> Bank:
        def cat(parts, width, dtype):
            return np.ascontiguousarray(np.concatenate(parts) if parts else np.zeros((1, width), dtype), dtype)
        return Bank(cat([r[None] for r in self._ints], NINT, np.int64), cat([f[None] for f in self._flts], NFLT, F32),
                    cat([np.array([lv], np.int64) for lv in self._levels], 4, np.int64),
                    cat(self._texels, 4, F32), cat(self._sat, 4, np.float64))


# ---------------------------------------------------------------- texel filtering (numba)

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


@njit(cache=True, _nrt=False)
def _filter(bank, row, lvl, u, v, w, filt, out):
    """Nearest or bi/trilinear lookup in level lvl into out[0:4]."""
    off = bank.levels[lvl, 0]
    nw = bank.levels[lvl, 1]
    nh = bank.levels[lvl, 2]
    nd = bank.levels[lvl, 3]
    dims3 = row[S_KIND] == 1
    tex = bank.texels
    s = u * nw
    t = v * nh
    r = w * nd
    for c in range(4):
        out[c] = 0.0
    if filt == 0:
        i = _wrap(int(math.floor(s)), nw, row[S_WRAP])
        j = _wrap(int(math.floor(t)), nh, row[S_WRAP + 1])
        k = _wrap(int(math.floor(r)), nd, row[S_WRAP + 2]) if dims3 else 0
        for c in range(4):
            out[c] = tex[off + (k * nh + j) * nw + i, c]
        return
    s -= 0.5
    t -= 0.5
    r -= 0.5
    i0 = int(math.floor(s))
    j0 = int(math.floor(t))
    k0 = int(math.floor(r))
    fs = s - i0
    ft = t - j0
    fr = r - k0
    for dk in range(2 if dims3 else 1):
        wk = (fr if dk else 1.0 - fr) if dims3 else 1.0
        kk = _wrap(k0 + dk, nd, row[S_WRAP + 2]) if dims3 else 0
        for dj in range(2):
            wj = ft if dj else 1.0 - ft
            jj = _wrap(j0 + dj, nh, row[S_WRAP + 1])
            for di in range(2):
                wt = (fs if di else 1.0 - fs) * wj * wk
                ii = _wrap(i0 + di, nw, row[S_WRAP])
                for c in range(4):
                    out[c] += wt * tex[off + (kk * nh + jj) * nw + ii, c]


@njit(cache=True, _nrt=False)
def _mip(bank, row, first, u, v, w, lam, out, tmp):
    """GL level selection at λ: magnification at λ ≤ 0, else nearest level or two blended."""
    q = row[S_NLEV] - 1
    mipf = row[S_MIP]
    if row[S_MIP_NEAREST] != 0 and mipf == 2:
        mipf = 1
    if lam <= 0.0:
        _filter(bank, row, first, u, v, w, row[S_MAG], out)
        return
    if mipf == 0:
        _filter(bank, row, first, u, v, w, row[S_MIN], out)
        return
    if mipf == 1:
        d = int(math.ceil(lam + 0.5)) - 1 + row[S_LEVEL_OFFSET]
        d = 0 if d < 0 else (q if d > q else d)
        _filter(bank, row, first + d, u, v, w, row[S_MIN], out)
        return
    lc = min(max(lam, 0.0), float(q))
    d1 = int(math.floor(lc))
    f = lc - d1
    d1 = min(d1 + row[S_LEVEL_OFFSET], q)
    d2 = min(d1 + 1, q)
    _filter(bank, row, first + d1, u, v, w, row[S_MIN], out)
    _filter(bank, row, first + d2, u, v, w, row[S_MIN], tmp)
    for c in range(4):
        out[c] = (1.0 - f) * out[c] + f * tmp[c]


# ---------------------------------------------------------------- summed-area tables

@njit(cache=True, _nrt=False)
def _sat_read(sat, base, w, x, y, out):
    h = int(sat[base, 0]) - 1
    x0 = min(max(int(math.floor(x)), 0), w - 1)
    y0 = min(max(int(math.floor(y)), 0), h - 1)
    fx = x - x0
    fy = y - y0
    r0 = base + 1 + y0 * (w + 1)
    r1 = r0 + w + 1
    for c in range(4):
        out[c] = ((1 - fy) * ((1 - fx) * sat[r0 + x0, c] + fx * sat[r0 + x0 + 1, c])
                  + fy * ((1 - fx) * sat[r1 + x0, c] + fx * sat[r1 + x0 + 1, c]))


@njit(cache=True, _nrt=False)
def _sat_periodic(sat, base, x, y, out, a):
    h = int(sat[base, 0]) - 1
    w = int(sat[base, 1]) - 1
    qx = math.floor(x / w)
    qy = math.floor(y / h)
    rx = x - w * qx
    ry = y - h * qy
    _sat_read(sat, base, w, rx, ry, out)
    _sat_read(sat, base, w, w, ry, a)
    for c in range(4):
        out[c] += qx * a[c]
    _sat_read(sat, base, w, rx, h, a)
    for c in range(4):
        out[c] += qy * a[c]
    _sat_read(sat, base, w, w, h, a)
    for c in range(4):
        out[c] += qx * qy * a[c]


@njit(cache=True, _nrt=False)
def _sat_clamped(sat, base, x, y, out, a, b):
    h = int(sat[base, 0]) - 1
    w = int(sat[base, 1]) - 1
    cx = min(max(x, 0.0), float(w))
    cy = min(max(y, 0.0), float(h))
    ex = x - cx
    ey = y - cy
    col = 0 if x < 0 else w - 1
    row = 0 if y < 0 else h - 1
    _sat_read(sat, base, w, cx, cy, out)
    _sat_read(sat, base, w, col + 1.0, cy, a)
    _sat_read(sat, base, w, float(col), cy, b)
    for c in range(4):
        out[c] += ex * (a[c] - b[c])
    _sat_read(sat, base, w, cx, row + 1.0, a)
    _sat_read(sat, base, w, cx, float(row), b)
    r0 = base + 1 + row * (w + 1)
    r1 = r0 + w + 1
    for c in range(4):
        corner = sat[r1 + col + 1, c] - sat[r0 + col + 1, c] - sat[r1 + col, c] + sat[r0 + col, c]
        out[c] += ey * (a[c] - b[c]) + ex * ey * corner


@njit(cache=True, _nrt=False)
def _sat_integral(sat, base, x, y, clamp, out, work):
    """Signed integral of the wrapped texture over [0, x] × [0, y] (texels)."""
    if clamp == 0:
        _sat_periodic(sat, base, x, y, out, work[3])
    else:
        _sat_clamped(sat, base, x, y, out, work[3], work[4])


@njit(cache=True, _nrt=False)
def _sat_lookup(bank, row, u, v, sx, sy, tx, ty, out, work):
    base = row[S_SAT]
    hu = max(0.5 * (abs(sx) + abs(sy)), 0.5)
    hv = max(0.5 * (abs(tx) + abs(ty)), 0.5)
    s = u * bank.levels[row[S_FIRST], 1]
    t = v * bank.levels[row[S_FIRST], 2]
    clamp = 1 if row[S_WRAP] == 1 else 0
    a = work[2]
    _sat_integral(bank.sat, base, s + hu, t + hv, clamp, out, work)
    _sat_integral(bank.sat, base, s - hu, t + hv, clamp, a, work)
    for c in range(4):
        out[c] -= a[c]
    _sat_integral(bank.sat, base, s + hu, t - hv, clamp, a, work)
    for c in range(4):
        out[c] -= a[c]
    _sat_integral(bank.sat, base, s - hu, t - hv, clamp, a, work)
    for c in range(4):
        out[c] = (out[c] + a[c]) / (4.0 * hu * hv)


# ---------------------------------------------------------------- footprints

@njit(cache=True, _nrt=False)
def _rip_lookup(bank, row, u, v, sx, sy, tx, ty, out, work):
    na = row[S_NA]
    nb = row[S_NB]
    first = row[S_FIRST]
    la = math.log2(max(max(abs(sx), abs(sy)), 1e-30))
    lb = math.log2(max(max(abs(tx), abs(ty)), 1e-30))
    filt = row[S_MIN] if max(la, lb) > 0.0 else row[S_MAG]
    if row[S_MIP] == 0:
        _filter(bank, row, first, u, v, 0.0, filt, out)
        return
    if row[S_MIP] == 1 or row[S_MIP_NEAREST] != 0:
        a_ = min(max(int(math.ceil(la + 0.5)) - 1, 0), na - 1)
        b_ = min(max(int(math.ceil(lb + 0.5)) - 1, 0), nb - 1)
        _filter(bank, row, first + a_ * nb + b_, u, v, 0.0, filt, out)
        return
    ca = min(max(la, 0.0), na - 1.0)
    cb = min(max(lb, 0.0), nb - 1.0)
    a1 = int(math.floor(ca))
    b1 = int(math.floor(cb))
    fa = ca - a1
    fb = cb - b1
    a2 = min(a1 + 1, na - 1)
    b2 = min(b1 + 1, nb - 1)
    acc = work[1]
    for c in range(4):
        acc[c] = 0.0
    for ia in range(2):
        for ib in range(2):
            wt = (fa if ia else 1.0 - fa) * (fb if ib else 1.0 - fb)
            _filter(bank, row, first + (a2 if ia else a1) * nb + (b2 if ib else b1), u, v, 0.0, filt, work[0])
            for c in range(4):
                acc[c] += wt * work[0][c]
    for c in range(4):
        out[c] = acc[c]


@njit(cache=True, _nrt=False)
def _mip_lookup(bank, row, first, u, v, w, jac, out, work):
    """Isotropic at λ = log2 of the longer Jacobian column, or the lecture's anisotropic method."""
    lv = bank.levels[first]
    dims3 = row[S_KIND] == 1
    sx = jac[0] * lv[1]
    tx = jac[1] * lv[2]
    rx = jac[2] * lv[3] if dims3 else 0.0
    sy = jac[3] * lv[1]
    ty = jac[4] * lv[2]
    ry = jac[5] * lv[3] if dims3 else 0.0
    lx = math.sqrt(sx * sx + tx * tx + rx * rx)
    ly = math.sqrt(sy * sy + ty * ty + ry * ry)
    cap = row[S_ANISO]
    if cap <= 1:
        _mip(bank, row, first, u, v, w, math.log2(max(max(lx, ly), 1e-30)), out, work[0])
        return
    pmax = max(lx, ly)
    pmin = min(lx, ly)
    n = int(math.ceil(pmax / max(pmin, 1e-30) - 1e-6))
    n = 1 if n < 1 else (cap if n > cap else n)
    lam = math.log2(max(max(pmin, pmax / cap), 1e-30))
    k0 = 0 if lx >= ly else 3
    acc = work[1]
    for c in range(4):
        acc[c] = 0.0
    for i in range(n):
        k = (i + 0.5) / n - 0.5
        _mip(bank, row, first, u + k * jac[k0], v + k * jac[k0 + 1], w + k * jac[k0 + 2], lam, out, work[0])
        for c in range(4):
            acc[c] += out[c]
    for c in range(4):
        out[c] = acc[c] / n


@njit(cache=True, _nrt=False)
def _footprint(bank, row, first, u, v, w, jac, out, work):
    if row[S_MIP] == 0 and row[S_MIN] == row[S_MAG] and row[S_FOOT] == 0 and row[S_ANISO] <= 1:
        _filter(bank, row, first, u, v, w, row[S_MAG], out)     # λ cannot change the look-up
        return
    if row[S_FOOT] == 0:
        _mip_lookup(bank, row, first, u, v, w, jac, out, work)
        return
    lv = bank.levels[first]
    sx = jac[0] * lv[1]
    tx = jac[1] * lv[2]
    sy = jac[3] * lv[1]
    ty = jac[4] * lv[2]
    if row[S_FOOT] == 1:
        _rip_lookup(bank, row, u, v, sx, sy, tx, ty, out, work)
    else:
        _sat_lookup(bank, row, u, v, sx, sy, tx, ty, out, work)


# ---------------------------------------------------------------- cube maps, patterns, the entry

@njit(cache=True, inline="always")
def _face_axes(face, x, y, z):
    """(s_c, t_c, m_a) of OpenGL 4.6 Table 8.19 for `face`: linear in the direction."""
    if face == 0:
        return -z, -y, x
    if face == 1:
        return z, -y, -x
    if face == 2:
        return x, z, y
    if face == 3:
        return x, -z, -y
    if face == 4:
        return x, -y, z
    return -x, -y, -z


@njit(cache=True, _nrt=False)
def _cube(bank, row, x, y, z, jac, out, work):
    """A cube texture at direction (x, y, z) (GL eye axes): the major axis's face and its
    (s, t); the footprint's Jacobian taken through the same face's projection."""
    ax = abs(x)
    ay = abs(y)
    az = abs(z)
    if ax >= ay and ax >= az:
        face = 0 if x >= 0 else 1
    elif ay >= az:
        face = 2 if y >= 0 else 3
    else:
        face = 4 if z >= 0 else 5
    sc, tc, ma = _face_axes(face, x, y, z)
    if not ma > 0:
        ma = 1.0
    fj = work[5]
    for k in (0, 3):
        ds, dt, dm = _face_axes(face, jac[k], jac[k + 1], jac[k + 2])
        fj[k] = 0.5 * (ds * ma - sc * dm) / (ma * ma)
        fj[k + 1] = 0.5 * (dt * ma - tc * dm) / (ma * ma)
        fj[k + 2] = 0.0
    if row[S_SWAP] != 0 and face < 2:      # planted: +x and −x exchanged
        face = 1 - face
    first = row[S_FIRST] + face * row[S_NLEV]
    _footprint(bank, row, first, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0), 0.0, fj, out, work)


@njit(cache=True, _nrt=False)
def _pattern(flt, kind, dims3, u, v, w, out):
    fu = flt[0] * u
    fv = flt[1] * v
    fw = flt[2] * w if dims3 else 0.0
    if kind == 0:
        t = (math.floor(fu) + math.floor(fv) + math.floor(fw)) % 2.0
    elif kind == 1:
        t = 0.5 + 0.5 * math.sin(2.0 * math.pi * (fu + fv + fw))
    else:
        t = 0.5 + 0.5 * math.sin(2.0 * math.pi * math.sqrt(fu * fu + fv * fv))
    for c in range(4):
        out[c] = flt[3 + c] * (1.0 - t) + flt[7 + c] * t


@njit(cache=True, _nrt=False)
def sample(bank, s, u, v, w, jac, out, work):
    """Sampler use `s` at coordinates (u, v, w) (a cube: the direction) with the window-space
    Jacobian jac = (∂u/∂x, ∂v/∂x, ∂w/∂x, ∂u/∂y, ∂v/∂y, ∂w/∂y) (zeros: magnification) into
    out[0:4]. work: scratch of WORK_SHAPE."""
    row = bank.ints[s]
    if row[S_PATTERN] >= 0:
        _pattern(bank.flts[s], row[S_PATTERN], row[S_KIND] == 1, u, v, w, out)
    elif row[S_KIND] == 2:
        _cube(bank, row, u, v, w, jac, out, work)
    else:
        _footprint(bank, row, row[S_FIRST], u, v, w, jac, out, work)
