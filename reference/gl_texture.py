"""What OpenGL lets a texture lookup return where it leaves the method open (the `gl` profile).

`ARB_texture_filter_anisotropic` (core in OpenGL 4.6, §8.14; `EXT_texture_filter_anisotropic`
before it) fixes no anisotropic method: "The particular scheme for anisotropic texture filtering
is implementation dependent", bounded only by "may only access texture mipmap levels between the
texture's values for TEXTURE_BASE_LEVEL and TEXTURE_MAX_LEVEL", and the scheme it sketches samples
"within the texture footprint of the pixel". A filter is a weighted average of texels, so the most
a sentence backs is: the colour lies, per channel, between the smallest and the largest texel of
the levels the LOD bounds allow that the pixel's footprint (the window pixel mapped by the
Jacobian, plus the filter's one texel of reach) can touch. `hull` returns that interval.

The LOD bounds: the extension's sketch samples at `log2(P_max/N)`, `N = ⌈P_max/P_min⌉`, "rounded
up to the nearest supported sampling rate" — above P_min/4 (the ceiling costs up to a factor 2, a
power-of-two rate another), P_min as low as its allowed approximation `max(|du/dx|, |dv/dx|) ≤ F_x`;
the coarsest is isotropic filtering with ρ at its upper bound `m_u + m_v` (OpenGL 4.5 §8.14, as
the isotropic case); each moved by the declared LOD error.
"""
from __future__ import annotations

import jax.numpy as jnp

from . import texture_sampling as ts

# P_max/N with N = ⌈P_max/P_min⌉ rounded up to a power of two lies above P_min/4: two levels finer.
ROUNDED_RATE_LEVELS = 2.0
# How far (in texels of the level read) a filter tap reaches beyond its sample point: linear
# filtering reads the 2×2 texels around it, nearest the one under it.
FILTER_REACH = 0.5


def lod_range(jt, dlod) -> tuple:
    """(P,) finest and coarsest LOD any anisotropic scheme may sample at, from the level-0 texel
    Jacobian jt (P, n, 2)."""
    a = jnp.abs(jt)
    lo_x, lo_y = a[:, :, 0].max(axis=1), a[:, :, 1].max(axis=1)       # the extension's F_x, F_y lower
    m_sum = a.max(axis=2).sum(axis=1)                                   # §8.14's upper bound of ρ
    finest = jnp.log2(jnp.maximum(jnp.minimum(lo_x, lo_y), 1e-300)) - ROUNDED_RATE_LEVELS - dlod
    coarsest = jnp.log2(jnp.maximum(m_sum, 1e-300)) + dlod
    return finest, coarsest


def _levels(prep, finest, coarsest):
    """The levels (inclusive range, P-vectors) a lookup between the two LODs may read."""
    q = jnp.where(prep.mip == 0, 0.0, prep.last_level)          # mip none reads level 0 only
    first = jnp.clip(jnp.floor(jnp.maximum(finest, 0.0)), 0, q).astype(jnp.int32)
    last = jnp.clip(jnp.ceil(jnp.maximum(coarsest, 0.0)), 0, q).astype(jnp.int32)
    return first, last


def _axis_mask(centre, half, n, count, mode):
    """(P, count) which texel indices 0..count-1 of an axis of n (P,) texels the footprint
    interval [centre ± half] (P,) can read under the wrap mode (a WRAP_CODES code, data): index
    i is read when some whole j in [lo, hi] wraps to it."""
    lo = jnp.floor(centre - half - FILTER_REACH)[:, None]
    hi = jnp.floor(centre + half + FILTER_REACH)[:, None]
    n = n[:, None].astype(jnp.float64)
    i = jnp.arange(count, dtype=jnp.float64)[None, :]
    clamped = (i >= jnp.clip(lo, 0, n - 1)) & (i <= jnp.clip(hi, 0, n - 1))
    repeated = jnp.mod(i - lo, n) <= hi - lo
    # mirror: i and its mirror image 2n − 1 − i, period 2n
    mirrored = (jnp.mod(i - lo, 2 * n) <= hi - lo) | (jnp.mod(2 * n - 1 - i - lo, 2 * n) <= hi - lo)
    hit = jnp.where(mode == ts.WRAP_CODES["repeat"], repeated,
                    jnp.where(mode == ts.WRAP_CODES["clamp"], clamped, mirrored))
    return hit & (i < n)


def hull(prep, coords, J, delta, dlod):
    """(P, 4) lowest and highest colour a weighted average of the reachable texels can have
    (see the module docstring); coords (P, n[+face]) normalised, J (P, n, 2), delta (P, n) the
    declared coordinate error (normalised), dlod the declared LOD error. Each level's texels are
    masked by the footprint's per-axis index sets, so the cost is P × texels per level."""
    n = prep.dims
    sizes = prep.sizes.astype(jnp.float64)
    finest, coarsest = lod_range(J * sizes[0][None, :, None], dlod)
    first, last = _levels(prep, finest, coarsest)
    # the pixel square's image, ±½ of each Jacobian column: its bounding box, in normalised units
    half = 0.5 * (jnp.abs(J[:, :, 0]) + jnp.abs(J[:, :, 1])) + jnp.abs(delta[:, :n])
    P = coords.shape[0]
    levels = prep.levels                               # (L, [6 | D,] H, W, 4), padded
    lo, hi = jnp.full((P, 4), jnp.inf), jnp.full((P, 4), -jnp.inf)
    for level in range(prep.sizes.shape[0]):
        size = jnp.broadcast_to(sizes[level], (P, n))
        counts = levels.shape[-2:-2 - n:-1]            # padded extent per axis, u first
        masks = [_axis_mask(coords[:, k] * size[:, k], half[:, k] * size[:, k], size[:, k], counts[k],
                            prep.wrap[k]) for k in range(n)]
        reach = masks[1][:, :, None] & masks[0][:, None, :]                      # (P, H, W)
        if n == 3:
            reach = masks[2][:, :, None, None] & reach[:, None]                  # (P, D, H, W)
        texels = levels[level]
        if prep.texture.kind == "cube":                # only the lookup's own face
            face = coords[:, 2].astype(jnp.int32)
            reach = (jnp.arange(6)[None, :, None, None] == face[:, None, None, None]) & reach[:, None]
        reach = reach & ((level >= first) & (level <= last)).reshape((P,) + (1,) * (reach.ndim - 1))
        axes = tuple(range(1, reach.ndim))
        lo = jnp.minimum(lo, jnp.min(jnp.where(reach[..., None], texels[None], jnp.inf), axis=axes))
        hi = jnp.maximum(hi, jnp.max(jnp.where(reach[..., None], texels[None], -jnp.inf), axis=axes))
    return lo, hi
