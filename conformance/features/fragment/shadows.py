"""§Cast shadows (planar): shadow.planar, the lecture's two-pass algorithm exactly.

Pass 1 draws the whole scene normally; the receiver (a floor, the plane y = FLOOR_Y) sets
stencil bit 1 (dppass replace, ref 1) and every other face clears it (dppass zero), so the bit
marks the receiver where it is visible. Pass 2 keeps every buffer, turns the depth test off and
draws the casters again through the planar-shadow matrix (geometry.planar_shadow) for a point
or a directional light, only where the bit is set (func equal, ref 1, read mask 1). An opaque
shadow is drawn black; a semi-transparent one is blended (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) and
its first fragment on a pixel clears the bit (dppass zero), so overlapping shadow faces —
a cube's top and sides project onto the same floor — never darken a pixel twice.
"""
from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.fragment import Blend, Stencil
from conformance.features import build as b
from conformance.features.strategies import floats

FLOOR_Y = -1.0
FLOOR_PLANE = (0.0, 1.0, 0.0, -FLOOR_Y)          # n·x + d = 0 with n = +y: y = FLOOR_Y
VIEW = g.look_at((0.0, 2.2, -4.5), (0.0, -0.6, 0.5))
PROJECTION = g.perspective(55 * b.DEG, 1.0, 1.0, 20.0)
RECEIVER = Stencil(test=True, func="always", ref=1, dppass="replace")
OTHERS = Stencil(test=True, func="always", ref=0, dppass="zero")
OPAQUE_SHADOW = Stencil(test=True, func="equal", ref=1, read_mask=1)
SEMI_SHADOW = Stencil(test=True, func="equal", ref=1, read_mask=1, dppass="zero")
SHADE = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha", src_alpha="zero", dst_alpha="one")


def _floor(cells=4):
    return b.floor_grid(-2.0, 4.0, -3.0, 3.0, FLOOR_Y, cells, cells)


def _caster(kind, centre, size, angle):
    """A cube, a pyramid or a card (one triangle, tilted) above the floor, as (mesh, model)."""
    model = g.scale(size) @ g.rotate_y(angle) @ g.translate(centre)
    if kind == "card":
        return b.mesh([(-0.8, 0.0, -0.5), (0.8, 0.2, -0.4), (0.0, -0.2, 0.7)], [b.MAGENTA] * 3), model
    if kind == "cube":
        return b.cube_mesh(face_colors=[b.palette(k) for k in range(6)]), model
    pts = [(-0.6, -0.5, -0.4), (0.6, -0.5, -0.4), (0.0, -0.5, 0.6), (0.0, 0.6, 0.0)]
    idx = [0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3]
    return b.mesh(pts, [b.ORANGE, b.CYAN, b.VIOLET, b.LIME], indices=idx), model


def shadow_scene(size, casters, light, *, semi, fid="shadow.planar", name=None, alpha=0.5, floor_cells=4):
    """The two passes for `casters` (list of (mesh, model, cull)) and `light` = (x, y, z, w)."""
    first = [b.make_draw(_floor(floor_cells), stencil=RECEIVER)]
    first += [b.make_draw(m, model=model, cull="none" if len(m.positions) == 3 else "back", stencil=OTHERS)
              for m, model in casters]
    S = g.planar_shadow(FLOOR_PLANE, light)
    colour = (0.0, 0.0, 0.0, alpha if semi else 1.0)
    second = []
    for m, model in casters:
        dark = b.mesh(m.positions, [colour] * len(m.positions), indices=m.indices)
        if semi:
            second.append(b.make_draw(dark, model=np.asarray(model) @ S, depth_test=False, blend=SHADE,
                                      stencil=SEMI_SHADOW))
        else:
            second.append(b.make_draw(dark, model=np.asarray(model) @ S, depth_test=False, stencil=OPAQUE_SHADOW))
    passes = [b.make_pass(first, view=VIEW, projection=PROJECTION),
              b.make_pass(second, view=VIEW, projection=PROJECTION, clear=())]
    return b.make_passes_scene(size, passes, stencil_bits=8, clear_color=(0.05, 0.05, 0.1, 1.0),
                               meta=b.meta(fid, name))


POINT = (1.5, 3.5, 0.5, 1.0)
DIRECTIONAL = (0.5, 1.0, -0.3, 0.0)               # towards the light


def planar_directed(size):
    out = []
    cube = _caster("cube", (0.0, 0.0, 0.6), 0.8, 0.5)
    cards = [_caster("card", (0.2, 0.5, 0.8), 1.0, 0.3), _caster("card", (-0.1, -0.1, 1.0), 1.1, -0.4)]
    pyramid = _caster("pyramid", (-1.0, -0.2, 1.6), 0.9, 0.2)
    for light_name, light in (("point", POINT), ("directional", DIRECTIONAL)):
        for semi in (False, True):
            kind = "semi" if semi else "opaque"
            name = f"cube_{light_name}_{kind}"
            out.append((name, shadow_scene(size, [cube], light, semi=semi, name=name)))
            name = f"two_casters_overlapping_{light_name}_{kind}"
            out.append((name, shadow_scene(size, [cube, pyramid], light, semi=semi, name=name)))
    for semi in (False, True):
        name = f"two_cards_{'semi' if semi else 'opaque'}"
        out.append((name, shadow_scene(size, cards, POINT, semi=semi, name=name)))
    # the shadow matrix's ends: a directional light (L_w = 0: S is affine) grazing the floor (P·L
    # small: long shadows), and a point light so far away that S is nearly affine (w' almost constant)
    for light_name, light in (("directional_grazing", (0.9, 0.3, -0.2, 0.0)), ("point_far", (12.0, 40.0, 6.0, 1.0))):
        name = f"cube_{light_name}_semi"
        out.append((name, shadow_scene(size, [cube], light, semi=True, name=name)))
    # a caster whose shadow falls partly off the receiver: clipped by the stencil, not the floor
    edge = _caster("cube", (2.4, 0.0, 3.2), 0.9, 0.3)
    out.append(("shadow_off_the_receiver", shadow_scene(size, [edge], POINT, semi=True, name="shadow_off_the_receiver")))
    return out


@st.composite
def planar_strategy(draw, size):
    """1–2 casters (a one-triangle card, a pyramid or a cube) at drawn places above a
    two-triangle floor, a point light above them or a directional light from above, opaque or
    semi-transparent; shrinks to two cards whose shadows overlap (where doubling shows)."""
    casters = []
    for _ in range(draw(st.integers(1, 2))):
        kind = draw(st.sampled_from(["card", "pyramid", "cube"]))
        centre = (draw(floats(-1.5, 1.5)), draw(floats(-0.3, 0.8)), draw(floats(-0.5, 2.5)))
        casters.append(_caster(kind, centre, draw(floats(0.4, 0.9)), draw(floats(-math.pi, math.pi))))
    if draw(st.booleans()):
        light = (draw(floats(-2.0, 2.0)), draw(floats(3.0, 6.0)), draw(floats(-1.0, 2.0)), 1.0)
    else:
        light = (draw(floats(-0.8, 0.8)), 1.0, draw(floats(-0.8, 0.8)), 0.0)
    return shadow_scene(size, casters, light, semi=draw(st.booleans()), alpha=draw(floats(0.2, 0.8)), floor_cells=1)
