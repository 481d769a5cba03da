"""The per-sample stage: 2DH edge functions, top-left rule, depth and shading, as one jitted
JAX program per (tile shape, triangle bucket).

Triangles are folded in submission order with `lax.scan` (depth test per sample, API order),
every sample of a tile at once. The candidate renders of `ambiguity.py` are extra sample sets
of the same scan: candidate k evaluates coverage, clipping and depth at its sample position
moved by `offset_k · delta_t` (delta_t = 0 for triangles the backend cannot move) and biases
the depth comparison by `beta_k` format steps; shading is computed once, at the unmoved
sample, because the colour change over such a shift is what the sensitivity term of the
tolerance already allows. That sensitivity comes from forward-mode derivatives (`jax.jvp`,
vmapped over a few tangent directions) of each fragment's colour and depth with respect to its
triangle's vertices and attributes, kept per sample beside the colour it belongs to.

Each triangle visits only the WINDOW×WINDOW blocks of samples its bounding box touches, so a
small triangle costs a few blocks, not the tile.
"""
from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
from jax import lax

from . import jaxconfig  # noqa: F401  (x64 and the compilation cache, before any tracing)
from conformance.contract.fragment import MAX_ACCUM_OPS

from . import bump, envmap, fragment_ops, lighting, quantize, texture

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
    """Per-sample Phong (spec §Lighting): interpolated N renormalised, P and C interpolated.
    att is (N_ATTR, wh, ww). Returns the three terminator variants (3, 4, wh, ww) of
    lighting.shade, with this triangle's N·L margin."""
    C, N, P = att[:4], att[4:7], att[7:10]
    N = lighting.normalize(jnp, N)
    V = -lighting.normalize(jnp, P)
    ka, kd, ks, h = t["mat"][0], t["mat"][1], t["mat"][2], t["mat"][3]
    thresholds = jnp.stack([0.0, -t["nl_eps"], t["nl_eps"]])

    def body(i, acc):
        d, sp, nl = lighting.light_terms(jnp, P, N, V, C[:3], t["lkind"][i], t["lvec"][i],
                                         t["lcol"][i], kd, ks, h)
        lit = (nl[None] > thresholds[:, None, None])[:, None]
        return acc + d[None] + jnp.where(lit, sp[None], 0.0)

    rgb = lax.fori_loop(0, t["nl"], body, jnp.broadcast_to(C[:3] * ka, (3,) + C[:3].shape))
    alpha = jnp.broadcast_to(C[3:4], (3,) + C[3:4].shape)
    return jnp.concatenate([jnp.clip(rgb, 0.0, 1.0), alpha], axis=1)


def _shade_bump(env, att, t):
    """Per-sample Phong with the bump-mapped normal (reference/bump.py) in place of the
    interpolated one, at the interpolated (u, v); att[20:22] are the derivative offsets."""
    n = bump.normals(t["bump"], att[18:20], att[20:22], env.get("envtex"))
    return _shade_phong(jnp.concatenate([att[:4], n, att[7:]], axis=0), t)


def _shade_env(env, att, t):
    """Environment mapping (reference/envmap.py): C · env(R), the same in every variant (no
    lighting, so no terminator)."""
    N = lighting.normalize(jnp, att[4:7])
    col = att[:4] * envmap.colour(env["envtex"], t["env"], N, att[7:10], att[18:20])
    return jnp.broadcast_to(col[None], (3,) + col.shape)


def _shade_seed(env, att, t):
    """The lecture's pixel shader before its texture: Diff (att[0:4], interpolated, alpha 1);
    its texture(uv) · Diff + Spec is the draw's `seed` stage (texture.py, every filter and
    level), with Spec (att[10:13]) passed beside the colour."""
    col = jnp.concatenate([att[:3], jnp.ones_like(att[3:4])], axis=0)
    return jnp.broadcast_to(col[None], (3,) + col.shape)


