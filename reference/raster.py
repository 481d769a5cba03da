"""The per-sample stage: 2DH edge functions, top-left rule, depth and shading, as one jitted
JAX program per (tile shape, triangle bucket).

Triangles are folded in submission order with `lax.scan` (depth test per sample, API order),
every sample of a tile at once. The candidate renders of `ambiguity.py` are extra sample sets
of the same scan: candidate k evaluates coverage, clipping and depth at its sample position
moved by `offset_k · delta_t` (delta_t = 0 for triangles the backend cannot move) and biases
the depth comparison by `beta_k` format steps; shading is computed once, at the unmoved
sample, because the colour change over such a shift is what the sensitivity term of the
tolerance already allows. Forward-mode derivatives of the whole fold (`jax.jvp`, vmapped over
a few tangent directions) give that sensitivity.
"""
from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
from jax import lax

from . import jaxconfig  # noqa: F401  (x64 and the compilation cache, before any tracing)
from . import lighting, quantize

_TRACES = [0]
CLIP_SLACK = 1e-12     # float64 noise allowed at the near/far planes (the clip is inclusive)


def trace_count() -> int:
    """How many times a kernel body has been traced (= programs built) in this process."""
    return _TRACES[0]


@jax.custom_jvp
def _exact_edges(V, cr, det):
    """Edge coefficients and determinant: values precomputed exactly in numpy, derivatives
    with respect to the vertex rows V from the cross-product formula."""
    return cr, det


@_exact_edges.defjvp
def _exact_edges_jvp(primals, tangents):
    V, cr, det = primals
    dV = tangents[0]
    v1, v2 = jnp.roll(V, -1, axis=0), jnp.roll(V, -2, axis=0)
    d1, d2 = jnp.roll(dV, -1, axis=0), jnp.roll(dV, -2, axis=0)
    dcr = jnp.cross(d1, v2) + jnp.cross(v1, d2)
    ddet = jnp.dot(dV[0], cr[0]) + jnp.dot(V[0], dcr[0])
    return (cr, det), (dcr, ddet)


def _depth_pass(func, d, m, beta):
    """incoming FUNC stored, with d = incoming − stored, biased by m = beta·margin.

    beta > 0 favours the incoming fragment (a tie within the margin passes), beta < 0 goes
    against it; equal and notequal keep exact ties in the direction that does not change them.
    """
    am = jnp.abs(m)
    branches = [
        lambda: jnp.zeros_like(d, dtype=bool),                       # never
        lambda: d < m,                                               # less
        lambda: jnp.where(beta > 0, jnp.abs(d) <= am, d == 0),       # equal
        lambda: d <= m,                                              # lequal
        lambda: d > -m,                                              # greater
        lambda: jnp.where(beta < 0, jnp.abs(d) > am, d != 0),        # notequal
        lambda: d >= -m,                                             # gequal
        lambda: jnp.ones_like(d, dtype=bool),                        # always
    ]
    return lax.switch(func, branches)


def _shade_phong(att, t):
    """Per-sample Phong: interpolated N renormalised, P and C interpolated (spec §Lighting).
    att is (10, S): RGBA, normal, position."""
    C, N, P = att[:4], att[4:7], att[7:10]
    N = lighting.normalize(jnp, N)
    V = -lighting.normalize(jnp, P)
    ka, kd, ks, h = t["mat"][0], t["mat"][1], t["mat"][2], t["mat"][3]

    def body(i, acc):
        return acc + lighting.one_light(jnp, P, N, V, C[:3], t["lkind"][i], t["lvec"][i],
                                        t["lcol"][i], kd, ks, h)

    rgb = lax.fori_loop(0, t["nl"], body, C[:3] * ka)
    return jnp.concatenate([jnp.clip(rgb, 0.0, 1.0), C[3:4]], axis=0)


