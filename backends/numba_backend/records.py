"""One record per draw: everything the per-sample fragment function (pipeline.py) reads about
its draw, as one numpy structured array (`DRAW`) indexed by the triangle's draw, and the
per-vertex coordinates of its texture stages (varyings from kernels.V_STAGE on).

Codes are the indices of the contract's tuples; samplers are rows of the scene's texture bank
(sampler.Textures). Written from docs/spec.md, not shared with any other renderer.
"""
from __future__ import annotations

import numpy as np

from conformance.contract.advanced import HEIGHTS, SURFACES
from conformance.contract.fragment import BLEND_EQUATIONS, BLEND_FACTORS, COMPARE_FUNCS, FOG_MODES, STENCIL_OPS
from conformance.contract.scene import DEPTH_FUNCS, SHADINGS
from conformance.contract.texture import MAX_STAGES

from . import bump
from . import kernels as K
from . import sampler as S

F32 = np.float32
I64 = np.int64
COMBINE = {"replace": 0, "modulate": 1, "decal": 2, "add": 3}
DRAW = np.dtype([
    ("shading", I64),                   # 0 unlit, 1 flat, 2 gouraud, 3 phong, K.SHADE_BUMP/ENV/SEED
    ("depth_test", I64), ("depth_func", I64), ("depth_write", I64),
    ("material", F32, 8),               # r, g, b, a, ka, kd, ks, shininess
    ("fog_mode", I64), ("fog", F32, 6),  # r, g, b, start, end, density
    ("alpha_func", I64), ("alpha_ref", F32),
    ("blend_on", I64), ("blend", I64, 6), ("blend_color", F32, 4),   # src/dst rgb, src/dst a, eq rgb, eq a
    ("stencil_on", I64), ("stencil", I64, 7),   # func, ref, read mask, write mask, sfail, dpfail, dppass
    ("bump", F32, bump.N_PARAMS),       # bump.py's row
    ("env", F32, 7),                    # mapping (1 sphere, 2 cube), sampler, bump sampler (−1), bump matrix
    ("program", I64),                   # the program's sampler
    ("n_stages", I64), ("stage_sampler", I64, MAX_STAGES), ("stage_combine", I64, MAX_STAGES),
], align=True)


def shading_code(d) -> int:
    return (K.SHADE_BUMP if d.bump is not None else K.SHADE_ENV if d.envmap is not None
            else K.SHADE_SEED if d.program is not None else SHADINGS.index(d.shading))


def fill(rec, scene, d, depth_kind, func_map, textures):
    """The record of draw d (rec: one element of a DRAW array). func_map: depth-func codes as
    the backend uses them (a planted bug remaps them)."""
    st = d.state
    rec["shading"] = shading_code(d)
    rec["depth_test"] = 1 if (st.depth_test and depth_kind) else 0
    rec["depth_func"] = func_map[DEPTH_FUNCS.index(st.depth_func)]
    rec["depth_write"] = 1 if st.depth_write else 0
    m = d.material
    rec["material"] = (*m.color, m.ka, m.kd, m.ks, m.shininess)
    _fragment_state(rec, st, scene.target)
    if d.bump is not None:
        b = d.bump
        rec["bump"][:7] = (HEIGHTS.index(b.height), SURFACES.index(b.surface), b.amplitude, *b.frequency, *b.size)
        rec["bump"][16:19] = -1, 1, 1
        if b.texture is not None:
            rec["bump"][16:19] = (textures.use(b.texture, S.BILINEAR), *scene.texture(b.texture).size)
    if d.envmap is not None:
        e = d.envmap
        bump_sampler = -1 if e.bump_texture is None else textures.use(e.bump_texture, S.BILINEAR)
        rec["env"] = (1 if e.mapping == "sphere" else 2, textures.use(e.texture, S.BILINEAR), bump_sampler,
                      *np.asarray(e.bump_matrix).reshape(4))
    if d.program is not None:
        rec["program"] = textures.use(d.program.texture, S.TRILINEAR, auto=True)
    rec["n_stages"] = len(d.stages)
    for i, stage in enumerate(d.stages):
        rec["stage_sampler"][i] = textures.stage(stage.sampler)
        rec["stage_combine"][i] = COMBINE[stage.combine]


def _fragment_state(rec, state, target):
    fog, alpha, blend, st = state.fog, state.alpha, state.blend, state.stencil
    rec["fog_mode"] = FOG_MODES.index(fog.mode)
    rec["fog"] = (*fog.color, fog.start, fog.end, fog.density)
    rec["alpha_func"] = COMPARE_FUNCS.index(alpha.func)
    rec["alpha_ref"] = alpha.ref
    rec["blend_on"] = 1 if blend.enabled else 0
    rec["blend"] = ([BLEND_FACTORS.index(f) for f in (blend.src_rgb, blend.dst_rgb, blend.src_alpha, blend.dst_alpha)]
                    + [BLEND_EQUATIONS.index(blend.equation_rgb), BLEND_EQUATIONS.index(blend.equation_alpha)])
    rec["blend_color"] = blend.color
    rec["stencil_on"] = 1 if (st.test and target.stencil_bits) else 0
    rec["stencil"] = (COMPARE_FUNCS.index(st.func), st.ref, st.read_mask, st.write_mask,
                      *[STENCIL_OPS.index(o) for o in (st.sfail, st.dpfail, st.dppass)])


def stage_coords(scene, pas, draw, stage) -> np.ndarray:
    """(N, 3) float32: a stage's coordinates per vertex (uv, uvw, object or eye position), moved
    by its transform (row vector, no projective divide); a 2d texture keeps two."""
    mesh = draw.mesh
    if stage.coords == "uv":
        src = np.asarray(mesh.uvs, F32)
    elif stage.coords == "uvw":
        src = np.asarray(mesh.uvw, F32)
    else:
        src = np.asarray(mesh.positions, F32)[:, :3]
        if stage.coords == "eye":
            world = np.asarray(draw.model, F32)
            for node in scene.node_matrices(draw):
                world = world @ np.asarray(node, F32)
            h = np.concatenate([src, np.ones((src.shape[0], 1), F32)], axis=1) @ (world @ np.asarray(pas.view, F32))
            src = h[:, :3] / h[:, 3:4]
    pad = np.zeros((src.shape[0], 4), F32)
    pad[:, :src.shape[1]] = src
    pad[:, 3] = 1.0
    out = np.zeros((src.shape[0], 3), F32)
    moved = pad @ np.asarray(stage.transform, F32)
    n = 2 if scene.texture(stage.sampler.texture).kind == "2d" else 3
    out[:, :n] = moved[:, :n]
    return out