def _edge_setup(t):
    """Per-triangle scalars: signed edge coefficients (a, b, c) per edge, |det|, and the
    window-space planes of z_ndc (lz) and 1/w (lw)."""
    cr, det = _exact_edges(t["V"], t["cr"], t["det"])
    sgn = jnp.sign(lax.stop_gradient(det))
    abc = sgn * cr                                     # row i: λ_i ∝ a x + b y + c (window px)
    adet = jnp.where(t["valid"], jnp.abs(det), 1.0)
    w = t["q"] / adet                                  # u_i = q_i e_i/|det|
    lz = jnp.sum((w * t["z"])[:, None] * abc, axis=0)  # z_ndc = Σ u_i z_i
    lw = jnp.sum(w[:, None] * abc, axis=0)             # 1/w = Σ u_i
    return abc, lz, lw


def _window_depth(env, lz, lw, X, Y, ox, oy):
    """Depth (K, wh, ww) at every candidate's samples: z_ndc, or the w-buffer value."""
    zn = (lz[0] * X + lz[1] * Y + lz[2])[None] + (lz[0] * ox + lz[1] * oy)

    def w_depth():
        inv_w = (lw[0] * X + lw[1] * Y + lw[2])[None] + (lw[0] * ox + lw[1] * oy)
        inv_w = jnp.where(inv_w > 0, inv_w, 1.0)
        wn, wf = env["w_range"][0], env["w_range"][1]
        return jnp.clip((1.0 / inv_w - wn) / (wf - wn), 0.0, 1.0)

    return zn, lax.cond(env["depth_mode"] == 1, w_depth, lambda: zn)


def _window_shading(env, t, X, Y, ox, oy, V, attrs, z, with_bump=False, with_env=False):
    """The differentiable part of a window: colour variants (3, 4, wh, ww) at the unmoved
    samples and depth (K, wh, ww) at the candidates' samples, as functions of the vertex rows
    V, the attributes and clip z (the inputs of the sensitivity's tangent directions)."""
    t = dict(t, V=V, attrs=attrs, z=z)
    abc, lz, lw = _edge_setup(t)
    # perspective-correct weights u_i/Σu at the unmoved sample; outside the exact triangle (a
    # moved candidate covers it) they extrapolate, as a backend's plane equations do for its
    # snapped triangle, so a sliver's steep colours show up in the sensitivity.
    u0 = [t["q"][i] * (abc[i, 0] * X + abc[i, 1] * Y + abc[i, 2]) for i in range(3)]
    su = u0[0] + u0[1] + u0[2]
    inv = jnp.where(su > 0, 1.0 / jnp.where(su > 0, su, 1.0), 0.0)
    bary = [u * inv for u in u0]
    att = sum(attrs[i][:, None, None] * bary[i][None] for i in range(3))   # (N_ATTR, wh, ww)
    variants = lambda a: jnp.stack([a[0:4], a[10:14], a[14:18]])       # (3, 4, …)
    col = lax.switch(t["shade"], [
        lambda: variants(att),
        lambda: jnp.broadcast_to(variants(attrs[2])[:, :, None, None], (3, 4) + att.shape[1:]),
        lambda: _shade_phong(att, t),
    ] + ([lambda: _shade_bump(env, att, t)] if with_bump else [lambda: _shade_phong(att, t)] if with_env else [])
      + ([lambda: _shade_env(env, att, t), lambda: _shade_seed(env, att, t)] if with_env else []))
    # fog by the eye distance |z_view| of the sample (P interpolated perspective-correctly);
    # a textured fragment is fogged after its stages (`_texture_and_fog`)
    zeye = jnp.abs(att[9])
    col = lax.cond((t["fogm"] > 0) & (t["tplan"][0] < 0), lambda: fragment_ops.fog(col, zeye, t["fogm"], t["fogp"]),
                   lambda: col)
    return col, _window_depth(env, lz, lw, X, Y, ox, oy)[1], zeye, att[10:13]


def _texture_and_fog(env, t, plan, X, Y, shaded, eye, program):
    """A textured fragment's stages (reference/texture.py), then its fog: rgb = f·rgb + (1 − f)·C_fog
    moves the spread by f and by |rgb − C_fog|·|∂f/∂z|·(how far the tangents move z).
    shaded, eye, program: (value, tangents) of the colour (after the variants), of |z_view|
    and of the program's Spec."""
    (col, scol), (zeye, tzeye), (spec, tspec) = shaded, eye, program
    col, scol = texture.apply(env, t, plan, X, Y, col, scol, spec, jnp.sum(jnp.abs(tspec), axis=0))

    def fogged():
        f, df = jax.jvp(lambda z: fragment_ops.fog_factor(z, t["fogm"], t["fogp"]), (zeye,), (jnp.ones_like(zeye),))
        sz = jnp.sum(jnp.abs(tzeye), axis=0)
        cf = t["fogp"][:3].reshape((3, 1, 1, 1))
        rgb = f * col[:3] + (1.0 - f) * cf
        srgb = f * scol[:3] + jnp.abs(col[:3] - cf) * jnp.abs(df) * sz
        return jnp.concatenate([rgb, col[3:]]), jnp.concatenate([srgb, scol[3:]])

    return lax.cond(t["fogm"] > 0, fogged, lambda: (col, scol))