def _step(env, xs, ys, carry, t):
    """Fold one triangle into the buffers of every candidate.

    carry = (ideal colour (4,S), ideal raw depth (S,), other candidates' colour (4,K-1,S),
             every candidate's stored depth (K,S)); only the first two carry derivatives.
    """
    color0, dr0, color_r, dq = carry
    cc, cd = t["clear_c"], t["clear_d"]
    clear = env["clear_color"]
    color0 = jnp.where(cc, clear[:, None], color0)
    color_r = jnp.where(cc, clear[:, None, None], color_r)
    dq = jnp.where(cd, env["clear_dq"], dq)
    dr0 = jnp.where(cd, env["clear_depth"], dr0)

    cr, det = _exact_edges(t["V"], t["cr"], t["det"])
    sgn = jnp.sign(lax.stop_gradient(det))
    abc = sgn * cr                                     # row i: λ_i ∝ a x + b y + c (window px)
    adet = jnp.where(t["valid"], jnp.abs(det), 1.0)
    off = env["offsets"] * t["delta"]                  # (K, 2) sample moves of the candidates
    ox, oy = off[:, 0:1], off[:, 1:2]
    # Written edge by edge with scalar coefficients: XLA fuses this far better than (3, K, S).
    inside = t["valid"]
    e0 = []
    lz = [0.0, 0.0, 0.0]                               # z_ndc = Σ u_i z_i, u_i = q_i e_i/|det|
    lw = [0.0, 0.0, 0.0]                               # 1/w = Σ u_i
    for i in range(3):
        a, b, c = abc[i, 0], abc[i, 1], abc[i, 2]
        ei = a * xs + b * ys + c                                       # (S,) at the samples
        e = ei[None, :] + (a * ox + b * oy)                            # (K, S) at moved samples
        # top-left rule in window space (y down): a sample on edge i counts if the interior
        # lies to the edge's right (a > 0: a left edge) or the edge is horizontal with the
        # interior below (a = 0, b > 0).
        tie = (a > 0) | ((a == 0) & (b > 0))
        inside = inside & ((e > 0) | (tie & (e == 0)))
        e0.append(ei)
        w = t["q"][i] / adet
        for j, coef in enumerate((a, b, c)):
            lz[j] = lz[j] + w * t["z"][i] * coef
            lw[j] = lw[j] + w * coef
    zn = (lz[0] * xs + lz[1] * ys + lz[2])[None, :] + (lz[0] * ox + lz[1] * oy)       # (K, S)

    def w_depth():
        inv_w = (lw[0] * xs + lw[1] * ys + lw[2])[None, :] + (lw[0] * ox + lw[1] * oy)
        inv_w = jnp.where(inv_w > 0, inv_w, 1.0)
        wn, wf = env["w_range"][0], env["w_range"][1]
        return jnp.clip((1.0 / inv_w - wn) / (wf - wn), 0.0, 1.0)

    depth = lax.cond(env["depth_mode"] == 1, w_depth, lambda: zn)
    mclip = env["beta"][:, None] * env["clip_margin"] + CLIP_SLACK
    frag = inside & (zn >= -mclip) & (zn <= 1.0 + mclip)              # 0 ≤ z ≤ w (w > 0 by coverage)

    def draw(state):
        color0, dr0, color_r, dq = state
        u0 = [t["q"][i] * jnp.maximum(e0[i], 0.0) for i in range(3)]  # at the unmoved sample
        su = u0[0] + u0[1] + u0[2]
        inv = 1.0 / jnp.where(su > 0, su, 1.0)
        bary = [u * inv for u in u0]                                   # perspective-correct
        att = sum(t["attrs"][i][:, None] * bary[i][None, :] for i in range(3))   # (10, S)
        col = lax.switch(t["shade"], [
            lambda: att[:4],
            lambda: jnp.broadcast_to(t["attrs"][2, :4, None], att[:4].shape),
            lambda: _shade_phong(att, t),
        ])
        dq_in = _quantize(env, lax.stop_gradient(depth))
        step = lax.cond(env["depth_code"] == 3,
                        lambda: quantize.ulp32(jnp, jnp.maximum(dq_in, dq)),
                        lambda: jnp.full_like(dq, env["depth_step"]))
        beta = env["beta"][:, None]
        ok = _depth_pass(t["func"], dq_in - dq, beta * env["depth_ulps"] * step, beta)
        ok = frag & (~t["test"] | ok)
        wr = ok & t["write"]
        color0 = jnp.where(ok[0][None], col, color0)
        dr0 = jnp.where(wr[0], depth[0], dr0)
        color_r = jnp.where(ok[None, 1:], lax.stop_gradient(col)[:, None], color_r)
        return color0, dr0, color_r, jnp.where(wr, dq_in, dq)

    state = (color0, dr0, color_r, dq)
    return lax.cond(jnp.any(frag), draw, lambda s: s, state), None


