"""§Pipeline: compose.textured_fog (texture stages, then fog: fog reads the textured colour) and
compose.pipeline (one strategy drawing the state of every family into one draw and across
passes), in the spec's one order: shading → texture stages → alpha test → stencil test → depth
test → stencil op and depth write → fog → blend → colour write (docs/spec.md).

The directed cases are the issue's textured-fog triangle as the user wrote it, a vertex colour
modulated and fogged exponentially, a light map × base texture on a fogged floor, a lit textured
quad under fog, all under the identity camera (eye distance = the z written); a grazing textured
floor in perspective fog; and, for the whole chain, a draw with every stage on and an alpha-tested
cutout that writes the stencil a later fogged pass draws through.
"""
from __future__ import annotations

import math
from dataclasses import replace

from hypothesis import strategies as st

from conformance.contract.advanced import Bump
from conformance.contract.fragment import Accum, AlphaTest, Fog, Stencil
from conformance.contract.scene import Draw, Mesh, Pass, RenderState, Scene, Target
from conformance.contract.texture import Sampler, Texture, TextureStage
from conformance.features import build as b
from conformance.features.compose import scenes as S
from conformance.features.strategies import floats
from conformance.features.texture import scenes as T

# The exp-fog density that makes f = e^(−density·z) exactly ½ at z = ½.
HALF_AT_HALF = 2.0 * math.log(2.0)


def issue_scene(size) -> Scene:
    """The issue's scene, built as its reporter built it: a red 2×2 texture replacing the colour
    of one triangle under linear fog (start 0, end 1) towards blue, at z = ½: f = ½ everywhere."""
    tex = Texture(name="red", kind="2d", size=(2, 2), texels=[[[255, 0, 0, 255]] * 2] * 2)
    mesh = Mesh(positions=[[-0.9, -0.9, 0.5], [0.9, -0.9, 0.5], [0.0, 0.9, 0.5]], colors=[[1, 1, 1, 1]] * 3,
                uvs=[[0, 0], [1, 0], [0.5, 1]])
    state = RenderState(fog=Fog(mode="linear", color=(0.0, 0.0, 1.0), start=0.0, end=1.0))
    stage = TextureStage(sampler=Sampler(texture="red", min_filter="nearest", mag_filter="nearest"),
                         combine="replace")
    return Scene(target=Target(width=size, height=size),
                 passes=(Pass(draws=(Draw(mesh=mesh, state=state, stages=(stage,)),)),), textures=(tex,),
                 meta=b.meta("compose.textured_fog", "issue_red_triangle_replace_under_linear_fog"))


def textured_fog_directed(size):
    fid = "compose.textured_fog"
    out = [("issue_red_triangle_replace_under_linear_fog", issue_scene(size))]

    def add(name, passes, textures, **target):
        out.append((name, S.scene(size, fid, name, passes, textures, **target)))

    tex = S.texels2((128, 255, 64, 255), (255, 128, 64, 255), (64, 128, 255, 255), (255, 255, 255, 255))
    add("modulate_vertex_colour_under_exp_fog",
        [S.draw(S.quad(-1, -1, 1, 1, 0.5, color=(0.8, 0.6, 1.0, 1.0)), [S.stage("t", "modulate")],
                fog=Fog(mode="exp", density=HALF_AT_HALF, color=(1.0, 1.0, 1.0)))], [S.texture("t", tex)])
    # a floor under the identity camera: z from 0.2 (bottom row) to 0.8 (top row); the base
    # repeats twice, the light map once, fog from 0 to 1
    add("light_map_times_base_on_fogged_floor",
        [S.draw(S.quad(-1, -1, 1, 1, 0.2, 0.8), [S.stage("base", "replace", transform=S.uv_scale(2)),
                                                 S.stage("light", "modulate")],
                fog=S.linear_fog((0.5, 0.5, 0.6)))],
        [S.texture("base", S.BASE), S.texture("light", S.LIGHT_MAP)])
    add("lit_textured_quad_under_fog",
        [S.lit(S.quad(-1, -1, 1, 1, 0.5), [S.stage("base", "modulate")], color=(0.9, 0.8, 0.7, 1.0),
               fog=S.linear_fog((0.2, 0.3, 0.9), 0.25, 0.75))], [S.texture("base", S.BASE)])
    view, proj = T.grazing_camera()
    floor = b.make_pass([S.draw(T.ground_plane(repeat=4.0), [S.stage("checker", "replace", filt="linear",
                                                                       mip="linear")],
                                fog=Fog(mode="linear", color=(0.7, 0.7, 0.75), start=1.0, end=10.0))],
                        view=view, projection=proj)
    add("grazing_textured_floor_in_perspective_fog", [floor],
        [S.texture("checker", T.checker(8), mipmaps="auto")])
    return out


