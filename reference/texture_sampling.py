"""Texture lookups (spec "Texturing"): wrap, nearest/linear, mip chains, anisotropy, ripmaps,
summed-area tables, 3D textures and procedural patterns, all in float64.

Every function takes `xp` (numpy for speed, jax.numpy where texture.py differentiates a lookup
with `jax.jvp`) and works on P lookups at once: coordinates (P, n) normalised (texel centres at
(i + ½)/size), the Jacobian (P, n, 2) of the coordinates with respect to window x and y, and a
LOD bias (P,) that the tolerance uses to move the level.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from conformance.contract.texture import Sampler, Texture, mip_sizes

PATTERN_CODES = {"checker": 0, "sine": 1, "rings": 2}


# ---------------------------------------------------------------- prepared textures

def _box_halve(level: np.ndarray, axes) -> np.ndarray:
    """One box reduction step along the given spatial axes (size 1 stays): the mean of each pair;
    an odd size drops its last texel (floor halving, as the chain's sizes do)."""
    for axis in axes:
        n = level.shape[axis]
        if n == 1:
            continue
        m = n // 2
        even = np.take(level, np.arange(0, 2 * m, 2), axis=axis)
        odd = np.take(level, np.arange(1, 2 * m, 2), axis=axis)
        level = 0.5 * (even + odd)
    return level


def _store(level: np.ndarray, fmt: str) -> np.ndarray:
    """A generated level is stored in the texture's own format (rgba8 rounds to 1/255)."""
    return np.floor(level * 255.0 + 0.5) / 255.0 if fmt == "rgba8" else level.astype(np.float32).astype(np.float64)


def mip_chain(texture: Texture) -> list:
    """Levels 0..q as float64 arrays: given levels as they are, `auto` by 2×2(×2) box reduction."""
    levels = texture.given_levels()
    if texture.mipmaps == "auto":
        axes = {"3d": (0, 1, 2), "cube": (1, 2)}.get(texture.kind, (0, 1))
        for _ in mip_sizes(texture.size)[1:]:
            levels.append(_store(_box_halve(levels[-1], axes), texture.format))
    return levels


def ripmap_grid(texture: Texture) -> list:
    """grid[a][b]: the base reduced a times along u and b times along v, stored in the format."""
    base = texture.base()
    w, h = texture.size
    nu, nv = int(math.log2(w)) + 1, int(math.log2(h)) + 1
    grid, column = [], base
    for a in range(nu):
        if a:
            column = _store(_box_halve(column, (1,)), texture.format)
        row, level = [], column
        for b in range(nv):
            if b:
                level = _store(_box_halve(level, (0,)), texture.format)
            row.append(level)
        grid.append(row)
    return grid


def summed_area(base: np.ndarray) -> np.ndarray:
    """(h+1, w+1, 4) float64: entry [j, i] is the sum of texels [0, j) × [0, i)."""
    table = np.zeros((base.shape[0] + 1, base.shape[1] + 1, 4))
    table[1:, 1:] = base.cumsum(axis=0).cumsum(axis=1)
    return table


WRAP_CODES = {"repeat": 0, "clamp": 1, "mirror": 2}
MIP_CODES = {"none": 0, "nearest": 1, "linear": 2}
# Tables are padded to power-of-two extents at least this large, so that textures of one kind and
# similar size share a compiled program (the padding is never read: levels and indices are clamped
# to the real sizes, which travel as data).
SMALLEST_EXTENT = {"2d": 16, "cube": 16, "3d": 8}


def _extent(n: int, kind: str) -> int:
    return max(SMALLEST_EXTENT[kind], 1 << max(int(n) - 1, 0).bit_length())


def _pad(levels, kind=None, count=None):
    """Stack levels of different sizes into one array (L, …extents…, 4) for gathering: the
    largest size per axis, or (with `kind`) its power-of-two extent, and `count` levels."""
    shape = tuple(max(level.shape[k] for level in levels) for k in range(levels[0].ndim))
    if kind is not None:
        shape = tuple(n if (k == len(shape) - 1 or (kind == "cube" and k == 0)) else _extent(n, kind)
                      for k, n in enumerate(shape))
    out = np.zeros((max(len(levels), count or 0),) + shape)
    for i, level in enumerate(levels):
        out[(i,) + tuple(slice(0, s) for s in level.shape)] = level
    return out


@dataclass(frozen=True)
class TextureInfo:
    """What a lookup's structure depends on besides the sampler (static under `jit`)."""
    kind: str
    pattern: str

    @property
    def procedural(self) -> bool:
        return self.pattern != "none"


@dataclass(frozen=True)
class SamplerInfo:
    """The part of a sampler that shapes the compiled lookup (static under `jit`): the footprint
    method, the anisotropic taps compiled (1: isotropic; else the max anisotropy rounded up to a
    power of two), a summed-area table's wrap (its table is built for it), and whether the
    lookup reads its footprint or LOD at all (`matters`: the tolerance's derivative and LOD
    ranges exist). Filters, wraps, the max anisotropy itself and the level count are data
    (`Prepared.state`), so one program serves every setting of them."""
    footprint: str
    taps: int
    sat_wrap: tuple
    matters: bool


def _matters(texture: Texture, sampler: Sampler) -> bool:
    return not texture.procedural and (
        sampler.footprint != "mip" or sampler.mip_filter != "none" or sampler.max_anisotropy > 1.0
        or sampler.min_filter != sampler.mag_filter)


def _generated(texture: Texture, sampler: Sampler) -> bool:
    """Whether lookups may read levels the renderer generated itself (auto mips, ripmaps)."""
    return texture.format == "rgba8" and not texture.procedural and (
        sampler.footprint == "ripmap" or (sampler.mip_filter != "none" and texture.mipmaps == "auto"))


class Prepared:
    """What lookups of one texture need, built once per render: `texture` and `sampler` (static
    descriptions), the sampler's `state` (data: min/mag linear, mip mode, wraps, max anisotropy,
    generated levels, last level) and the tables (`levels`, `sizes`, `sat`, the pattern's
    `frequency` and `colors`), numpy arrays here or, after `bound`, the traced arrays of a
    jitted program."""

    def __init__(self, texture: Texture, sampler: Sampler):
        self.texture = TextureInfo(texture.kind, texture.pattern)
        # a cube face is read clamped to its edges (docs/spec.md, "Texturing": cube textures)
        wrap = ("clamp", "clamp", sampler.wrap[2]) if texture.kind == "cube" else tuple(sampler.wrap)
        aniso = float(sampler.max_anisotropy)
        taps = 1 if aniso <= 1.0 else 1 << (math.floor(aniso) - 1).bit_length()
        self.sampler = SamplerInfo(sampler.footprint, taps,
                                   wrap[:2] if sampler.footprint == "sat" else (), _matters(texture, sampler))
        self.dims = 3 if texture.kind == "3d" else 2       # a cube is looked up on a 2D face
        self.rip_shape = None
        self.names = ("state", "frequency", "colors")
        self.frequency = np.asarray(texture.frequency, dtype=np.float64)
        self.colors = np.asarray(texture.colors, dtype=np.float64)
        levels = 1
        if not texture.procedural:
            levels = self._tables(texture, sampler)
        self.state = np.array([sampler.min_filter == "linear", sampler.mag_filter == "linear",
                               MIP_CODES[sampler.mip_filter]] + [WRAP_CODES[w] for w in wrap]
                              + [aniso, _generated(texture, sampler), levels - 1], dtype=np.float64)

    def _tables(self, texture: Texture, sampler: Sampler) -> int:
        """Build levels, sizes (and the summed-area table); returns the real level count."""
        if sampler.footprint == "ripmap":
            grid = ripmap_grid(texture)
            # the grid padded to P×P reductions of power-of-two extents (P from the padded size),
            # the real na×nb as data: every ripmap of similar size shares one program
            side = max(_extent(n, texture.kind) for n in texture.size).bit_length()
            self.rip_shape = (side, side)
            self.rip = np.array([len(grid), len(grid[0])], dtype=np.float64)
            one = np.zeros((1, 1, 4))
            cells = [grid[a][b] if a < len(grid) and b < len(grid[0]) else one
                     for a in range(side) for b in range(side)]
            self.levels = _pad(cells, texture.kind)
            self.sizes = np.array([lvl.shape[1::-1] for lvl in cells], dtype=np.int64)
            self.names += ("rip",)
            count = len(grid) * len(grid[0])
        else:
            chain = mip_chain(texture) if sampler.mip_filter != "none" else [texture.base()]
            extent = max(_extent(n, texture.kind) for n in texture.size)
            full = extent.bit_length() if sampler.mip_filter != "none" else 1
            self.levels = _pad(chain, texture.kind, full)
            # sizes per level in (w, h[, d]) order, matching coordinate order (u, v[, w]); a
            # cube's levels are (6, h, w, 4), looked up as 2D faces; padded levels are 1 texel
            sizes = [lvl.shape[-2:-4:-1] if texture.kind == "cube" else lvl.shape[-2::-1] for lvl in chain]
            self.sizes = np.array(sizes + [(1,) * len(sizes[0])] * (full - len(chain)), dtype=np.int64)
            count = len(chain)
        self.names += ("levels", "sizes")
        if sampler.footprint == "sat":
            table = summed_area(_periodic(texture.base(), sampler.wrap))
            # padded to power-of-two (+1) extents like the levels; the real extent is data
            self.sat_size = np.array([table.shape[1] - 1, table.shape[0] - 1], dtype=np.float64)
            self.sat = np.zeros((_extent(table.shape[0] - 1, "2d") + 1, _extent(table.shape[1] - 1, "2d") + 1, 4))
            self.sat[:table.shape[0], :table.shape[1]] = table
            self.names += ("sat", "sat_size")
        return count

    # the sampler's data, by name (numpy here, traced after `bound`)
    min_linear = property(lambda self: self.state[0] > 0.5)
    mag_linear = property(lambda self: self.state[1] > 0.5)
    mip = property(lambda self: self.state[2])
    wrap = property(lambda self: [self.state[3 + k] for k in range(3)])
    max_anisotropy = property(lambda self: self.state[6])
    generated = property(lambda self: self.state[7] > 0.5)
    last_level = property(lambda self: self.state[8])

    def key(self) -> tuple:
        """The static part: equal keys (and table shapes) share one compiled program."""
        return (self.texture, self.sampler, self.dims, self.rip_shape, self.names,
                tuple(np.shape(getattr(self, n)) for n in self.names))

    def tables(self) -> dict:
        return {n: getattr(self, n) for n in self.names}

    @classmethod
    def bound(cls, key: tuple, tables: dict) -> "Prepared":
        """A Prepared of `key` over the given (traced) tables, inside a jitted program."""
        out = cls.__new__(cls)
        out.texture, out.sampler, out.dims, out.rip_shape, out.names, _ = key
        for name in out.names:
            setattr(out, name, tables[name])
        return out

    def array(self, xp, name):
        """A table as an `xp` array."""
        return getattr(self, name) if xp is np else xp.asarray(getattr(self, name))


def _periodic(base, wrap):
    """Mirror wrap is repeat of the texture mirrored once along that axis (period 2n)."""
    if wrap[0] == "mirror":
        base = np.concatenate([base, base[:, ::-1]], axis=1)
    if wrap[1] == "mirror":
        base = np.concatenate([base, base[::-1]], axis=0)
    return base


# ---------------------------------------------------------------- texel addressing

def wrap_index(xp, i, n, mode):
    """Texel index i on an axis of n texels under repeat / clamp (to edge) / mirror(ed repeat);
    `mode` a name or its WRAP_CODES code (data: every mode is computed, one is kept)."""
    code = WRAP_CODES[mode] if isinstance(mode, str) else mode
    j = xp.mod(i, 2 * n)
    mirrored = xp.where(j < n, j, 2 * n - 1 - j)
    return xp.where(code == 0, xp.mod(i, n), xp.where(code == 1, xp.clip(i, 0, n - 1), mirrored))


def _fetch(xp, prep, level, idx, face=None):
    """Texels (P, 4) at integer indices idx (list of n arrays, u first) of per-lookup `level`
    (and cube `face`)."""
    levels = prep.array(xp, "levels")
    if face is not None:
        return levels[level, face, idx[1], idx[0]]
    if prep.dims == 3:
        return levels[level, idx[2], idx[1], idx[0]]
    return levels[level, idx[1], idx[0]]


def filter_level(xp, prep, level, coords, linear):
    """Nearest or (bi/tri)linear (`linear`, per lookup (P,) or one bool) lookup in per-lookup
    `level` (P,) at coords (P, n). Both read the 2^n texels around the point: linear weights
    them by the fractions, nearest by one-hot weights on the texel under the point (its index
    ⌊s⌋ is one of the corners ⌊s − ½⌋ + bit), so the filter is data and the gathers are shared."""
    wrap = prep.wrap
    size = prep.sizes[level]                                  # (P, n)
    n = prep.dims
    face = coords[:, 2].astype(np.int64) if prep.texture.kind == "cube" else None
    s = [coords[:, k] * size[:, k] for k in range(n)]
    base = [xp.floor(s[k] - 0.5) for k in range(n)]
    frac = [s[k] - 0.5 - base[k] for k in range(n)]
    under = [xp.floor(s[k]) - base[k] for k in range(n)]     # 0 or 1: the nearest texel's corner bit
    linear = xp.reshape(xp.asarray(linear), (-1,))
    out = 0.0
    for corner in range(1 << n):
        idx, weight = [], 1.0
        for k in range(n):
            bit = (corner >> k) & 1
            idx.append(wrap_index(xp, base[k].astype(np.int64) + bit, size[:, k], wrap[k]))
            weight = weight * xp.where(linear, frac[k] if bit else 1.0 - frac[k], (under[k] == bit) * 1.0)
        out = out + weight[:, None] * _fetch(xp, prep, level, idx, face)
    return out


# ---------------------------------------------------------------- footprints and levels

def _texel_jacobian(prep, jac):
    """The Jacobian in level-0 texels: row k scaled by size k."""
    return jac * prep.sizes[0].astype(np.float64)[None, :, None]


def _log2(xp, x):
    return xp.log2(xp.maximum(x, 1e-300))


def _mip_lookup(xp, prep, coords, lam):
    """GL's level selection and filtering at LOD λ (P,): magnification (the mag filter on level
    0) at λ ≤ 0, else the min filter on level 0 (mip none), the nearest level (⌈λ + ½⌉ − 1) or
    two levels blended. The mip mode is data: each gives two levels and a weight, and one
    blended pair of lookups serves all three (a weight of 0 adds exactly nothing)."""
    q, mode = prep.last_level, prep.mip
    lc = xp.clip(lam, 0.0, q)
    near = xp.clip(xp.ceil(lam + 0.5) - 1.0, 0.0, q)
    minified = lam > 0.0
    d1 = xp.where(minified & (mode == 1), near, xp.where(minified & (mode == 2), xp.floor(lc), 0.0))
    f = xp.where(minified & (mode == 2), lc - xp.floor(lc), 0.0)
    d2 = xp.minimum(d1 + (f > 0.0), q)
    linear = xp.where(minified, prep.min_linear, prep.mag_linear)
    P = lam.shape[0]
    both = filter_level(xp, prep, xp.concatenate([d1, d2]).astype(np.int64), xp.concatenate([coords, coords]),
                        xp.concatenate([linear, linear]))                # the two levels in one call
    return (1.0 - f)[:, None] * both[:P] + f[:, None] * both[P:]


def _axis_lengths(xp, jt):
    return xp.sqrt(xp.sum(jt[:, :, 0] ** 2, axis=1)), xp.sqrt(xp.sum(jt[:, :, 1] ** 2, axis=1))


def lookup(xp, prep, coords, jac, bias):
    """The sampler's colour (P, 4) at coords with footprint Jacobian jac and LOD bias."""
    s = prep.sampler
    if prep.texture.procedural:
        return procedural(xp, prep.texture, coords, prep.array(xp, "frequency"), prep.array(xp, "colors"))
    jt = _texel_jacobian(prep, jac)
    if s.footprint == "sat":
        return _sat_lookup(xp, prep, coords, jt)
    if s.footprint == "ripmap":
        return _ripmap_lookup(xp, prep, coords, jt, bias)
    lx, ly = _axis_lengths(xp, jt)
    if s.taps == 1:
        return _mip_lookup(xp, prep, coords, _log2(xp, xp.maximum(lx, ly)) + bias)
    return _anisotropic(xp, prep, coords, jac, lx, ly, bias)


def _anisotropic(xp, prep, coords, jac, lx, ly, bias):
    """The lecture's method: the level for the footprint's shorter axis (raised only when the
    max anisotropy cannot cover the longer one), N = min(⌈long/short⌉, max) lookups spread evenly
    along the longer axis, averaged."""
    taps_compiled = prep.sampler.taps
    cap = xp.floor(prep.max_anisotropy)
    pmax, pmin = xp.maximum(lx, ly), xp.minimum(lx, ly)
    ratio = pmax / xp.maximum(pmin, 1e-300)
    count = xp.clip(xp.ceil(ratio - 1e-9), 1, cap)
    lam = _log2(xp, xp.maximum(pmin, pmax / cap)) + bias
    major = xp.where((lx >= ly)[:, None], jac[:, :, 0], jac[:, :, 1])       # (P, n) normalised
    P = coords.shape[0]
    if coords.shape[1] > major.shape[1]:          # a cube lookup's face column does not move
        major = xp.concatenate([major, xp.zeros((P, coords.shape[1] - major.shape[1]))], axis=1)
    taps = xp.arange(taps_compiled, dtype=np.float64)[:, None]                 # (taps, 1)
    inside = taps < count[None, :]                                             # (cap, P)
    t = (taps + 0.5) / count[None, :] - 0.5
    c = coords[None] + xp.where(inside, t, 0.0)[:, :, None] * major[None]      # (cap, P, n)
    # every tap of every lookup in one call (one gather per texel corner, not one per tap)
    looked = _mip_lookup(xp, prep, c.reshape(taps_compiled * P, -1),
                         xp.tile(lam, taps_compiled)).reshape(taps_compiled, P, 4)
    looked = xp.where(inside[:, :, None], looked, 0.0)
    out = 0.0
    for i in range(taps_compiled):                # summed in tap order, as the lecture's loop
        out = out + looked[i]
    return out / count[:, None]


def _ripmap_pair(xp, lam, last, mode):
    """Two reductions along one axis and the weight of the second, for mip mode `mode` (data):
    none reads the base, nearest rounds (⌈λ + ½⌉ − 1), linear blends ⌊λ⌋ and the next."""
    lc = xp.clip(lam, 0.0, last)
    near = xp.clip(xp.ceil(lam + 0.5) - 1.0, 0.0, last)
    first = xp.where(mode == 1, near, xp.where(mode == 2, xp.floor(lc), 0.0))
    weight = xp.where(mode == 2, lc - xp.floor(lc), 0.0)
    return first.astype(np.int64), xp.minimum(first + (weight > 0.0), last).astype(np.int64), weight[:, None]


def _ripmap_lookup(xp, prep, coords, jt, bias):
    """Ripmap: u and v each pick their own reduction from the footprint's extent along that
    axis, max(|∂s/∂x|, |∂s/∂y|); mip_filter nearest rounds each, linear blends the four levels."""
    nb = prep.rip_shape[1]                      # the padded grid's row length (static)
    na_real, nb_real = prep.array(xp, "rip")[0], prep.array(xp, "rip")[1]
    la = _log2(xp, xp.maximum(xp.abs(jt[:, 0, 0]), xp.abs(jt[:, 0, 1]))) + bias
    lb = _log2(xp, xp.maximum(xp.abs(jt[:, 1, 0]), xp.abs(jt[:, 1, 1]))) + bias
    linear = xp.where(xp.maximum(la, lb) > 0.0, prep.min_linear, prep.mag_linear)
    at = lambda a, b: filter_level(xp, prep, a * nb + b, coords, linear)  # noqa: E731
    a1, a2, fa = _ripmap_pair(xp, la, na_real - 1.0, prep.mip)
    b1, b2, fb = _ripmap_pair(xp, lb, nb_real - 1.0, prep.mip)
    return ((1 - fa) * ((1 - fb) * at(a1, b1) + fb * at(a1, b2))
            + fa * ((1 - fb) * at(a2, b1) + fb * at(a2, b2)))


def _sat_integral(xp, table, size, x, y, wrap):
    """∫₀ˣ∫₀ʸ of the texture extended by its wrap mode (signed), x, y in texels: the table read
    bilinearly (exact for piecewise-constant texels), periodic for repeat/mirror, the edge texels
    continued for clamp. `size` is the table's real (w, h), the rest of it padding."""
    w, h = size[0], size[1]

    def read(xi, yi):                         # bilinear in the table, 0 ≤ xi ≤ w, 0 ≤ yi ≤ h
        x0 = xp.clip(xp.floor(xi), 0, w - 1).astype(np.int64)
        y0 = xp.clip(xp.floor(yi), 0, h - 1).astype(np.int64)
        fx, fy = (xi - x0)[:, None], (yi - y0)[:, None]
        return ((1 - fy) * ((1 - fx) * table[y0, x0] + fx * table[y0, x0 + 1])
                + fy * ((1 - fx) * table[y0 + 1, x0] + fx * table[y0 + 1, x0 + 1]))

    if wrap[0] != "clamp" and wrap[1] != "clamp":
        qx, rx = xp.floor(x / w), x - w * xp.floor(x / w)
        qy, ry = xp.floor(y / h), y - h * xp.floor(y / h)
        full = w * xp.ones_like(x)
        tall = h * xp.ones_like(y)
        return (read(rx, ry) + qx[:, None] * read(full, ry) + qy[:, None] * read(rx, tall)
                + (qx * qy)[:, None] * read(full, tall))
    cx, cy = xp.clip(x, 0.0, w), xp.clip(y, 0.0, h)
    ex, ey = (x - cx)[:, None], (y - cy)[:, None]
    # the edge column / row the overhang continues, as its own one-texel-wide integral
    col = xp.where(x < 0, 0, w - 1).astype(np.int64)
    row = xp.where(y < 0, 0, h - 1).astype(np.int64)
    col_int = read(col + 1.0, cy) - read(col.astype(np.float64), cy)
    row_int = read(cx, row + 1.0) - read(cx, row.astype(np.float64))
    corner = (table[row + 1, col + 1] - table[row, col + 1] - table[row + 1, col] + table[row, col])
    return read(cx, cy) + ex * col_int + ey * row_int + ex * ey * corner


def _sat_lookup(xp, prep, coords, jt):
    """The mean over the footprint's axis-aligned bounding rectangle (at least one texel per side):
    sum = I(x1, y1) − I(x0, y1) − I(x1, y0) + I(x0, y0), four table reads."""
    w, h = prep.sizes[0, 0].astype(np.float64), prep.sizes[0, 1].astype(np.float64)
    wrap = prep.sampler.sat_wrap
    hu = xp.maximum(0.5 * (xp.abs(jt[:, 0, 0]) + xp.abs(jt[:, 0, 1])), 0.5)
    hv = xp.maximum(0.5 * (xp.abs(jt[:, 1, 0]) + xp.abs(jt[:, 1, 1])), 0.5)
    s, t = coords[:, 0] * w, coords[:, 1] * h
    x0, x1, y0, y1 = s - hu, s + hu, t - hv, t + hv
    I = lambda x, y: _sat_integral(xp, prep.array(xp, "sat"), prep.array(xp, "sat_size"), x, y, wrap)  # noqa: E731
    total = I(x1, y1) - I(x0, y1) - I(x1, y0) + I(x0, y0)
    return total / (4.0 * hu * hv)[:, None]


# ---------------------------------------------------------------- cube maps

def cube_coords(xp, r):
    """(face, s, t) of OpenGL's cube map selection table for directions r (3, …): the major
    axis picks the face (+x −x +y −y +z −z = 0..5; ties go to x, then y), sc and tc as the
    table gives (OpenGL 4.6 §8.13, Table 8.19)."""
    ax, ay, az = xp.abs(r[0]), xp.abs(r[1]), xp.abs(r[2])
    xmaj = (ax >= ay) & (ax >= az)
    ymaj = ~xmaj & (ay >= az)
    px, py, pz = r[0] >= 0, r[1] >= 0, r[2] >= 0
    face = xp.where(xmaj, xp.where(px, 0, 1), xp.where(ymaj, xp.where(py, 2, 3), xp.where(pz, 4, 5)))
    sc = xp.where(xmaj, xp.where(px, -r[2], r[2]), xp.where(ymaj, r[0], xp.where(pz, r[0], -r[0])))
    tc = xp.where(xmaj, -r[1], xp.where(ymaj, xp.where(py, r[2], -r[2]), -r[1]))
    ma = xp.where(xmaj, ax, xp.where(ymaj, ay, az))
    ma = xp.where(ma > 0, ma, 1.0)
    return face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)