def _coverage(env, t, abc, lz, lw, X, Y, ox, oy):
    """Which moved samples (K, wh, ww) of each candidate the triangle covers, inside the
    (inclusive) near and far planes."""
    # Written edge by edge with scalar coefficients: XLA fuses this far better than (3, K, …).
    inside = t["valid"]
    for i in range(3):
        a, b, c = abc[i, 0], abc[i, 1], abc[i, 2]
        e = (a * X + b * Y + c)[None] + (a * ox + b * oy)               # (K, wh, ww) moved samples
        # a sample on edge i counts if the interior lies on the candidate's primary side of the
        # edge, or on its secondary side for an edge parallel to the primary (ambiguity.TIE_RULES);
        # the spec's top-left rule in window space (y down): the interior to the right (a > 0, a
        # left edge), or the edge horizontal with the interior below (a = 0, b > 0)
        td = env["tie_dirs"]                                                   # (K, 2, 2)
        lean = a * td[:, 0, 0] + b * td[:, 0, 1]
        lean2 = a * td[:, 1, 0] + b * td[:, 1, 1]
        tie = ((lean > 0) | ((lean == 0) & (lean2 > 0)))[:, None, None]
        inside = inside & ((e > 0) | (tie & (e == 0)))
    # the z-fighting candidates draw wherever some moved sample is covered (the union): an
    # edge shared by a front and a back face at a silhouette ties in depth exactly there
    union = jnp.any(jnp.where(env["union"][:, None, None], False, inside), axis=0)
    inside = jnp.where(env["union"][:, None, None], union[None], inside)
    zn, _ = _window_depth(env, lz, lw, X, Y, ox, oy)
    mclip = env["beta"][:, None, None] * env["clip_margin"] + CLIP_SLACK
    return inside & (zn >= -mclip) & (zn <= 1.0 + mclip)              # 0 ≤ z ≤ w (w > 0 by coverage)


