"""Triangle setup: the scene's draws, in submission order, as one table of triangles.

Each row carries what the per-sample stage needs: the three vertices as rows of a 3×3 matrix V
for homogeneous (2DH) edge functions, their exact edge coefficients, interpolation weights,
clip-space z, the interpolated attributes (RGBA, view-space normal, view-space position, and
the RGBA of the two terminator variants of vertex lighting, see lighting.shade), the
material, the pass's lights, the draw's state and a geometry id (same vertices through the
same matrices: GL's invariance rule).

Two forms of V, with the same coverage and the same interpolation:
* 2D: all w > 0 and the window coordinates are moderate: rows (X, Y, 1), weights q = 1/w.
  Coverage is then decided on window coordinates themselves, so edges through vertices that
  lie on a subpixel grid are evaluated exactly and the top-left rule is decided exactly.
* 2DH: otherwise (a vertex at or behind the eye, or huge coordinates): rows
  s·(x_h, y_h, w) with x_h = (x+w)/2·W, y_h = (w−y)/2·H and s > 0 normalising each row,
  weights q = s. No division by w anywhere; samples where the plane lies behind the eye come
  out with negative edge functions and are never covered.
In both, with E_i the edge function of the edge opposite vertex i, u_i = q_i·E_i/det(V) are
the homogeneous barycentrics: Σu = 1/w, Σu·z = z_ndc (both linear in window space), and
u/Σu are the perspective-correct weights.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from conformance.contract.advanced import HEIGHTS, SURFACES
from conformance.contract.precision import Precision
from conformance.contract.scene import CULL_MODES, DEPTH_FUNCS, Scene

from . import bump, envmap, fragment_rows, lighting, texture, transform
from .assembly import triangle_indices

SHADE_INTERP, SHADE_FLAT, SHADE_PHONG, SHADE_BUMP, SHADE_ENV, SHADE_SEED = 0, 1, 2, 3, 4, 5
N_ATTR = 22                     # RGBA, normal (3), position (3), RGBA more / less highlight,
                                # bump (u, v), bump derivative offsets (2, zero: tangent inputs)
MAX_2D_COORD = 2.0 ** 40        # beyond this many pixels the 2DH form is better conditioned
GRID_NOISE = 2.0 ** -32         # float64 noise below this (relative) is snapped to the grid

FIELDS = ("V", "cr", "det", "q", "z", "attrs", "mat", "lkind", "lvec", "lcol", "nl", "shade",
          "valid", "cull", "test", "func", "write", "delta", "clear_c", "clear_d", "bbox", "gid",
          "nl_eps", "bump", "env") + fragment_rows.FIELDS + texture.FIELDS


@dataclass
class SnapModel:
    """What the declared precision says about the backend's window-space vertices.

    delta: how far (pixels) a snapped vertex may be from the exact one: half a subpixel step,
        a sixteenth more, plus the float error of the vertex stage relative to the window.
    grid: the subpixel step; exact_ok: whether the float error is small enough that a vertex
        exactly on the grid is certainly snapped onto itself.
    nl_eps: how far a backend's N·L may be off at a vertex (float error of the normal matrix,
        the normalisations and the dot product), for the terminator variants of the lighting.
    """
    delta: float
    grid: float
    float_error: float
    exact_ok: bool
    nl_eps: float
    roundoff: float = 0.0       # 2^-vertex_mantissa_bits: the backend's relative float error

    @classmethod
    def from_precision(cls, precision: Precision, width: int, height: int) -> "SnapModel":
        grid = 2.0 ** -precision.subpixel_bits
        float_error = 2.0 ** -precision.vertex_mantissa_bits * 8.0 * max(width, height)
        delta = 0.5 * grid * (1.0 + 1.0 / 16.0) + float_error
        return cls(delta=delta, grid=grid, float_error=float_error, exact_ok=float_error < 0.45 * grid,
                   nl_eps=64.0 * 2.0 ** -precision.vertex_mantissa_bits,
                   roundoff=2.0 ** -precision.vertex_mantissa_bits)


def _cross_rows(V):
    """Row i = V[i+1] × V[i+2] (indices mod 3), elementwise so no fused multiply-add is used:
    the edge shared by two triangles then has exactly opposite coefficients in both."""
    a = np.roll(V, -1, axis=-2)
    b = np.roll(V, -2, axis=-2)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def window_rows(clip: np.ndarray, width: int, height: int, snap: SnapModel):
    """(T,3,4) clip-space vertices → V (T,3,3), q (T,3), exact (T,), bbox (T,4) in pixels.

    `exact` marks triangles the backend cannot move: all vertices inside the clip volume (so
    nobody clips them) and on the subpixel grid (so snapping is the identity).
    """
    x, y, z, w = (clip[..., i] for i in range(4))
    with np.errstate(all="ignore"):
        positive = np.all(w > 0, axis=1)
        ws = np.where(w > 0, w, 1.0)
        X = (x / ws + 1.0) * 0.5 * width
        Y = (1.0 - y / ws) * 0.5 * height
        zn = z / ws
    moderate = np.all(np.isfinite(X) & np.isfinite(Y)
                      & (np.abs(X) < MAX_2D_COORD) & (np.abs(Y) < MAX_2D_COORD), axis=1)
    two_d = positive & moderate

    def to_grid(c):
        g = np.round(c / snap.grid) * snap.grid
        near = np.abs(c - g) <= GRID_NOISE * np.maximum(1.0, np.abs(c))
        return np.where(near, g, c), near

    X, gx = to_grid(np.where(two_d[:, None], X, 0.0))
    Y, gy = to_grid(np.where(two_d[:, None], Y, 0.0))
    tiny = 1e-12
    inside = np.all((X >= -tiny) & (X <= width + tiny) & (Y >= -tiny) & (Y <= height + tiny)
                    & (zn >= -tiny) & (zn <= 1.0 + tiny), axis=1)
    exact = two_d & inside & np.all(gx & gy, axis=1) & snap.exact_ok

    # 2DH rows, each scaled to max-abs 1 (positive factor: same coverage, weights compensate)
    xh = (x + w) * (0.5 * width)
    yh = (w - y) * (0.5 * height)
    H = np.stack([xh, yh, w], axis=-1)
    scale = np.max(np.abs(H), axis=-1)
    with np.errstate(all="ignore"):
        s = np.where(scale > 0, 1.0 / np.where(scale > 0, scale, 1.0), 1.0)
    H = H * s[..., None]

    V = np.where(two_d[:, None, None], np.stack([X, Y, np.ones_like(X)], axis=-1), H)
    with np.errstate(all="ignore"):
        q = np.where(two_d[:, None], 1.0 / ws, s)
    big = np.inf
    bbox = np.where(two_d[:, None],
                    np.stack([X.min(1), X.max(1), Y.min(1), Y.max(1)], axis=1),
                    np.array([-big, big, -big, big]))
    return V, q, exact, bbox


def _empty(n: int) -> dict:
    f8, i4, b = np.float64, np.int32, bool
    return {"V": np.zeros((n, 3, 3), f8), "cr": np.zeros((n, 3, 3), f8), "det": np.zeros(n, f8),
            "q": np.zeros((n, 3), f8), "z": np.zeros((n, 3), f8), "attrs": np.zeros((n, 3, N_ATTR), f8),
            "mat": np.zeros((n, 4), f8), "lkind": np.zeros((n, 8), i4), "lvec": np.zeros((n, 8, 3), f8),
            "lcol": np.zeros((n, 8, 3), f8), "nl": np.zeros(n, i4), "shade": np.zeros(n, i4),
            "valid": np.zeros(n, b), "cull": np.zeros(n, i4), "test": np.zeros(n, b),
            "func": np.zeros(n, i4), "write": np.zeros(n, b), "delta": np.zeros(n, f8),
            "clear_c": np.zeros(n, b), "clear_d": np.zeros(n, b), "bbox": np.zeros((n, 4), f8),
            "gid": np.full(n, -1, i4), "nl_eps": np.zeros(n, f8),
            "bump": np.zeros((n, bump.N_PARAMS), f8), "env": np.zeros((n, envmap.N_PARAMS), f8), "_key": np.full((n, 13), np.nan, f8),
            **fragment_rows.empty(n), **texture.empty(n)}


def _draw_rows(scene: Scene, pas, draw, lights, snap: SnapModel, has_depth: bool,
               chain_ids: dict, plan) -> dict | None:
    mesh = draw.mesh
    tri = triangle_indices(mesh)
    if tri.shape[0] == 0:
        return None
    target = scene.target
    view = np.asarray(pas.view, dtype=np.float64)
    proj = np.asarray(pas.projection, dtype=np.float64)
    world_view = transform.world_matrix(scene, draw) @ view
    p4 = transform.homogeneous(mesh.positions)
    with np.errstate(all="ignore"):
        p_view = p4 @ world_view
        clip = p_view @ proj
    P = transform.cartesian(p_view)
    nv = p4.shape[0]
    vc = np.asarray(mesh.colors, dtype=np.float64) if mesh.colors is not None else np.ones((nv, 4))
    C = np.asarray(draw.material.color, dtype=np.float64)[None, :] * vc
    if mesh.normals is not None:
        N = transform.normalize(np.asarray(mesh.normals, dtype=np.float64) @ transform.normal_matrix(world_view))
    else:
        N = np.zeros((nv, 3))
    kinds, vecs, cols, count = lights
    shade = SHADE_INTERP
    colours = [C, C, C]
    if draw.program is not None:
        shade = SHADE_SEED
        colours = _seed_vertex(p4, world_view, mesh, draw.material, lights)
    elif draw.shading in ("gouraud", "flat"):
        colours = lighting.vertex_colours(P, N, C, draw.material, kinds, vecs, cols, count, snap.nl_eps)
        if draw.shading == "flat":
            shade = SHADE_FLAT
    elif draw.shading == "phong":
        shade = SHADE_BUMP if draw.bump is not None else SHADE_ENV if draw.envmap is not None else SHADE_PHONG
    uv = np.zeros((nv, 2)) if mesh.uvs is None else np.asarray(mesh.uvs, dtype=np.float64)
    attrs_v = np.concatenate([colours[0], N, P, colours[1], colours[2], uv, np.zeros((nv, 2))], axis=1)

    n = tri.shape[0]
    rows = _empty(n)
    attrs = attrs_v[tri]
    if shade == SHADE_FLAT:                       # provoking vertex = last of each triangle
        for c in (slice(0, 4), slice(10, 14), slice(14, 18)):
            attrs[:, :, c] = attrs[:, 2:3, c]
    tclip = clip[tri]
    V, q, exact, bbox = window_rows(tclip, target.width, target.height, snap)
    cr = _cross_rows(V)
    det = V[:, 0, 0] * cr[:, 0, 0] + V[:, 0, 1] * cr[:, 0, 1] + V[:, 0, 2] * cr[:, 0, 2]
    z = tclip[..., 2]
    finite = (np.all(np.isfinite(V), axis=(1, 2)) & np.all(np.isfinite(cr), axis=(1, 2))
              & np.isfinite(det) & np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(z), axis=1)
              & np.all(np.isfinite(attrs), axis=(1, 2)))
    front = det < 0                               # window y is down: CCW in NDC has det < 0
    culled = (draw.state.cull == "back") & ~front | (draw.state.cull == "front") & front
    valid = finite & (det != 0) & ~culled
    clean = lambda a: np.where(np.reshape(valid, (-1,) + (1,) * (a.ndim - 1)), a, 0.0)
    rows.update(V=clean(V), cr=clean(cr), det=clean(det), q=clean(q), z=clean(z), attrs=clean(attrs),
                bbox=bbox, valid=valid, shade=np.full(n, shade, np.int32))
    m = draw.material
    rows["mat"][:] = (m.ka, m.kd, m.ks, m.shininess)
    rows["lkind"][:] = kinds
    rows["lvec"][:] = vecs
    rows["lcol"][:] = cols
    rows["nl"][:] = count
    rows["cull"][:] = CULL_MODES.index(draw.state.cull)
    test = bool(draw.state.depth_test and has_depth)
    rows["test"][:] = test
    rows["write"][:] = test and bool(draw.state.depth_write)
    rows["func"][:] = DEPTH_FUNCS.index(draw.state.depth_func)
    rows["delta"][:] = np.where(exact, 0.0, snap.delta)
    if shade == SHADE_BUMP:
        rows["bump"][:] = _bump_params(scene, draw.bump, mesh.uvs, world_view, snap)
    if shade == SHADE_ENV:
        rows["env"][:] = _env_params(scene, draw.envmap)
    fragment_rows.fill(rows, draw.state, scene.target)
    texture.fill(rows, plan, pas, draw, tri)     # the stages (the program's texture is one)
    if shade in (SHADE_PHONG, SHADE_BUMP, SHADE_ENV):
        rows["nl_eps"][:] = _nl_eps(N[tri], V, valid, snap)
    rows["_key"][:] = _geometry_key(scene, pas, draw, p4[tri], chain_ids)
    return rows


def _geometry_key(scene, pas, draw, corners, chain_ids: dict) -> np.ndarray:
    """Geometry key: the same input vertices through the same matrices. GL's invariance rule
    makes such a triangle produce the very same depths every time it is drawn, so a depth
    tie with itself is exact and not a z-fighting ambiguity. (n, 13)."""
    chain = b"".join(np.ascontiguousarray(m, dtype=np.float64).tobytes() for m in
                     [draw.model, *scene.node_matrices(draw), pas.view, pas.projection])
    key = np.empty((corners.shape[0], 13))
    key[:, 0] = chain_ids.setdefault(chain, len(chain_ids))
    key[:, 1:] = corners.reshape(corners.shape[0], 12)
    return key


def _nl_eps(tn, V, valid, snap: SnapModel) -> np.ndarray:
    """N·L at a sample moves with the snap: bound |∇N| by the normals' spread over the
    shortest edge (pixels) of the triangle."""
    spread = np.max(np.linalg.norm(tn[:, :, None] - tn[:, None, :], axis=-1), axis=(1, 2))
    Xw = np.stack([V[..., 0] / np.where(V[..., 2] != 0, V[..., 2], 1.0),
                   V[..., 1] / np.where(V[..., 2] != 0, V[..., 2], 1.0)], axis=-1)
    edges = np.linalg.norm(Xw - np.roll(Xw, 1, axis=1), axis=-1).min(axis=1)
    with np.errstate(all="ignore"):
        grad = np.where(np.isfinite(edges), spread / np.maximum(edges, 1e-3), spread)
    return np.where(valid, snap.nl_eps + snap.delta * grad, 0.0)


def _bump_params(scene, bp, uvs, world_view, snap: SnapModel) -> np.ndarray:
    """One draw's row of bump parameters (bump.N_PARAMS): the bound on the rounding of a
    backend's central difference at bump.ERROR, then the height texture's place and size."""
    a, b = (float(x) for x in bp.size)
    texture = [-1.0, 1.0, 1.0]
    if bp.texture is not None:
        tex = scene.texture(bp.texture)
        error = bump.texture_rounding_error(tex.base()[..., 0], bp.amplitude)
        texture = [[t.name for t in envmap.textures_used(scene)].index(bp.texture), *tex.size]
    else:
        error = bump.rounding_error(bp.amplitude, bp.frequency, float(np.abs(uvs).max(initial=0.0)),
                                    snap.roundoff)
    return np.array([HEIGHTS.index(bp.height), SURFACES.index(bp.surface), bp.amplitude,
                     *np.asarray(bp.frequency, dtype=np.float64), a, b,
                     *transform.normal_matrix(world_view).reshape(9), error, *texture])


SEED_EXPONENT = 8.0


def _seed_vertex(p4, world_view, mesh, material, lights):
    """The lecture's vertex shader as written (docs/spec.md, "The lecture's program"): the
    normal by the model-view 3×3 itself, L = −lightDir of the pass's first light, R normalised,
    Diff = I·k_a + I·k_d·max(0, N·L), Spec = I·k_s·max(0, R·V)^8, each clamped to [0, 1] as a
    vertex shader's colour outputs are. Returns the attribute colours: Diff (alpha 1) and Spec
    (alpha 0) in the two variant slots (the program has no terminator rule)."""
    with np.errstate(all="ignore"):
        P = transform.cartesian(p4 @ world_view)
        N = transform.normalize(np.asarray(mesh.normals, dtype=np.float64) @ world_view[:3, :3])
        L = np.asarray(lights[1][0], dtype=np.float64)
        I = np.asarray(lights[2][0], dtype=np.float64)
        nl = N @ L
        R = transform.normalize(2.0 * nl[:, None] * N - L[None])
        V = -transform.normalize(P)
        rv = np.maximum(np.sum(R * V, axis=1), 0.0)
        diff = np.clip(I * material.ka + I * material.kd * np.maximum(nl, 0.0)[:, None], 0.0, 1.0)
        spec = np.clip(I * material.ks * (rv ** SEED_EXPONENT)[:, None], 0.0, 1.0)
    one, zero = np.ones((P.shape[0], 1)), np.zeros((P.shape[0], 1))
    return [np.hstack([diff, one]), np.hstack([spec, zero]), np.hstack([spec, zero])]


def _env_params(scene, env) -> np.ndarray:
    """One draw's row of environment-map parameters (envmap.N_PARAMS)."""
    names = [t.name for t in envmap.textures_used(scene)]
    tex = scene.texture(env.texture)
    w, h = tex.size
    if env.bump_texture is None:
        bump_row = [-1.0, 1.0, 1.0]
    else:
        bw, bh = scene.texture(env.bump_texture).size
        bump_row = [names.index(env.bump_texture), bw, bh]
    return np.array([1.0 if env.mapping == "sphere" else 2.0, names.index(env.texture), w, h, *bump_row,
                     *np.asarray(env.bump_matrix, dtype=np.float64).reshape(4)])


