"""Texturing in the reference (spec "Texturing"), inside the per-sample kernel: each textured
fragment's perspective-correct coordinates and their exact footprint, the stages' lookups and
combines, and the colour range the backend's declared texture precision implies — in jitted
JAX, after shading and before the alpha test (docs/spec.md, "The fragment pipeline").

Setup (numpy, per draw): `Plan` collects the distinct (texture, sampler, combine) entries of a
scene and groups those of one static description (kind, filter footprint, table shapes): each
group's description is part of the compiled program's key, and its members' tables (levels,
sizes, summed-area table, pattern, combine op) travel stacked as arguments, so a scene of five
2×2 textures compiles one lookup, not five. Each triangle row carries its stages' group and
member, the inverse of its clip-space (X, Y, W) rows and its stages' vertex coordinates. In the
kernel (raster.py) `apply` evaluates the stages at a window of samples, one loop over the slots.

Tolerance follows dEQP's texture lookup verifier: every lookup is repeated over the ranges the
declared precision allows — derivatives from any of the four 2×2-quad differences (when the
backend declares 'quad'), the LOD ± 2^-lod_bits (+ the blend-weight rounding), each coordinate ±
2^-uv_subtexel_bits texel (+ the weight rounding and the vertex snap's move) — and the colour may
lie anywhere between the extremes found, widened by the first-order bound of `jax.jvp` of the
lookup along each coordinate and the LOD (a kink inside the range, procedural textures). Stages
combine the ranges by interval arithmetic at the corners (every combine op is multilinear),
starting from the shaded colour ± its sensitivity.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from conformance.contract.precision import Precision
from conformance.contract.texture import COMBINE_OPS, MAX_STAGES, Sampler, TextureStage

from . import gl_texture
from . import jaxconfig  # noqa: F401
from . import texture_sampling as ts
from . import transform

COORD_FLOAT_ERROR = 2.0 ** -20      # relative float32 error of an interpolated coordinate (procedural)
FIELDS = ("tplan", "tmem", "tminv", "tcv")
SLOTS = MAX_STAGES + 1              # the stages, after the program's own texture stage
COMBINES = COMBINE_OPS + ("seed",)  # a stage's combine op, as an index (the program's is `seed`)


# ---------------------------------------------------------------- setup (numpy)

@dataclass(frozen=True)
class PrecisionKey:
    """The declared texture precision, static under `jit` (it decides which ranges exist)."""
    derivative: str
    latitude: str
    lod_bits: int
    uv_subtexel_bits: int
    filter_weight_bits: int

    @classmethod
    def of(cls, p: Precision) -> "PrecisionKey":
        return cls(p.derivative, p.texture_latitude, p.lod_bits, p.uv_subtexel_bits, p.filter_weight_bits)


class Plan:
    """The distinct stage entries (Prepared texture + sampler, combine op) of one scene, grouped
    by static description (`Prepared.key()` and the coordinate count) in first-use order;
    `static()` keys the compiled program, `tables()` feeds it."""

    def __init__(self, scene, precision: Precision):
        self.scene, self.precision = scene, PrecisionKey.of(precision)
        self.groups, self.members, self._index = [], [], {}    # members[g]: [(Prepared, combine)]

    @property
    def entries(self) -> int:
        return len(self._index)

    def index(self, stage) -> tuple[int, int]:
        """The (group, member) of a stage's entry."""
        name = stage.sampler.texture
        texture = self.scene.texture(name)
        smp = stage.sampler
        found = (name, smp.min_filter, smp.mag_filter, smp.mip_filter, tuple(smp.wrap), smp.max_anisotropy,
                 smp.footprint, stage.combine)
        if found not in self._index:
            if stage.combine == "seed":            # the program's chain is always generated
                texture = replace(texture, mipmaps="auto")
            prep = ts.Prepared(texture, stage.sampler)
            key = (prep.key(), 2 if texture.kind == "2d" else 3)     # a cube stage reads a direction
            if key not in self.groups:
                self.groups.append(key)
                self.members.append([])
            g = self.groups.index(key)
            self._index[found] = (g, len(self.members[g]))
            self.members[g].append((prep, COMBINES.index(stage.combine)))
        return self._index[found]

    def static(self) -> tuple:
        return (self.precision, tuple(self.groups)) if self.groups else ()

    def tables(self) -> tuple:
        """Each group's tables stacked over its members (padded to 1, 2, 4, … by repeating the
        last, so a scene with one more texture of a kind seldom needs a new program), the
        combine op among them (data: one program serves every op)."""
        out = []
        for members in self.members:
            padded = members + members[-1:] * (_member_bucket(len(members)) - len(members))
            stacked = {n: np.stack([p.tables()[n] for p, _ in padded]) for n in padded[0][0].names}
            out.append(dict(stacked, combine=np.array([c for _, c in padded], np.int32)))
        return tuple(out)