def _quantize(env, d):
    """The depth format's rounding, only the branch of this target's format."""
    return lax.switch(env["depth_code"], [
        lambda: jnp.clip(d, 0.0, 1.0),
        lambda: quantize.quantize_depth(jnp, d, 1),
        lambda: quantize.quantize_depth(jnp, d, 2),
        lambda: quantize.quantize_depth(jnp, d, 3),
    ])


def _samples(env, th, tw):
    """Window coordinates of the tile's samples: (i + (a+½)/k) = (sample index + ½)/k."""
    xs = (env["x0"] + jnp.arange(tw, dtype=jnp.float64) + 0.5) / env["k"]
    ys = (env["y0"] + jnp.arange(th, dtype=jnp.float64) + 0.5) / env["k"]
    X, Y = jnp.meshgrid(xs, ys)
    return X.reshape(-1), Y.reshape(-1)


@partial(jax.jit, static_argnames=("th", "tw"))
def tile_program(tri, env, th, tw):
    """Render one tile of samples for every candidate, plus the ideal's sensitivities.

    Returns color (4,K,S), depth as stored (K,S), and the tangents of the ideal's unquantised
    colour (D,4,S) and depth (D,S) along the D tangent directions.
    """
    _TRACES[0] += 1
    xs, ys = _samples(env, th, tw)
    K = env["offsets"].shape[0]
    S = th * tw
    clear = env["clear_color"]
    init = (jnp.broadcast_to(clear[:, None], (4, S)), jnp.full((S,), env["clear_depth"]),
            jnp.broadcast_to(clear[:, None, None], (4, K - 1, S)), jnp.full((K, S), env["clear_dq"]))

    def run(V, attrs, z):
        rows = dict(tri, V=V, attrs=attrs, z=z)
        final, _ = lax.scan(partial(_step, env, xs, ys), init, rows)
        return final

    V, attrs, z = tri["V"], tri["attrs"], tri["z"]
    delta, eps = env["sens_delta"], env["eps"]
    zero_v, zero_a, zero_z = jnp.zeros_like(V), jnp.zeros_like(attrs), jnp.zeros_like(z)
    wcol = V[..., 2:3]
    shift_x = jnp.concatenate([delta * wcol, jnp.zeros_like(wcol), jnp.zeros_like(wcol)], axis=-1)
    shift_y = jnp.concatenate([jnp.zeros_like(wcol), delta * wcol, jnp.zeros_like(wcol)], axis=-1)
    sign_a = jnp.where((jnp.arange(attrs.shape[-1]) + jnp.arange(3)[:, None]) % 2 == 0, 1.0, -1.0)
    sign_z = jnp.where(jnp.arange(3) % 2 == 0, 1.0, -1.0)
    tV = jnp.stack([shift_x, shift_y, zero_v])
    tA = jnp.stack([zero_a, zero_a, eps * attrs * sign_a])
    tZ = jnp.stack([zero_z, zero_z, eps * z * sign_z])

    def jvp(dV, dA, dZ):
        return jax.jvp(run, (V, attrs, z), (dV, dA, dZ))

    primal, tangent = jax.vmap(jvp, out_axes=(None, 0))(tV, tA, tZ)
    color0, _, color_r, dq = primal
    tcolor, tdepth, _, _ = tangent
    color = jnp.concatenate([color0[:, None], color_r], axis=1)        # (4, K, S)
    return color, dq, tcolor, tdepth