def build_table(scene: Scene, snap: SnapModel, plan) -> dict:
    """All triangles of all passes in drawing order; a pass's clears ride on its first row
    (a pass without triangles contributes one invisible row that only clears). `plan`
    (texture.Plan) collects the scene's texture stages as the rows name them."""
    has_depth = scene.target.depth_format != "none"
    parts, chain_ids = [], {}
    for pas in scene.passes:
        lights = transform.lights_to_view(pas.lights, np.asarray(pas.view, dtype=np.float64))
        rows = [r for d in pas.draws
                if (r := _draw_rows(scene, pas, d, lights, snap, has_depth, chain_ids, plan))]
        block = _concat(rows) if rows else _empty(1)
        block["clear_c"][0] = "color" in pas.clear
        block["clear_d"][0] = "depth" in pas.clear
        block["clear_s"][0] = "stencil" in pas.clear and bool(scene.target.stencil_bits)
        parts.append(block)
        if pas.accum:                      # the pass's accumulation ops ride on a row of their own
            parts.append(fragment_rows.accum_row(_empty(1), pas.accum))
    table = _concat(parts)
    key = table.pop("_key")
    real = ~np.isnan(key[:, 0])
    if real.any():
        _, inverse = np.unique(key[real], axis=0, return_inverse=True)
        table["gid"][real] = inverse.reshape(-1).astype(np.int32)
    return table


def _concat(parts: list[dict]) -> dict:
    return {k: np.concatenate([p[k] for p in parts], axis=0) for k in parts[0]}


def pad_rows(table: dict, index: np.ndarray, size: int) -> dict:
    """Rows `index` of the table, padded with invisible rows to `size` (a shape bucket)."""
    out = _empty(size)
    n = index.shape[0]
    for k in FIELDS:
        out[k][:n] = table[k][index]
    return {k: out[k] for k in FIELDS}


def bucket(n: int, minimum: int = 16, factor: int = 4) -> int:
    """The triangle-count shapes the kernel is built for: 16, 64, 256, … (powers of two, every
    second one). A padding row costs the scan a few microseconds and each shape a compile of
    seconds, so a coarse ladder wins."""
    size = minimum
    while size < n:
        size *= factor
    return size