def _fold_window(env, t, setup, xs, ys, state, with_bump=False, with_env=False, plan=()):
    """Fold one triangle into one window of samples (xs (ww,), ys (wh,)) of every candidate.

    state = (colour (4,K,wh,ww), depth as stored (K,wh,ww), the geometry id that stored it
             (K,wh,ww), colour sensitivity (4,K,wh,ww), depth sensitivity (K,wh,ww),
             stencil (K,wh,ww), accumulator and its sensitivity (4,K,wh,ww)).

    Fragment order (docs/spec.md, "The fragment pipeline"): shading → texture stages → alpha test →
    stencil test → depth test → stencil op and depth write → fog → blend. Fog changes RGB only, so
    an untextured fragment is fogged with its shading (inside the derivatives of the sensitivity)
    and a textured one after its stages; the alpha test sees the same alpha either way.
    """
    abc, lz, lw = setup
    off = env["offsets"] * t["delta"]                  # (K, 2) sample moves of the candidates
    ox, oy = off[:, 0, None, None], off[:, 1, None, None]
    X, Y = xs[None, :], ys[:, None]
    frag = _coverage(env, t, abc, lz, lw, X, Y, ox, oy)

    def draw(state):
        color, dq, gid, sens_c, sens_d, sten, acc, sens_a = state
        # values and forward-mode derivatives along the tangent directions at once
        shading = partial(_window_shading, env, t, X, Y, ox, oy, with_bump=with_bump, with_env=with_env)
        primals = (t["V"], t["attrs"], t["z"])
        (col, depth, zeye, spec), (tcol, tdepth, tzeye, tspec) = jax.vmap(
            lambda dV, dA, dZ: jax.jvp(shading, primals, (dV, dA, dZ)), out_axes=(None, 0)
        )(*_tangents(env, t, with_bump))
        col = jnp.moveaxis(col[env["variant"]], 0, 1)                   # (4, K, wh, ww)
        scol = jnp.moveaxis(jnp.sum(jnp.abs(tcol), axis=0)[env["variant"]], 0, 1)
        if plan:                                   # texture stages, then fog (docs/spec.md)
            col, scol = lax.cond(t["tplan"][0] >= 0,
                                 partial(_texture_and_fog, env, t, plan, X, Y, (col, scol),
                                         (zeye, tzeye), (spec, tspec)),
                                 lambda: (col, scol))
        sdepth = jnp.sum(jnp.abs(tdepth), axis=0)
        dq_in = _quantize(env, depth)
        step = lax.cond(env["depth_code"] == 3,
                        lambda: quantize.ulp32(jnp, jnp.maximum(dq_in, dq)),
                        lambda: jnp.full_like(dq, env["depth_step"]))
        # z-fighting bias, except against a depth this very geometry stored (GL invariance):
        # the declared depth error, plus how far snapping and rounding may move either depth
        beta = jnp.where(gid == t["gid"], 0.0, env["beta"][:, None, None])
        margin = env["depth_ulps"] * step + sdepth + sens_d
        bk = env["beta"][:, None, None]
        # alpha test against the reference value; candidates 9 and 10 decide it with the margin
        # of an 8-bit rounding of either side (in favour of, against the fragment)
        live = frag & fragment_ops.alpha_compare(t["atf"], col[3] - t["atr"], bk * (env["alpha_margin"] + scol[3]), bk)
        s_ok = ~t["st"] | fragment_ops.compare(t["sf"], ((t["sref"] & t["srm"]) - (sten & t["srm"])) * 1.0, 0.0, 0.0)
        z_ok = ~t["test"] | _depth_pass(t["func"], dq_in - dq, beta * margin, beta)
        ok = live & s_ok & z_ok
        op = jnp.where(~s_ok, t["sops"][0], jnp.where(~z_ok, t["sops"][1], t["sops"][2]))
        new_s = fragment_ops.stencil_op(op, sten, t["sref"])
        sten = jnp.where(live & t["st"], (sten & (255 - t["swm"])) | (new_s & t["swm"]), sten)
        wr = ok & t["write"]

        def blended():
            D = fragment_ops.stored(color, env["rgba8"])
            out, ws, wd = fragment_ops.blend(col, D, t["bf"], t["beq"], t["bcol"])
            sD = sens_c + env["color_step"] * fragment_ops.near_rounding(color, sens_c + env["shade_err"], env["rgba8"])
            # + one step: an RGBA8 blender may round the source colour and each product to 8 bits
            # (GL 4.5 core §17.3, Blending: "precision no lower than the destination's"), docs/spec.md
            return out, ws * scol + wd * sD + env["color_step"]

        out, sout = lax.cond(t["blend"], blended, lambda: (col, scol))
        return (jnp.where(ok[None], out, color), jnp.where(wr, dq_in, dq),
                jnp.where(wr, t["gid"], gid), jnp.where(ok[None], sout, sens_c),
                jnp.where(wr, sdepth, sens_d), sten, acc, sens_a)

    return lax.cond(jnp.any(frag), draw, lambda s: s, state)


def _tangents(env, t, with_bump=False):
    """The sensitivity's tangent directions for one triangle, stacked: every vertex moved δ
    right, δ down (x_h += δ·w, y_h += δ·w), and the attributes and clip z rounded by ε; with
    bump mapping also ∂b/∂u and ∂b/∂v each moved by the finite-difference gap."""
    V, attrs, z = t["V"], t["attrs"], t["z"]
    delta, eps = env["sens_delta"], env["eps"]
    wcol = V[:, 2:3]
    zero = jnp.zeros_like(wcol)
    shift_x = jnp.concatenate([delta * wcol, zero, zero], axis=-1)
    shift_y = jnp.concatenate([zero, delta * wcol, zero], axis=-1)
    sign_a = jnp.where((jnp.arange(attrs.shape[-1]) + jnp.arange(3)[:, None]) % 2 == 0, 1.0, -1.0)
    sign_z = jnp.where(jnp.arange(3) % 2 == 0, 1.0, -1.0)
    tV = jnp.stack([shift_x, shift_y, jnp.zeros_like(V)])
    tA = jnp.stack([jnp.zeros_like(attrs), jnp.zeros_like(attrs), eps * attrs * sign_a])
    tZ = jnp.stack([jnp.zeros_like(z), jnp.zeros_like(z), eps * z * sign_z])
    if with_bump:
        # unit moves of the derivative offsets: bump.perturbed_normal scales them per sample by
        # the gap between the exact derivative and the backends' central difference
        channel = jnp.arange(attrs.shape[-1])
        tA = jnp.concatenate([tA, jnp.stack([jnp.broadcast_to(jnp.where(channel == c, 1.0, 0.0), attrs.shape)
                                             for c in (20, 21)])])
        tV = jnp.concatenate([tV, jnp.zeros((2,) + V.shape)])
        tZ = jnp.concatenate([tZ, jnp.zeros((2,) + z.shape)])
    return tV, tA, tZ