def _member_bucket(n: int) -> int:
    return 1 << (n - 1).bit_length()


def empty(n: int) -> dict:
    return {"tplan": np.full((n, SLOTS), -1, np.int32), "tmem": np.zeros((n, SLOTS), np.int32),
            "tminv": np.zeros((n, 3, 3)),
            "tcv": np.zeros((n, SLOTS, 3, 3))}


def program_stage(draw) -> TextureStage:
    """The lecture's program reads its texture like a stage (docs/spec.md, "The lecture's
    program"): trilinear, the chain box-filtered from level 0, clamped to the edge, at the
    interpolated uvs; its own combine, `seed`: rgb = clamp(T.rgb·Diff + Spec), alpha = T.a."""
    clamp = ("clamp", "clamp", "clamp")
    smp = Sampler(texture=draw.program.texture, min_filter="linear", mag_filter="linear",
                  mip_filter="linear", wrap=clamp)
    return TextureStage(sampler=smp, coords="uv", combine="seed")


def fill(rows: dict, plan: Plan, pas, draw, tri: np.ndarray) -> None:
    """Write one draw's stages into its rows: plan group and member, inverse clip rows, vertex
    coords."""
    stages = ((program_stage(draw),) if draw.program is not None else ()) + tuple(draw.stages)
    if not stages:
        return
    clip = _clip(plan.scene, pas, draw)[tri]                          # (n, 3, 4)
    rows["tminv"][:] = [_inverse_rows(c) for c in clip]
    for slot, stage in enumerate(stages):
        rows["tplan"][:, slot], rows["tmem"][:, slot] = plan.index(stage)
        cv = _stage_vertex_coords(plan.scene, pas, draw, stage)[tri]   # (n, 3, m)
        rows["tcv"][:, slot, :, :cv.shape[2]] = cv


def _stage_vertex_coords(scene, pas, draw, stage):
    """Per-vertex coordinates (N, n) of a stage: the source moved by the stage's transform."""
    mesh = draw.mesh
    if stage.coords == "uv":
        src = np.asarray(mesh.uvs, dtype=np.float64)
    elif stage.coords == "uvw":
        src = np.asarray(mesh.uvw, dtype=np.float64)
    elif stage.coords == "object":
        src = np.asarray(mesh.positions, dtype=np.float64)[:, :3]
    else:
        world_view = transform.world_matrix(scene, draw) @ np.asarray(pas.view, dtype=np.float64)
        src = transform.cartesian(transform.homogeneous(mesh.positions) @ world_view)
    rows = np.concatenate([src, np.zeros((src.shape[0], 3 - src.shape[1])), np.ones((src.shape[0], 1))], axis=1)
    moved = rows @ np.asarray(stage.transform, dtype=np.float64)
    n = 2 if scene.texture(stage.sampler.texture).kind == "2d" else 3
    return moved[:, :n]


def _clip(scene, pas, draw):
    wv = transform.world_matrix(scene, draw) @ np.asarray(pas.view, dtype=np.float64)
    with np.errstate(all="ignore"):
        return transform.homogeneous(draw.mesh.positions) @ wv @ np.asarray(pas.projection, dtype=np.float64)


