"""Per-fragment operations after shading (spec "Per-fragment operations"), in float64 JAX:
fog, the alpha test, the stencil test and its operations, blending, and the accumulation
buffer's ops between passes. raster.py calls them in the spec's order (docs/spec.md, "The
fragment pipeline") — shading → texture stages → alpha test → stencil test → depth test →
stencil op and depth write → fog → blend — per candidate; fog changes RGB only, so the kernel
may apply it right after shading and texturing.

The codes are the contract's tuples' indices (conformance.contract.fragment), so the table
rows carry small integers.
"""
from __future__ import annotations

import jax.numpy as jnp
from jax import lax

from conformance.contract.fragment import ACCUM_OPS, BLEND_EQUATIONS, BLEND_FACTORS, FOG_MODES, STENCIL_OPS

FOG_LINEAR, FOG_EXP, FOG_EXP2 = (FOG_MODES.index(m) for m in ("linear", "exp", "exp2"))
ACC_NONE = 0                                        # row code 0: no op; op k is ACCUM_OPS[k - 1]
ACC_CODES = {name: i + 1 for i, name in enumerate(ACCUM_OPS)}


def fog(col, z, mode, params):
    """col (..., 4, wh, ww) RGBA, z (wh, ww) eye distance, params (r, g, b, start, end, density).
    C = f·C_s + (1 − f)·C_f on RGB, f clamped to [0, 1]; alpha untouched."""
    f = fog_factor(z, mode, params)
    cf = params[:3].reshape((3, 1, 1))
    rgb = f * col[..., :3, :, :] + (1.0 - f) * cf
    return jnp.concatenate([rgb, col[..., 3:, :, :]], axis=-3)


def fog_factor(z, mode, params):
    """f of the fog mode at eye distance z, clamped to [0, 1] (params as for `fog`)."""
    start, end, dens = params[3], params[4], params[5]
    span = jnp.where(end != start, end - start, 1.0)
    f = lax.switch(mode, [lambda: jnp.ones_like(z),
                          lambda: (end - z) / span,
                          lambda: jnp.exp(-dens * z),
                          lambda: jnp.exp(-(dens * z) ** 2)])
    return jnp.clip(f, 0.0, 1.0)


def compare(func, d, m, beta):
    """`incoming FUNC reference` for d = incoming − reference, decided with margin m = beta·margin:
    beta > 0 favours passing, beta < 0 failing, beta = 0 exact (the depth test's rule)."""
    am = jnp.abs(m)
    return lax.switch(func, [
        lambda: jnp.zeros_like(d, dtype=bool),
        lambda: d < m,
        lambda: jnp.where(beta > 0, jnp.abs(d) <= am, d == 0),
        lambda: d <= m,
        lambda: d > -m,
        lambda: jnp.where(beta < 0, jnp.abs(d) > am, d != 0),
        lambda: d >= -m,
        lambda: jnp.ones_like(d, dtype=bool),
    ])


def alpha_compare(func, d, m, beta):
    """The alpha test `alpha FUNC ref`, d = alpha − ref, decided with margin m = beta·margin like
    `compare`, except that a tie is no tie here: within the margin `equal` may also fail and
    `notequal` may also pass (an implementation may round both sides to 8 bits, or not)."""
    am = jnp.abs(m)
    near = jnp.abs(d) <= am
    return lax.switch(func, [
        lambda: jnp.zeros_like(d, dtype=bool),
        lambda: d < m,
        lambda: jnp.where(beta > 0, near, jnp.where(beta < 0, False, d == 0)),
        lambda: d <= m,
        lambda: d > -m,
        lambda: jnp.where(beta > 0, True, jnp.where(beta < 0, ~near, d != 0)),
        lambda: d >= -m,
        lambda: jnp.ones_like(d, dtype=bool),
    ])


def stencil_op(op, s, ref):
    """Every stencil operation of the contract at once, selected per sample by op (int array)."""
    options = jnp.stack([s, jnp.zeros_like(s), jnp.full_like(s, ref), jnp.minimum(s + 1, 255),
                         jnp.maximum(s - 1, 0), 255 - s, (s + 1) & 255, (s - 1) & 255])
    assert options.shape[0] == len(STENCIL_OPS)
    return jnp.take_along_axis(options, op[None], axis=0)[0]


