"""§Bump mapping, §Environment mapping, §Example program and §Level of detail, with §Fog:
compose.shading_tricks — the advanced family's shading inside the rest of the chain: a
bump-mapped, textured patch under fog; a half-transparent environment-mapped mirror blended over
a fogged backdrop; the lecture's program minifying its texture (trilinear from the mip chain),
and under fog and the alpha test; levels of detail that carry texture stages; a cube texture in
a texture stage.

The contract forbids texture stages on environment-mapped and programmed draws (a programmed
draw's texture is its own), so those meet the texture family only through the colour buffer.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.advanced import Envmap, Lod, Program
from conformance.contract.fragment import AlphaTest, Fog
from conformance.features import build as b
from conformance.features.advanced import bump as bumps
from conformance.features.advanced import envmap as envmaps
from conformance.features.compose import scenes as S
from conformance.features.strategies import floats

FID = "compose.shading_tricks"
MIP_CHECKER = ((200, 0, 40, 255), (0, 100, 40, 255))   # their box averages are whole: (100, 50, 40)
PROGRAM_EXTENT = 0.375                                  # the programmed quad's half side (NDC)
LOD_PROJECTION = g.perspective(50 * b.DEG, 1.0, 0.5, 40.0)


def checker(side, a, c) -> np.ndarray:
    j, i = np.indices((side, side))
    return np.where(((i + j) % 2).astype(bool)[..., None], np.array(c), np.array(a))


def program_texture_side(size) -> int:
    """A checker side that the programmed quad (PROGRAM_EXTENT·size pixels wide) minifies by at
    least two texels per pixel at any target size, within the program's 256-texel limit."""
    return 64 if size <= 64 else 256


def programmed(mesh, texture, *, ka=0.2, kd=0.6, ks=0.0, **state):
    return replace(S.lit(mesh, color=S.WHITE, ka=ka, kd=kd, ks=ks, **state), program=Program(texture=texture))


def _perspective_pass(draws, view, projection, light):
    return b.make_pass(draws, view=view, projection=projection, lights=(light,))


def _textured_levels():
    """A textured quad whose coarser level is one textured triangle (stages apply to every level)."""
    fine = S.quad(-1, -1, 1, 1, 0.0)
    coarse = S.triangle([(-1, -1), (1, -1), (0, 1)], 0.0)
    return fine, Lod(levels=(coarse,), rule="distance", thresholds=(6.0,), radius=1.0)


def directed(size):
    out = []

    def add(name, passes, textures, **target):
        out.append((name, S.scene(size, FID, name, passes, textures, **target)))

    fog = Fog(mode="linear", color=(0.6, 0.6, 0.7), start=2.5, end=5.0)
    patch = replace(bumps.bump_draw("plane", "sines", 0.04, (3, 3)), stages=(S.stage("base", "modulate", filt="linear"),))
    patch = replace(patch, state=replace(patch.state, fog=fog))
    add("bump_mapped_textured_patch_under_fog", [_perspective_pass([patch], bumps.VIEW, bumps.PROJECTION, bumps.KEY)],
        [S.texture("base", S.BASE)])
    backdrop = S.draw(S.quad(-5, -5, 5, 5, -4.0, color=(0.9, 0.5, 0.2, 1.0)), fog=fog)
    mirror = envmaps.env_draw(envmaps.mirror_patch(), Envmap(texture="sky"))
    mirror = replace(mirror, material=replace(mirror.material, color=(1.0, 1.0, 1.0, 0.5)),
                     state=replace(mirror.state, blend=S.OVER, fog=fog))
    add("half_transparent_mirror_over_a_fogged_backdrop",
        [_perspective_pass([backdrop, mirror], g.look_at((0.0, 0.0, 3.2), (0.0, 0.0, 0.0)), envmaps.PROJECTION,
                           S.HEADLIGHT)], [envmaps.sphere_map()])
    e = PROGRAM_EXTENT
    add("program_minifying_its_texture", [programmed(S.quad(-e, -e, e, e, 0.5), "checker")],
        [S.texture("checker", checker(program_texture_side(size), *MIP_CHECKER), mipmaps="auto")])
    add("program_under_fog_and_the_alpha_test",
        [S.draw(S.quad(-1, -1, 1, 1, 0.8, color=(0.2, 0.3, 0.8, 1.0))),
         programmed(S.quad(-0.8, -0.8, 0.8, 0.8, 0.5), "leaf", ks=0.5, fog=S.linear_fog(), alpha=AlphaTest("greater", 0.5))],
        [S.texture("leaf", np.kron(S.FOLIAGE, np.ones((2, 2, 1), np.int64)), mipmaps="auto")])
    fine, lod = _textured_levels()
    objects = [replace(S.draw(fine, [S.stage("base", "replace", filt="linear")], model=g.translate((x, 0.0, z)),
                              fog=Fog(mode="exp", density=0.08)), lod=lod)
               for x, z in ((-1.2, 3.5), (1.5, 10.0))]
    add("textured_levels_of_detail_in_fog", [_perspective_pass(objects, None, LOD_PROJECTION, S.HEADLIGHT)],
        [S.texture("base", S.BASE)])
    cube = b.cube_mesh(face_colors=[S.WHITE], normals=True)
    add("cube_texture_in_a_stage_on_a_lit_cube",
        [_perspective_pass([S.lit(cube, [S.stage("room", "modulate", filt="linear", wrap="clamp", coords="object")],
                                  model=g.rotate_y(0.6) @ g.rotate_x(0.4) @ g.translate((0, 0, 3.0)), cull="back")],
                           None, g.perspective(50 * b.DEG, 1.0, 0.5, 20.0), b.directional((0.3, -0.5, 1.0)))],
        [envmaps.cube_map()])
    return out