def _inverse_rows(clip_tri: np.ndarray) -> np.ndarray:
    """(3, 3) inverse of the rows (X, Y, W): (x_ndc, y_ndc, 1)·M⁻¹ ∝ perspective-correct weights."""
    m = clip_tri[:, [0, 1, 3]]
    if not np.all(np.isfinite(m)):
        return np.zeros((3, 3))                  # an invalid triangle: never drawn
    with np.errstate(all="ignore"):
        try:
            inv = np.linalg.inv(m)
        except np.linalg.LinAlgError:
            inv = np.linalg.pinv(m)
    return inv if np.all(np.isfinite(inv)) else np.linalg.pinv(m)


# ---------------------------------------------------------------- coordinates and footprints

def _coords_at(xp, xy, minv, cverts, size):
    """Coordinates at window xy (P, 2) of triangles (P, 3, 3 inverse rows; P, 3, n vertex coords)."""
    w, h = size[0], size[1]
    ndc = xp.stack([2.0 * xy[:, 0] / w - 1.0, 1.0 - 2.0 * xy[:, 1] / h, xp.ones_like(xy[:, 0])], axis=1)
    b = xp.einsum("pi,pij->pj", ndc, minv)
    lam = b / xp.sum(b, axis=1, keepdims=True)
    # c0 + λ1 (c1 − c0) + λ2 (c2 − c0): a coordinate all three vertices share comes out exactly
    # (a solid texture's face at 1.0 stays on its texel boundary, not a rounding either side)
    c0 = cverts[:, 0]
    return c0 + lam[:, 1:2] * (cverts[:, 1] - c0) + lam[:, 2:3] * (cverts[:, 2] - c0)


def _footprint(xy, minv, cverts, size):
    """Coordinates (P, n) and their exact Jacobian (P, n, 2) with respect to window (x, y)."""
    def one(p, m, c):
        return _coords_at(jnp, p[None], m[None], c[None], size)[0]
    return _coords_at(jnp, xy, minv, cverts, size), jax.vmap(jax.jacfwd(one))(xy, minv, cverts)


@jax.jit
def footprint(xy, minv, cverts, size):
    """`_footprint` for P points of P triangles (tests and tools; the kernel inlines it)."""
    return _footprint(xy, minv, cverts, jnp.asarray(size, dtype=jnp.float64))


def quad_jacobians(xy, minv, cverts, size, k):
    """The four Jacobians (per sample step) a 2×2-quad backend may use: x difference from the
    quad's top or bottom row, y difference from its left or right column (coarse and fine
    derivatives both); quads of samples of the k×k-supersampled grid."""
    x0 = jnp.floor(xy[:, 0] * k / 2.0) * 2.0 + 0.5
    y0 = jnp.floor(xy[:, 1] * k / 2.0) * 2.0 + 0.5
    at = lambda dx, dy: _coords_at(jnp, jnp.stack([(x0 + dx) / k, (y0 + dy) / k], axis=1),  # noqa: E731
                                   minv, cverts, size)
    c00, c10, c01, c11 = at(0, 0), at(1, 0), at(0, 1), at(1, 1)
    return [jnp.stack([ddx, ddy], axis=2) for ddx in (c10 - c00, c11 - c01) for ddy in (c01 - c00, c11 - c10)]


# ---------------------------------------------------------------- one stage, with its range

def _variants(prep, coords, delta, jacobians, below, above, dlod, width):
    """The ideal lookup and the range's, batched (the ideal first): every Jacobian × LOD bias (the range's ends and the whole
    LODs inside it) × coordinate corner (a cube lookup's face column stays)."""
    P, n = coords.shape[0], prep.dims
    cs, js, bs = [coords], [jacobians[0]], [jnp.zeros(P)]     # the ideal lookup first
    for Jv in jacobians:
        biases = _lod_biases(_texel(prep, Jv), below, above, width) if dlod else (jnp.zeros(P),)
        for bias in biases:
            for corner in range(1 << n):
                signs = np.array([1.0 if (corner >> k) & 1 else -1.0 for k in range(n)]
                                 + [0.0] * (coords.shape[1] - n))
                cs.append(coords + signs[None, :] * jnp.pad(delta, ((0, 0), (0, coords.shape[1] - n))))
                js.append(Jv)
                bs.append(bias)
    out = ts.lookup(jnp, prep, jnp.concatenate(cs), jnp.concatenate(js), jnp.concatenate(bs))
    return out.reshape(len(cs), P, 4)