def cube_face(directions, jacobians):
    """A cube stage's lookup coordinates: directions (P, 3) → (s, t, face) (P, 3), and each of
    `jacobians` (P, 3, 2) of the direction carried onto the face (P, 2, 2) by the chain rule."""
    face, s, t = cube_coords(jnp, directions.T)
    dst = jax.vmap(jax.jacfwd(lambda d: jnp.stack(cube_coords(jnp, d)[1:])))(directions)      # (P, 2, 3)
    coords = jnp.stack([s, t, face.astype(jnp.float64) + 0.5], axis=1)
    return coords, [jnp.einsum("pij,pjk->pik", dst, J) for J in jacobians]


# ---------------------------------------------------------------- level 0 of a stack

_LEVEL0 = (TextureInfo("cube", "none"), SamplerInfo("mip", 1, (), False), 2, None,
           ("state", "levels", "sizes"), ())
_LEVEL0_STATE = np.array([1, 1, MIP_CODES["none"]] + [WRAP_CODES["clamp"]] * 3 + [1.0, 0, 0], dtype=np.float64)


def level0_bilinear(stack, index, face, w, h, s, t):
    """The bilinear, clamped-to-edge lookup of level 0 that environment maps, height textures
    and the lecture's program read (docs/spec.md): `filter_level` on texture `index` of the
    stack (T, 6, S, S, 4) (a 2d texture is face 0), w × h texels, at (s, t) and `face` (arrays
    of the samples' shape). Returns (4, …); differentiable in s and t."""
    shape = jnp.shape(s)
    T = stack.shape[0]
    sizes = jnp.broadcast_to(jnp.stack([w, h]).astype(jnp.int64)[None], (T, 2))
    prep = Prepared.bound(_LEVEL0, {"state": _LEVEL0_STATE, "levels": stack, "sizes": sizes})
    face = jnp.broadcast_to(face, shape).astype(jnp.float64) + 0.5
    coords = jnp.stack([jnp.ravel(s), jnp.ravel(t), jnp.ravel(face)], axis=1)
    level = jnp.broadcast_to(index, coords.shape[:1]).astype(jnp.int64)
    out = filter_level(jnp, prep, level, coords, True)
    return jnp.moveaxis(out.reshape(shape + (4,)), -1, 0)


