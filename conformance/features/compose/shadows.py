"""§Cast shadows with §Textures: compose.shadow_on_texture — the lecture's two-pass planar stencil
shadow (as shadow.planar: the receiver sets a stencil bit, the casters clear it, the shadow pass
draws the flattened casters where it is set) falling on a textured, lit floor: an opaque
shadow hides the floor's texture, a semi-transparent one darkens the textured, lit colour the
colour buffer holds.

Under the identity camera the floor is the plane z = 0.6 seen from the front and the light
shines from the right and from the viewer's side, so a caster at z = 0.4 throws its shadow
0.2·(light's x/z) to the left, beside itself; in perspective it is the fragment family's scene
with its floor textured and lit.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.scene import Mesh, Scene
from conformance.features import build as b
from conformance.features.compose import scenes as S
from conformance.features.fragment import shadows as planar
from conformance.features.strategies import floats

FID = "compose.shadow_on_texture"
FLOOR_Z = 0.6
FLOOR_PLANE = (0.0, 0.0, 1.0, -FLOOR_Z)
SIDE_LIGHT = (1.0, 0.0, -1.0, 0.0)          # towards the light: right and towards the viewer
CASTER = (0.85, 0.3, 0.9, 1.0)


def flatten(light) -> np.ndarray:
    """The planar-shadow matrix onto the floor, scaled so that w stays 1 for a directional light
    (the homogeneous matrix is defined up to scale; a negative w would be clipped away)."""
    return g.planar_shadow(FLOOR_PLANE, light) / float(np.dot(FLOOR_PLANE, light))


def shadow_passes(floor, casters, light, *, semi, alpha=0.5):
    """The lecture's two passes: `floor` (a draw) marks the stencil, each caster (a mesh) clears
    it, then each caster flattened onto the floor is drawn dark where the mark is."""
    first = [replace(floor, state=replace(floor.state, stencil=planar.RECEIVER))]
    first += [S.draw(m, stencil=planar.OTHERS) for m in casters]
    shade = (0.0, 0.0, 0.0, alpha if semi else 1.0)
    second = [S.draw(Mesh(positions=m.positions, colors=[shade] * len(m.positions), indices=m.indices),
                     model=flatten(light), depth_test=False, stencil=planar.SEMI_SHADOW if semi else planar.OPAQUE_SHADOW,
                     blend=planar.SHADE if semi else None)
              for m in casters]
    return [b.make_pass(first, lights=(S.HEADLIGHT,)), b.make_pass(second, clear=())]


def _lit_floor(mesh, texture="floor", combine="modulate", **state):
    return S.lit(mesh, [S.stage(texture, combine)], color=S.WHITE, **state)


def _perspective(size, name, casters, light, semi):
    """The fragment family's scene (a cube and a pyramid over a floor, a point or directional
    light) with its floor a textured, lit quad."""
    sc = planar.shadow_scene(size, casters, light, semi=semi, fid=FID, name=name, floor_cells=1)
    y = planar.FLOOR_Y
    floor = Mesh(positions=[(-3.0, y, -2.0), (3.0, y, -2.0), (3.0, y, 4.0), (-3.0, y, 4.0)],
                 uvs=[(0, 0), (3, 0), (3, 3), (0, 3)], normals=[(0.0, 1.0, 0.0)] * 4, colors=[S.WHITE] * 4,
                 indices=[0, 2, 1, 0, 3, 2])
    first = sc.passes[0]
    draws = (_lit_floor(floor, stencil=planar.RECEIVER),) + first.draws[1:]
    passes = (replace(first, draws=draws, lights=(b.directional((0.3, -1.0, 0.4)),)),) + sc.passes[1:]
    return Scene(target=sc.target, passes=passes, textures=(S.texture("floor", S.BASE),), meta=sc.meta)


def directed(size):
    out = []
    floor = _lit_floor(S.quad(-1, -1, 1, 1, FLOOR_Z))
    caster = S.quad(-0.2, -0.3, 0.4, 0.3, 0.4, color=CASTER)
    for semi in (False, True):
        name = f"planar_shadow_on_a_textured_lit_floor_{'semi' if semi else 'opaque'}"
        out.append((name, S.scene(size, FID, name, shadow_passes(floor, [caster], SIDE_LIGHT, semi=semi),
                                  [S.texture("floor", S.BASE)], stencil_bits=8)))
    cube = planar._caster("cube", (0.0, 0.0, 0.6), 0.8, 0.5)
    pyramid = planar._caster("pyramid", (-1.0, -0.2, 1.6), 0.9, 0.2)
    for semi in (False, True):
        name = f"cube_and_pyramid_on_a_textured_floor_{'semi' if semi else 'opaque'}"
        out.append((name, _perspective(size, name, [cube, pyramid], planar.POINT, semi)))
    return out


@st.composite
def strategy(draw, size):
    """A textured floor (one triangle or a quad, lit or not, a drawn 2×2–4×4 texture and combine)
    and 1–2 triangle casters in front of it, a directed light from the viewer's side, an opaque or
    semi-transparent shadow; shrinks to one floor triangle, one caster and its shadow."""
    if draw(st.booleans()):
        mesh = S.quad(-1, -1, 1, 1, FLOOR_Z)
    else:
        mesh = S.triangle([(-1, -1), (3, -1), (-1, 3)], FLOOR_Z, uvs=((0, 0), (2, 0), (0, 2)))
    tex = S.texture("floor", draw(S.texels()))
    combine = draw(st.sampled_from(("modulate", "replace", "decal")))
    floor = (_lit_floor(mesh, combine=combine) if draw(st.booleans())
             else S.draw(mesh, [S.stage("floor", combine)], fog=draw(S.maybe(S.fog(), None))))
    casters = []
    for _ in range(draw(st.integers(1, 2))):
        cx, cy, z = draw(floats(-0.5, 0.5)), draw(floats(-0.5, 0.5)), draw(floats(0.2, 0.5))
        r = draw(floats(0.2, 0.4))
        casters.append(S.triangle([(cx - r, cy - r), (cx + r, cy - r), (cx, cy + r)], z, color=CASTER))
    light = (draw(floats(-1.5, 1.5)), draw(floats(-1.5, 1.5)), -1.0, 0.0)
    semi = draw(st.booleans())
    return S.scene(size, FID, None, shadow_passes(floor, casters, light, semi=semi, alpha=draw(floats(0.2, 0.8))),
                   [tex], stencil_bits=8)