def stage_range(prep, coords, J, quad_Js, snap_delta, prec: PrecisionKey):
    """Ideal lookup (P, 4) and the lowest / highest colour (P, 4) the declared precision allows."""
    P, n = coords.shape[0], prep.dims
    sizes = None if prep.texture.procedural else prep.sizes[0].astype(jnp.float64)
    weight = 2.0 ** -prec.filter_weight_bits
    moved = snap_delta * (jnp.abs(J[:, :, 0]) + jnp.abs(J[:, :, 1]))           # (P, n) vertex snap
    if prep.texture.procedural:
        delta = moved + COORD_FLOAT_ERROR * (1.0 + jnp.abs(coords))      # (never a cube)
        dlod = 0.0
    else:
        delta = moved + (2.0 ** -prec.uv_subtexel_bits + weight) / sizes[None, :]
        dlod = 2.0 ** -prec.lod_bits + weight
    matters = prep.sampler.matters
    if not matters:
        dlod = 0.0
    jacobians = [J] + (list(quad_Js) if prec.derivative == "quad" and matters else [])
    gl = prec.latitude == "gl" and matters
    below, above = jnp.full(P, dlod), jnp.full(P, dlod)
    if gl:                                     # OpenGL 4.5 §8.14: ρ's approximation bounds
        lo_rho, hi_rho = _gl_rho_bounds(J * sizes[None, :, None])
        exact_rho = _rho(J * sizes[None, :, None])
        below = below + jnp.log2(exact_rho / lo_rho)
        above = above + jnp.log2(hi_rho / exact_rho)
    # ρ's approximation is at most √n below and n times above the exact one: 1.5·log2(n) octaves
    width = 2.0 * dlod + (1.5 * np.log2(n) if gl else 0.0)
    looked = _variants(prep, coords, delta, jacobians, below, above, dlod, width)
    ideal, lo, hi = looked[0], looked.min(axis=0), looked.max(axis=0)
    smp = prep.sampler
    if gl and smp.taps > 1 and smp.footprint == "mip":
        # ARB/EXT_texture_filter_anisotropic leave the method open: any weighted average of
        # the texels the footprint and the LOD bounds reach (reference/gl_texture.py)
        for Jv in jacobians:
            h_lo, h_hi = gl_texture.hull(prep, coords, Jv, delta, dlod)
            lo, hi = jnp.minimum(lo, h_lo), jnp.maximum(hi, h_hi)
    if not prep.texture.procedural:
        lo, hi = _generated_steps(prep, J, sizes, dlod, prec, lo, hi)
    if prep.texture.procedural:
        linear = _first_order(prep, coords, J, delta, dlod)
        lo, hi = jnp.minimum(lo, ideal - linear), jnp.maximum(hi, ideal + linear)
    return ideal, lo, hi


def _generated_steps(prep, J, sizes, dlod, prec, lo, hi):
    """Box-reduced levels are rounded to the texel format, ties as the implementation likes:
    one step either way wherever a generated level (auto mips, ripmaps: `prep.generated`) can
    contribute (the footprint > 1 texel)."""
    rho = jnp.max(jnp.abs(J) * sizes[None, :, None], axis=(1, 2)) * 2.0 ** dlod
    steps = 1.0
    if prec.latitude == "gl":
        # glGenerateMipmap's filter is the implementation's: a texel k levels up may be
        # k steps off (a recursive reduction's roundings accumulate)
        steps = jnp.maximum(1.0, jnp.ceil(jnp.log2(jnp.maximum(rho, 1.0)) + 1.0))[:, None]
    step = jnp.where(((rho > 1.0) & prep.generated)[:, None], steps / 255.0, 0.0)
    return lo - step, hi + step