def _step(env, xs, ys, win, with_bump, with_env, plan, carry, t):
    """Fold one triangle into the tile: clear if its pass starts here, then visit only the
    aligned windows of win = (wh, ww) samples that its (δ-widened) bounding box touches."""
    wh, ww = win
    th, tw = ys.shape[0], xs.shape[0]

    def clear(state):
        color, dq, gid, sens_c, sens_d, sten, acc, sens_a = state
        cc, cd, cs = t["clear_c"], t["clear_d"], t["clear_s"]
        c = env["clear_color"]
        return (jnp.where(cc, c[:, None, None, None], color), jnp.where(cd, env["clear_dq"], dq),
                jnp.where(cd, -1, gid), jnp.where(cc, 0.0, sens_c), jnp.where(cd, 0.0, sens_d),
                jnp.where(cs, env["clear_stencil"], sten), acc, sens_a)

    def accumulate(state):
        color, dq, gid, sens_c, sens_d, sten, acc, sens_a = state
        for m in range(MAX_ACCUM_OPS):
            color, sens_c, acc, sens_a = fragment_ops.accum(t["acc_op"][m], t["acc_val"][m], color, sens_c,
                                                            acc, sens_a, env["rgba8"], env["color_step"])
        return color, dq, gid, sens_c, sens_d, sten, acc, sens_a

    carry = lax.cond(t["clear_c"] | t["clear_d"] | t["clear_s"], clear, lambda s: s, carry)
    carry = lax.cond(jnp.any(t["acc_op"] > 0), accumulate, lambda s: s, carry)
    setup = _edge_setup(t)

    # sample index range of the bounding box: x = (x0 + i + ½)/k  ⇒  i = x·k − ½ − x0
    pad = env["sens_delta"] + 1e-9
    k = env["k"]
    lo_x = jnp.clip(jnp.ceil((t["bbox"][0] - pad) * k - 0.5 - env["x0"]), 0, tw - 1)
    hi_x = jnp.clip(jnp.floor((t["bbox"][1] + pad) * k - 0.5 - env["x0"]), -1, tw - 1)
    lo_y = jnp.clip(jnp.ceil((t["bbox"][2] - pad) * k - 0.5 - env["y0"]), 0, th - 1)
    hi_y = jnp.clip(jnp.floor((t["bbox"][3] + pad) * k - 0.5 - env["y0"]), -1, th - 1)
    wx0, wx1 = (lo_x // ww).astype(jnp.int32), (hi_x // ww).astype(jnp.int32)
    wy0, wy1 = (lo_y // wh).astype(jnp.int32), (hi_y // wh).astype(jnp.int32)
    nx = jnp.maximum(wx1 - wx0 + 1, 0)
    ny = jnp.maximum(wy1 - wy0 + 1, 0)
    n = jnp.where(t["valid"] & (hi_x >= lo_x) & (hi_y >= lo_y), nx * ny, 0)

    def visit(i, state):
        oy = ((wy0 + i // jnp.maximum(nx, 1)) * wh).astype(jnp.int32)
        ox = ((wx0 + i % jnp.maximum(nx, 1)) * ww).astype(jnp.int32)
        z0 = jnp.int32(0)
        part = tuple(lax.dynamic_slice(a, (z0,) * (a.ndim - 2) + (oy, ox), a.shape[:-2] + (wh, ww))
                     for a in state)
        part = _fold_window(env, t, setup, lax.dynamic_slice(xs, (ox,), (ww,)),
                            lax.dynamic_slice(ys, (oy,), (wh,)), part, with_bump, with_env, plan)
        return tuple(lax.dynamic_update_slice(a, p, (z0,) * (a.ndim - 2) + (oy, ox))
                     for a, p in zip(state, part))

    return lax.fori_loop(0, n, visit, carry), None


def _quantize(env, d):
    """The depth format's rounding, only the branch of this target's format."""
    return lax.switch(env["depth_code"], [
        lambda: jnp.clip(d, 0.0, 1.0),
        lambda: quantize.quantize_depth(jnp, d, 1),
        lambda: quantize.quantize_depth(jnp, d, 2),
        lambda: quantize.quantize_depth(jnp, d, 3),
    ])


def _samples(env, th, tw):
    """Window coordinates of the tile's sample columns and rows: (sample index + ½)/k, which is
    i + (a + ½)/k for pixel i and subsample a."""
    xs = (env["x0"] + jnp.arange(tw, dtype=jnp.float64) + 0.5) / env["k"]
    ys = (env["y0"] + jnp.arange(th, dtype=jnp.float64) + 0.5) / env["k"]
    return xs, ys


WINDOW = 8


# XLA's newer CPU fusion emitters cost a fifth to a third more compile time per textured program
# and win nothing at its run time (measured; images bit-identical, the exactness sample
# unchanged), so textured programs compile without them. An untextured program keeps them: without
# them a 512²/2,000-triangle lit scene ran 1.8× slower (25.5 s against 13.9 s warm).
# LLVM's optimiser is kept: without it (xla_backend_optimization_level 0) programs compile 2.8×
# faster but run 2–4× slower and round differently (a depth tolerance moved by 1.5e-12).
_STATIC = ("th", "tw", "with_bump", "with_env", "plan")
_OPTIONS = {"xla_cpu_use_fusion_emitters": False}


def tile_program(tri, env, th, tw, with_bump=False, with_env=False, plan=()):
    """Render one th×tw tile of samples for every candidate (`_tile_body`), compiled once per
    structure."""
    program = _textured_program if plan else _program
    return program(tri, env, th=th, tw=tw, with_bump=with_bump, with_env=with_env, plan=plan)


def cached_programs() -> int:
    """How many compiled tile programs this process holds."""
    return _program._cache_size() + _textured_program._cache_size()


def _tile_body(tri, env, th, tw, with_bump=False, with_env=False, plan=()):
    """Render one th×tw tile of samples for every candidate.

    th and tw must be multiples of min(WINDOW, th) and min(WINDOW, tw). Returns colour
    (4,K,th,tw), depth as stored (K,th,tw), and the sensitivities (4,th,tw) and (th,tw): the
    sum over the tangent directions of |derivative| of the unquantised colour and depth of
    the fragment each candidate kept, the largest over the candidates (a backend may match any
    candidate, and each moves with the snap as the ideal does); and the ideal's stencil (th,tw).
    """
    _TRACES[0] += 1
    xs, ys = _samples(env, th, tw)
    win = (min(WINDOW, th), min(WINDOW, tw))
    K = env["offsets"].shape[0]
    clear = env["clear_color"]
    init = (jnp.broadcast_to(clear[:, None, None, None], (4, K, th, tw)),
            jnp.full((K, th, tw), env["clear_dq"]), jnp.full((K, th, tw), -1, dtype=jnp.int32),
            jnp.zeros((4, K, th, tw)), jnp.zeros((K, th, tw)),
            jnp.full((K, th, tw), env["clear_stencil"], dtype=jnp.int32),
            jnp.zeros((4, K, th, tw)), jnp.zeros((4, K, th, tw)))
    (color, dq, _, sens_c, sens_d, sten, _, _), _ = lax.scan(
        partial(_step, env, xs, ys, win, with_bump, with_env, plan), init, tri)
    return color, dq, jnp.max(sens_c, axis=1), jnp.max(sens_d, axis=0), sten[0]


_program = jax.jit(_tile_body, static_argnames=_STATIC)
_textured_program = jax.jit(_tile_body, static_argnames=_STATIC, compiler_options=_OPTIONS)