def _factor(code, S, D, Cc):
    """The (4, ...) blend factor of OpenGL's table for factor `code` (OpenGL's table of blend factors)."""
    one = jnp.ones_like(S)
    a = lambda x: jnp.broadcast_to(x[3:4], S.shape)
    cc = jnp.broadcast_to(Cc.reshape((4,) + (1,) * (S.ndim - 1)), S.shape)
    sat = jnp.concatenate([jnp.broadcast_to(jnp.minimum(S[3:4], 1.0 - D[3:4]), S[:3].shape), one[3:]])
    branches = [lambda: 0.0 * one, lambda: one, lambda: S, lambda: 1.0 - S, lambda: D, lambda: 1.0 - D,
                lambda: a(S), lambda: 1.0 - a(S), lambda: a(D), lambda: 1.0 - a(D),
                lambda: cc, lambda: 1.0 - cc, lambda: a(cc), lambda: 1.0 - a(cc), lambda: sat]
    assert len(branches) == len(BLEND_FACTORS)
    return lax.switch(code, branches)


def _equation(code, S, fs, D, fd):
    branches = [lambda: S * fs + D * fd, lambda: S * fs - D * fd, lambda: D * fd - S * fs,
                lambda: jnp.minimum(S, D), lambda: jnp.maximum(S, D)]
    assert len(branches) == len(BLEND_EQUATIONS)
    return lax.switch(code, branches)


def blend(S, D, factors, equations, Cc):
    """OpenGL blending of source S and destination D (4, ...): RGB and alpha with their own
    factors and equations. Returns the result and |dst factor| (4, ...), the weight with which
    an error in D reaches the result (for the tolerance)."""
    pick = lambda rgb, alpha: jnp.concatenate([rgb[:3], alpha[3:]])
    fs = pick(_factor(factors[0], S, D, Cc), _factor(factors[2], S, D, Cc))
    fd = pick(_factor(factors[1], S, D, Cc), _factor(factors[3], S, D, Cc))
    out = pick(_equation(equations[0], S, fs, D, fd), _equation(equations[1], S, fs, D, fd))
    minmax = lambda e: (e >= 3)
    wd = pick(jnp.where(minmax(equations[0]), 1.0, jnp.abs(fd)), jnp.where(minmax(equations[1]), 1.0, jnp.abs(fd)))
    ws = pick(jnp.where(minmax(equations[0]), 1.0, jnp.abs(fs)), jnp.where(minmax(equations[1]), 1.0, jnp.abs(fs)))
    return out, ws, wd


def stored(color, rgba8):
    """What the colour buffer holds of an exact value: round(c·255)/255 for RGBA8 (clamped),
    the value itself for a float target (blending and accumulation read this)."""
    return jnp.where(rgba8, jnp.floor(jnp.clip(color, 0.0, 1.0) * 255.0 + 0.5) / 255.0, color)


def near_rounding(color, slack, rgba8):
    """Where an RGBA8 store of `color` may round either way within `slack`: 1, else 0."""
    x = jnp.clip(color, 0.0, 1.0) * 255.0
    return jnp.where(rgba8 & (jnp.abs(x - jnp.floor(x) - 0.5) * (1.0 / 255.0) <= slack), 1.0, 0.0)


def accum(op, value, color, sens_c, acc, sens_a, rgba8, step):
    """One accumulation op over a whole tile: (colour, its sensitivity, accumulator, its
    sensitivity). C is read as stored; an RGBA8 value near a rounding boundary may have been
    stored one step either way, which the accumulator's sensitivity carries."""
    v = value
    C = stored(color, rgba8)
    sC = sens_c + step * near_rounding(color, sens_c, rgba8)
    av = jnp.abs(v)
    return lax.switch(op, [
        lambda: (color, sens_c, acc, sens_a),
        lambda: (color, sens_c, acc + v * C, sens_a + av * sC),        # accum
        lambda: (color, sens_c, v * C, av * sC),                       # load
        lambda: (color, sens_c, v * acc, av * sens_a),                 # mult
        lambda: (color, sens_c, acc + v, sens_a),                      # add
        lambda: (v * acc, av * sens_a, acc, sens_a),                   # return
    ])
