"""The fragment state of a draw as columns of the triangle table (triangle_setup), and the row
that carries a pass's accumulation ops: small integer codes (indices into the contract's
tuples) and floats, so the jitted kernel reads them like every other row field."""
from __future__ import annotations

import numpy as np

from conformance.contract.fragment import (BLEND_EQUATIONS, BLEND_FACTORS, COMPARE_FUNCS, FOG_MODES,
                                           MAX_ACCUM_OPS, STENCIL_OPS)

from .fragment_ops import ACC_CODES

FIELDS = ("fogm", "fogp", "atf", "atr", "blend", "bf", "beq", "bcol", "st", "sf", "sref", "srm", "swm",
          "sops", "clear_s", "acc_op", "acc_val")


def empty(n: int) -> dict:
    """Rows with every fragment operation off (GL's defaults)."""
    i4, f8 = np.int32, np.float64
    return {"fogm": np.zeros(n, i4), "fogp": np.zeros((n, 6), f8),
            "atf": np.full(n, COMPARE_FUNCS.index("always"), i4), "atr": np.zeros(n, f8),
            "blend": np.zeros(n, bool), "bf": np.tile(np.array([1, 0, 1, 0], i4), (n, 1)),
            "beq": np.zeros((n, 2), i4), "bcol": np.zeros((n, 4), f8),
            "st": np.zeros(n, bool), "sf": np.full(n, COMPARE_FUNCS.index("always"), i4),
            "sref": np.zeros(n, i4), "srm": np.full(n, 255, i4), "swm": np.full(n, 255, i4),
            "sops": np.zeros((n, 3), i4), "clear_s": np.zeros(n, bool),
            "acc_op": np.zeros((n, MAX_ACCUM_OPS), i4), "acc_val": np.zeros((n, MAX_ACCUM_OPS), f8)}


def fill(rows: dict, state, target) -> None:
    """Write one draw's fog, alpha test, blend and stencil state into its rows."""
    fog, alpha, blend, st = state.fog, state.alpha, state.blend, state.stencil
    rows["fogm"][:] = FOG_MODES.index(fog.mode)
    rows["fogp"][:] = (*fog.color, fog.start, fog.end, fog.density)
    rows["atf"][:] = COMPARE_FUNCS.index(alpha.func)
    rows["atr"][:] = alpha.ref
    rows["blend"][:] = blend.enabled
    rows["bf"][:] = [BLEND_FACTORS.index(f) for f in (blend.src_rgb, blend.dst_rgb, blend.src_alpha, blend.dst_alpha)]
    rows["beq"][:] = [BLEND_EQUATIONS.index(blend.equation_rgb), BLEND_EQUATIONS.index(blend.equation_alpha)]
    rows["bcol"][:] = blend.color
    rows["st"][:] = bool(st.test and target.stencil_bits)
    rows["sf"][:] = COMPARE_FUNCS.index(st.func)
    rows["sref"][:] = st.ref
    rows["srm"][:] = st.read_mask
    rows["swm"][:] = st.write_mask
    rows["sops"][:] = [STENCIL_OPS.index(o) for o in (st.sfail, st.dpfail, st.dppass)]


def accum_row(row: dict, ops) -> dict:
    """An invisible row that runs `ops` (contract Accum) over the whole tile."""
    for i, op in enumerate(ops):
        row["acc_op"][0, i] = ACC_CODES[op.op]
        row["acc_val"][0, i] = op.value
    return row
