"""Cross-check of the gl profile's texture range with dEQP's texture lookup verifier.

dEQP (KhronosGroup/VK-GL-CTS, framework/common/tcuTexLookupVerifier.cpp and tcuTexVerifierUtil.cpp)
accepts a trilinear lookup when some LOD within computeLodBoundsFromDerivates' bounds and some
coordinate within computeNonNormalizedCoordBounds' bounds give it; the GLES3 mipmap tests
(es3fTextureMipmapTests.cpp) use 10 derivative bits, 8 LOD bits, 20 coordinate bits and 16 bits of
sub-texel position. This module rewrites those bounds (our own code, from reading the sources),
samples lookups dEQP accepts on random footprints, and checks that each lies inside the range the
reference gives under `gl` (reference/texture.py's stage_range) for the same footprint: what the
Khronos conformance tests accept, the gl profile accepts.

The lookups are evaluated exactly, by the small trilinear filter below (not the reference's).
Colour: dEQP's accepted set is compared without its colour threshold (the GLES3 mipmap tests allow
2^-6 for trilinear on RGBA8: a colour-precision declaration of the test, not an OpenGL rule); the
reference's range is taken as the judge takes it, widened by the RGBA8 half step every verdict
adds (`reference.quantize.color_half_step`). Within that half step lies what the reference's
corner evaluation misses: a coordinate range that crosses a texel centre, where bilinear
filtering has a kink (measured here: at most 5e-4).
"""
import math

import numpy as np
import pytest

from conformance.contract.precision import Precision
from conformance.contract.scene import Scene  # noqa: F401  (the contract imports in its own order)
from conformance.contract.texture import Sampler, Texture
from reference import texture as rt
from reference import texture_sampling as ts

DERIVATE_BITS, LOD_BITS = 10, 8                 # es3fTextureMipmapTests: lodPrec (not projected)
COORD_BITS, UVW_BITS = 20, 16                   # lookupPrec.coordBits, lookupPrec.uvwBits
SIDE = 16
FOOTPRINTS = 40
HALF_STEP = 0.5 / 255.0          # the RGBA8 conversion's half step, in every verdict's tolerance


def float_error(value: float, accurate_bits: int) -> float:
    """tcuTexVerifierUtil computeFloatingPointError: the value's float32 exponent with every bit
    below `accurate_bits` of mantissa set."""
    exp = math.frexp(abs(value))[1] - 1 if value else -126
    return 2.0 ** exp * (2.0 ** (23 - accurate_bits) - 1.0) / 2.0 ** 23


def fixed_error(accurate_bits: int) -> float:
    return float_error(1.0, accurate_bits)


def lod_bounds(jt: np.ndarray) -> tuple:
    """computeLodBoundsFromDerivates (2D): jt (2, 2) level-0 texel Jacobian, rows u, v."""
    mu, mv = np.abs(jt[0]).max(), np.abs(jt[1]).max()
    lo_d, hi_d = max(mu, mv), mu + mv
    lo = math.log2(lo_d - float_error(lo_d, DERIVATE_BITS))
    hi = math.log2(hi_d + float_error(hi_d, DERIVATE_BITS))
    return lo - fixed_error(LOD_BITS), hi + fixed_error(LOD_BITS)


def coord_bounds(coord: float, dim: int) -> tuple:
    """computeNonNormalizedCoordBounds: texel-space bounds of a normalised coordinate."""
    err = float_error(coord, COORD_BITS)
    return (coord - err) * dim - fixed_error(UVW_BITS), (coord + err) * dim + fixed_error(UVW_BITS)


def bilinear(level: np.ndarray, x: float, y: float) -> np.ndarray:
    """Clamp-to-edge bilinear at texel-space (x, y) (centres at i + ½)."""
    h, w = level.shape[:2]
    x0, y0 = math.floor(x - 0.5), math.floor(y - 0.5)
    fx, fy = x - 0.5 - x0, y - 0.5 - y0
    at = lambda i, j: level[min(max(j, 0), h - 1), min(max(i, 0), w - 1)]  # noqa: E731
    return ((1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0))
            + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1)))


def trilinear(levels: list, s: float, t: float, lam: float) -> np.ndarray:
    """LINEAR_MIPMAP_LINEAR at normalised (s, t) and LOD λ > 0 (λ ≤ 0 magnifies: level 0)."""
    q = len(levels) - 1
    if lam <= 0.0:
        return bilinear(levels[0], s * levels[0].shape[1], t * levels[0].shape[0])
    lam = min(lam, float(q))
    d1 = int(math.floor(lam))
    d2, f = min(d1 + 1, q), lam - d1
    c = [bilinear(levels[d], s * levels[d].shape[1], t * levels[d].shape[0]) for d in (d1, d2)]
    return (1 - f) * c[0] + f * c[1]