def _texel(prep, J):
    return J * prep.sizes[0].astype(jnp.float64)[None, :, None]


def _lod_biases(jt, below, above, width):
    """LOD biases to try: the range's two ends and every whole LOD inside it, where the colour of
    a mip chain may peak (a level's own colour, the blend's kink; the level mip nearest picks).
    `width` bounds the range's width statically, so a fixed number of whole LODs covers it; the
    ones past its end repeat the lower end."""
    lam = jnp.log2(jnp.maximum(_rho(jt), 1e-300))
    lo, hi = lam - below, lam + above
    first = jnp.floor(lo) + 1.0
    out = [-below, above]
    for j in range(int(np.ceil(width)) + 1):
        k = first + j
        out.append(jnp.where(k < hi, k - lam, -below))
    return out


def _rho(jt):
    """OpenGL's exact ρ: the longer of the Jacobian's two columns (texels)."""
    return jnp.maximum(jnp.sqrt(jnp.sum(jt[:, :, 0] ** 2, axis=1)), jnp.sqrt(jnp.sum(jt[:, :, 1] ** 2, axis=1)))


def _gl_rho_bounds(jt):
    """OpenGL's approximation of ρ (1.1 §3.8.1, 4.5 §8.14; dEQP's computeLodBoundsFromDerivates
    transcribes it): with m_u = max(|∂u/∂x|, |∂u/∂y|), m_v, m_w likewise, any f with
    max(m_u, m_v, m_w) ≤ f ≤ m_u + m_v + m_w; the bounds of that ρ."""
    m = jnp.abs(jt).max(axis=2)                                  # (P, n): m_u, m_v[, m_w]
    return jnp.maximum(m.max(axis=1), 1e-300), jnp.maximum(m.sum(axis=1), 1e-300)


def _first_order(prep, coords, J, delta, dlod):
    """Σ_k |∂colour/∂coord_k|·δ_k + |∂colour/∂LOD|·δλ by forward-mode derivatives (jax.jvp)."""
    P, n = coords.shape
    f = lambda c, b: ts.lookup(jnp, prep, c, J, b)  # noqa: E731
    total = jnp.zeros((P, 4))
    zero_c, zero_b = jnp.zeros_like(coords), jnp.zeros(P)
    for k in range(n):
        tangent = zero_c.at[:, k].set(delta[:, k])
        total += jnp.abs(jax.jvp(f, (coords, zero_b), (tangent, zero_b))[1])
    if dlod:
        total += jnp.abs(jax.jvp(f, (coords, zero_b), (zero_c, jnp.full(P, dlod)))[1])
    return total


def _combine(op, c, t, spec):
    """One stage's combine (texture_sampling.combine), or the program's `seed`; `op` an index
    into COMBINES (data: every op is computed, one kept)."""
    seed = jnp.concatenate([jnp.clip(t[:, :3] * c[:, :3] + spec, 0.0, 1.0), t[:, 3:4]], axis=1)
    outs = [ts.combine(jnp, name, c, t) for name in COMBINES[:-1]] + [seed]
    return jnp.select([op == k for k in range(len(COMBINES))], outs)