@st.composite
def _bumped(draw):
    d = bumps.bump_draw("plane", draw(st.sampled_from(("sines", "ridges"))), draw(floats(0.0, 0.05)),
                        (draw(floats(0.0, 4.0)), draw(floats(0.0, 4.0))), cells=draw(st.integers(1, 3)))
    stages, textures = draw(S.stages_and_textures("b", at_least=0, at_most=2))
    fog = Fog(mode="linear", color=(0.6, 0.6, 0.7), start=draw(floats(2.0, 3.0)), end=draw(floats(3.5, 6.0)))
    return [replace(d, stages=tuple(stages), state=replace(d.state, fog=fog))], textures, bumps.VIEW, bumps.PROJECTION


@st.composite
def _mirrored(draw):
    m = envmaps.mirror_patch(draw(st.integers(1, 3)), draw(floats(0.0, 0.7)))
    d = envmaps.env_draw(m, Envmap(texture="sky"), model=g.rotate_y(draw(floats(-0.5, 0.5))))
    d = replace(d, material=replace(d.material, color=(1.0, 1.0, 1.0, draw(floats(0.2, 1.0)))),
                state=replace(d.state, blend=draw(S.blend()), fog=draw(S.maybe(S.fog(), None)) or Fog()))
    backdrop = S.draw(S.quad(-5, -5, 5, 5, -4.0, color=(0.9, 0.5, 0.2, 1.0)))
    return ([backdrop, d], [envmaps.sphere_map(draw(st.sampled_from((2, 8, 32))))],
            g.look_at((0.0, 0.0, 3.2), (0.0, 0.0, 0.0)), envmaps.PROJECTION)


@st.composite
def _programmed(draw):
    e = draw(floats(0.1, 0.9))
    d = programmed(S.quad(-e, -e, e, e, draw(floats(0.2, 0.8))), "p", ks=draw(floats(0.0, 0.8)),
                   fog=draw(S.maybe(S.fog(), None)), alpha=draw(S.maybe(S.alpha_test(), None)))
    tex = draw(S.texels(alpha=True, max_side=2))
    if draw(st.booleans()):          # a checker the quad minifies (the trilinear lookup's levels)
        tex = checker(draw(st.sampled_from((8, 32))), *MIP_CHECKER)
    return [d], [S.texture("p", tex, mipmaps="auto")], None, None


@st.composite
def _levelled(draw):
    fine, lod = _textured_levels()
    stages, textures = draw(S.stages_and_textures("l", at_most=1))
    model = g.translate((draw(floats(-0.5, 0.5)), 0.0, draw(st.sampled_from((3.5, 10.0)))))
    d = replace(S.draw(fine, stages, model=model, fog=draw(S.maybe(S.fog(), None))), lod=lod)
    return [d], textures, None, LOD_PROJECTION


@st.composite
def strategy(draw, size):
    """One of: a bump-mapped plane patch with 0–2 stages under fog; a mirror patch blended (drawn
    factors, alpha) over a backdrop, fogged or not; the program over a quad that magnifies or
    minifies its texture, fogged and alpha-tested or not; a textured object with a coarser level,
    near or far, fogged or not. Patches shrink to two triangles,
    textures to 2×2."""
    draws, textures, view, projection = draw(st.one_of(_programmed(), _levelled(), _bumped(), _mirrored()))
    return S.scene(size, FID, None, [_perspective_pass(draws, view, projection, S.HEADLIGHT)], textures)