def accepted(levels, s, t, jt, rng, count=24):
    """Lookups dEQP's verifier accepts for this footprint: LODs across its bounds (both ends and
    every whole LOD between, where a blend peaks) and coordinates across theirs."""
    lo, hi = lod_bounds(jt)
    lams = [lo, hi] + [float(k) for k in range(math.ceil(lo), math.floor(hi) + 1)] + list(rng.uniform(lo, hi, 4))
    su, sv = coord_bounds(s, SIDE), coord_bounds(t, SIDE)
    out = []
    for lam in lams:
        for cu in su:
            for cv in sv:
                out.append(trilinear(levels, cu / SIDE, cv / SIDE, lam))
    for _ in range(count):
        out.append(trilinear(levels, rng.uniform(*su) / SIDE, rng.uniform(*sv) / SIDE, rng.uniform(lo, hi)))
    return np.array(out)


def _texture(rng):
    """Given levels of random rgba8 texels: no generated level, so no reduction latitude."""
    sizes = [SIDE >> k for k in range(int(math.log2(SIDE)) + 1)]
    levels = [rng.integers(0, 256, (n, n, 4), dtype=np.uint8) for n in sizes]
    tex = Texture(name="t", size=(SIDE, SIDE), texels=levels[0], mipmaps=tuple(levels[1:]))
    tex._validate("t")
    return tex, [lv.astype(np.float64) / 255.0 for lv in levels]


def _footprint(rng):
    """A level-0 texel Jacobian: rotated, anisotropic, from magnified to minified by 2^3."""
    a, b = 2.0 ** rng.uniform(-1.0, 3.0, 2)
    th, ph = rng.uniform(0, math.pi, 2)
    rot = lambda x: np.array([[math.cos(x), -math.sin(x)], [math.sin(x), math.cos(x)]])  # noqa: E731
    return rot(th) @ np.diag([a, b]) @ rot(ph)


def _gl_range(tex, s, t, jt):
    sampler = Sampler(texture="t", min_filter="linear", mag_filter="linear", mip_filter="linear",
                      wrap=("clamp", "clamp", "clamp"))
    prep = ts.Prepared(tex, sampler)
    precision = Precision(lod_bits=LOD_BITS, uv_subtexel_bits=8, filter_weight_bits=8,
                          derivative="exact", texture_latitude="gl")
    coords = np.array([[s, t]])
    J = (jt / SIDE)[None]
    _, lo, hi = rt.stage_range(prep, coords, J, [], 0.0, rt.PrecisionKey.of(precision))
    return np.asarray(lo[0]), np.asarray(hi[0])


@pytest.mark.parametrize("seed", range(3))
def test_gl_range_contains_what_deqp_accepts(seed):
    rng = np.random.default_rng(seed)
    tex, levels = _texture(rng)
    outside = []
    for _ in range(FOOTPRINTS):
        jt = _footprint(rng)
        s, t = rng.uniform(0.25, 0.75, 2)
        lo, hi = _gl_range(tex, s, t, jt)
        got = accepted(levels, s, t, jt, rng)
        beyond = np.maximum(lo - got, got - hi).max()
        if beyond > HALF_STEP:
            outside.append((round(float(beyond), 4), jt.round(3).tolist(), lod_bounds(jt)))
    assert not outside, outside[:3]


def test_the_crosscheck_can_fail():
    """The exact profile's range (LOD ± 2^-8 only) does not contain what dEQP accepts: dEQP's LOD
    bounds are OpenGL's ρ approximation, up to m_u + m_v."""
    rng = np.random.default_rng(7)
    tex, levels = _texture(rng)
    sampler = Sampler(texture="t", min_filter="linear", mag_filter="linear", mip_filter="linear",
                      wrap=("clamp", "clamp", "clamp"))
    prep = ts.Prepared(tex, sampler)
    jt = np.array([[3.0, 3.0], [-3.0, 3.0]])             # 45°: m_u + m_v = 6 against ρ = 4.24
    _, lo, hi = rt.stage_range(prep, np.array([[0.5, 0.5]]), (jt / SIDE)[None], [], 0.0,
                               rt.PrecisionKey.of(Precision(derivative="exact")))
    got = accepted(levels, 0.5, 0.5, jt, rng)
    assert np.maximum(np.asarray(lo[0]) - got, got - np.asarray(hi[0])).max() > HALF_STEP