def _combine_range(op, c, c_lo, c_hi, t, t_lo, t_hi, spec):
    """Ideal and range of one combine: the extremes of a multilinear op lie at the corners of
    the colour's, the texel's rgb, the texel's alpha (and for `seed` the Spec's) intervals, all
    sixteen evaluated at once (spec = the program's Spec and its lowest and highest value)."""
    ideal = _combine(op, c, t, spec[0])
    bits = np.array([[(i >> k) & 1 for k in range(4)] for i in range(16)], dtype=bool)   # (16, 4)
    pick = lambda k, a, b: jnp.where(bits[:, k, None, None], b[None], a[None])           # noqa: E731
    cc, trgb, ta, sp = pick(0, c_lo, c_hi), pick(1, t_lo, t_hi), pick(2, t_lo, t_hi), pick(3, spec[1], spec[2])
    tt = jnp.concatenate([trgb[..., :3], ta[..., 3:4]], axis=-1)
    flat = lambda a: a.reshape((-1, a.shape[-1]))                                         # noqa: E731
    v = _combine(op, flat(cc), flat(tt), flat(sp)).reshape(cc.shape)
    return ideal, jnp.minimum(ideal, v.min(axis=0)), jnp.maximum(ideal, v.max(axis=0))


# ---------------------------------------------------------------- in the kernel

def _stage(group, prec, tables, env, t, xy, K, spec, slot, carry):
    """One stage at the window's samples xy (P, 2): lookup range, then the combine range of
    the colour so far (K·P, 4 per candidate) with it. tables: the group's, stacked over its
    members; the row's member for this slot picks its own."""
    key, n = group
    tables = {name: a[t["tmem"][slot]] for name, a in tables.items()}
    prep = ts.Prepared.bound(key, tables)
    op = tables["combine"]
    size, k = env["size"], env["k"]
    P = xy.shape[0]
    minv = jnp.broadcast_to(t["tminv"], (P, 3, 3))
    cv = jnp.broadcast_to(t["tcv"][slot][:, :n], (P, 3, n))
    coords, J = _footprint(xy, minv, cv, size)
    J = J / k                                  # per sample step of the k×k grid
    quads = quad_jacobians(xy, minv, cv, size, k)
    if prep.texture.kind == "cube":            # the direction's face, (s, t) and footprint there
        coords, (J, *quads) = ts.cube_face(coords, [J, *quads])
    tex = stage_range(prep, coords, J, quads, env["sens_delta"], prec)
    tex = [jnp.tile(a, (K, 1)) for a in tex]   # the same lookup for every candidate
    return _combine_range(op, *carry, *tex, spec)


def apply(env, t, plan, X, Y, col, scol, spec, sspec):
    """The draw's texture stages at one window of samples, every candidate: col and scol
    (4, K, wh, ww), the shaded colour and its sensitivity, become the textured colour and
    its spread (the largest distance from it to either end of its range). spec and sspec
    (3, wh, ww): the program's interpolated Spec and its sensitivity (its `seed` stage).
    One loop over the slots, one lookup per group: the program's size does not grow with
    the stages a draw chains or the textures a scene uses."""
    prec, groups = plan
    K, wh, ww = col.shape[1:]
    xy = jnp.stack([jnp.broadcast_to(X, (wh, ww)), jnp.broadcast_to(Y, (wh, ww))], axis=-1).reshape(-1, 2)
    flat = lambda a: jnp.moveaxis(a, 0, -1).reshape(-1, a.shape[0])     # noqa: E731  (K·P, channels)
    spec = [jnp.tile(flat(a), (K, 1)) for a in (spec, jnp.clip(spec - sspec, 0.0, 1.0),
                                                 jnp.clip(spec + sspec, 0.0, 1.0))]
    c = flat(col)
    s = flat(jnp.broadcast_to(jnp.max(scol, axis=1, keepdims=True), scol.shape))
    carry = (c, jnp.clip(c - s, 0.0, 1.0), jnp.clip(c + s, 0.0, 1.0))
    branches = [lambda slot, carry: carry] + [
        partial(_stage, group, prec, env["tex"][g], env, t, xy, K, spec) for g, group in enumerate(groups)]
    carry = lax.fori_loop(0, SLOTS, lambda slot, carry: lax.switch(t["tplan"][slot] + 1, branches, slot, carry),
                          carry)
    c, lo, hi = carry
    spread = jnp.maximum(hi - c, c - lo)
    back = lambda a: jnp.moveaxis(a.reshape(K, wh, ww, 4), -1, 0)       # noqa: E731
    return back(c), back(spread)