@st.composite
def textured_fog_strategy(draw, size):
    """1–2 textured surfaces under drawn fog, lit or not; shrinks to one fogged triangle with one
    2×2 texture."""
    draws, textures = [], []
    for i in range(draw(st.integers(1, 2))):
        d, tex = draw(S.mixed_draw(f"t{i}_", fog_=True, alpha_=False, blend_=False, stencil_=False))
        draws.append(d)
        textures += tex
    return S.scene(size, "compose.textured_fog", None, draws, textures)


# ---------------------------------------------------------------- the whole chain

def pipeline_directed(size):
    fid = "compose.pipeline"
    out = []

    def add(name, passes, textures, **target):
        out.append((name, S.scene(size, fid, name, passes, textures, **target)))

    backdrop = S.draw(S.quad(-1, -1, 1, 1, 0.9, color=(0.9, 0.9, 0.2, 1.0)), fog=S.linear_fog((0.3, 0.3, 0.3)))
    everything = S.lit(S.quad(-0.8, -0.8, 0.8, 0.8, 0.4), [S.stage("foliage", "replace"),
                                                            S.stage("light", "modulate", filt="linear")],
                       shading="phong", ks=0.4, fog=S.linear_fog((0.3, 0.3, 0.3)), alpha=AlphaTest("greater", 0.5),
                       blend=S.OVER, stencil=Stencil(test=True, func="always", ref=1, dppass="replace"))
    add("every_stage_in_one_draw", [backdrop, everything],
        [S.texture("foliage", S.FOLIAGE), S.texture("light", S.LIGHT_MAP)], stencil_bits=8)
    # pass 1: an alpha-tested cutout marks the stencil where its texels are opaque (a discarded
    # fragment runs no stencil op); pass 2 keeps the stencil and draws a fogged textured quad
    # only where it is marked
    mark = S.draw(S.quad(-0.8, -0.8, 0.8, 0.8, 0.5), [S.stage("foliage", "replace")],
                  alpha=AlphaTest("greater", 0.5), stencil=Stencil(test=True, func="always", ref=1, dppass="replace"))
    through = S.draw(S.quad(-1, -1, 1, 1, 0.3), [S.stage("base", "replace", transform=S.uv_scale(2))],
                     depth_test=False, fog=S.linear_fog((0.0, 0.0, 1.0)),
                     stencil=Stencil(test=True, func="equal", ref=1))
    add("alpha_tested_stencil_mask_across_passes",
        [b.make_pass([mark]), b.make_pass([through], clear=("color", "depth"))],
        [S.texture("foliage", S.FOLIAGE), S.texture("base", S.BASE)], stencil_bits=8)
    return out


@st.composite
def _pass_draws(draw, index):
    """One pass's 1–2 draws, every family's state drawn, one family (drawn) forced on so that
    each draw combines the texture family with at least one other."""
    draws, textures = [], []
    for i in range(draw(st.integers(1, 2))):
        forced = draw(st.sampled_from(("fog", "lit", "alpha", "blend", "stencil", "bump")))
        d, tex = draw(S.mixed_draw(f"p{index}d{i}_", fog_=forced == "fog" or None, lit_=forced == "lit" or None,
                                   alpha_=forced == "alpha" or None, blend_=forced == "blend" or None,
                                   stencil_=forced == "stencil" or None))
        if forced == "bump":
            d = _bumped(d, draw(floats(0.0, 0.05)), draw(floats(0.0, 3.0)))
        draws.append(d)
        textures += tex
    return draws, textures


def _bumped(d, amplitude, frequency):
    """`d` bump-mapped (the advanced family): Phong shading of a sines height over a plane."""
    lit = S.lit(d.mesh, d.stages, color=S.WHITE, shading="phong", ks=0.3)
    return replace(lit, state=d.state, bump=Bump(height="sines", amplitude=float(amplitude),
                                                 frequency=(float(frequency), float(frequency))))


@st.composite
def pipeline_strategy(draw, size):
    """1–2 passes of 1–2 draws each, each draw textured and carrying drawn state of every other
    family (lighting, bump mapping, fog, the alpha test, blending, the stencil); a second pass
    keeps a drawn set of buffers; the passes may be accumulated and the target supersampled.
    Shrinks to one pass of one triangle with one 2×2 texture and one other family's state."""
    n = draw(st.integers(1, 2))
    accum = draw(st.booleans())
    passes, textures = [], []
    for i in range(n):
        draws, tex = draw(_pass_draws(i))
        textures += tex
        clear = ("color", "depth", "stencil") if i == 0 else draw(st.sampled_from(
            [(), ("depth",), ("color", "depth"), ("color", "depth", "stencil")]))
        ops = []
        if accum and n > 1:
            ops = [Accum("load" if i == 0 else "accum", 1.0 / n)] + ([Accum("return", 1.0)] if i == n - 1 else [])
        passes.append(b.make_pass(draws, lights=(b.directional((draw(floats(-0.5, 0.5)), draw(floats(-0.5, 0.5)),
                                                                      1.0)),), clear=clear, accum=ops))
    return S.scene(size, "compose.pipeline", None, passes, textures, stencil_bits=8,
                   accum_buffer=bool(accum and n > 1), supersample=draw(st.sampled_from((1, 2))))