# ---------------------------------------------------------------- procedural

def procedural(xp, texture, coords, frequency=None, colors=None):
    """checker: colors[(Σ⌊f_k p_k⌋) mod 2]; sine: mix by ½ + ½ sin(2π Σ f_k p_k);
    rings: mix by ½ + ½ sin(2π √((f₀p₀)² + (f₁p₁)²)). p = the stage's coordinates."""
    n = coords.shape[1]
    frequency = texture.frequency if frequency is None else frequency
    colors = texture.colors if colors is None else colors
    f = xp.asarray(frequency, dtype=np.float64)[:n]
    fp = coords * f[None, :]
    c0, c1 = xp.asarray(colors, dtype=np.float64)[0], xp.asarray(colors, dtype=np.float64)[1]
    if texture.pattern == "checker":
        t = xp.mod(xp.sum(xp.floor(fp), axis=1), 2.0)
    elif texture.pattern == "sine":
        t = 0.5 + 0.5 * xp.sin(2.0 * np.pi * xp.sum(fp, axis=1))
    else:
        t = 0.5 + 0.5 * xp.sin(2.0 * np.pi * xp.sqrt(fp[:, 0] ** 2 + fp[:, 1] ** 2))
    return c0[None, :] * (1.0 - t[:, None]) + c1[None, :] * t[:, None]


# ---------------------------------------------------------------- combine

def combine(xp, op, color, texel):
    """One stage (GL texture environment): replace, modulate, decal, add; clamped to [0, 1]."""
    if op == "replace":
        out = texel
    elif op == "modulate":
        out = color * texel
    elif op == "decal":
        a = texel[:, 3:4]
        out = xp.concatenate([color[:, :3] * (1.0 - a) + texel[:, :3] * a, color[:, 3:4]], axis=1)
    else:
        out = xp.concatenate([color[:, :3] + texel[:, :3], color[:, 3:4] * texel[:, 3:4]], axis=1)
    return xp.clip(out, 0.0, 1.0)
