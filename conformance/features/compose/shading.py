"""§Shading × §Textures: compose.lit_texture — texture stages combine with the lit colour (the
colour so far of the first stage is the shaded colour: docs/spec.md, "Combine"), and each
stage's result is clamped to [0, 1] before the next reads it.

Directed cases light a facing quad by a headlight (N·L = 1, no highlight: the lit colour is
C·(k_a + k_d), a number a person can check), then lay a decal over it, modulate it by a base and
a light map, add a texture that saturates before a modulating stage (the clamp between stages
shows), and light a textured Phong patch with a highlight and a point light.
"""
from __future__ import annotations

from hypothesis import strategies as st

from conformance.features import build as b
from conformance.features.compose import scenes as S
from conformance.features.strategies import floats

FID = "compose.lit_texture"
DECAL = S.texels2((255, 255, 0, 255), (0, 0, 0, 0), (0, 0, 255, 128), (255, 255, 255, 0))
SURFACE = (0.9, 0.5, 0.3, 1.0)        # lit by the headlight with k_a + k_d = 0.8: (0.72, 0.4, 0.24)


def directed(size):
    out = []

    def add(name, draws, textures, lights=(S.HEADLIGHT,)):
        out.append((name, S.scene(size, FID, name, [b.make_pass(draws, lights=lights)], textures)))

    quad = S.quad(-1, -1, 1, 1, 0.5)
    add("decal_over_a_lit_surface", [S.lit(quad, [S.stage("decal", "decal")], color=SURFACE)],
        [S.texture("decal", DECAL)])
    add("lit_base_times_light_map", [S.lit(quad, [S.stage("base", "modulate", transform=S.uv_scale(2)),
                                                  S.stage("light", "modulate")], color=S.WHITE)],
        [S.texture("base", S.BASE), S.texture("light", S.LIGHT_MAP)])
    glow = S.texels2((128, 128, 128, 255), (255, 64, 0, 255), (0, 0, 0, 255), (64, 255, 255, 255))
    half = S.texels2((128, 128, 128, 255), (128, 128, 128, 255), (128, 128, 128, 255), (128, 128, 128, 255))
    add("add_saturates_before_the_next_stage",
        [S.lit(quad, [S.stage("glow", "add"), S.stage("half", "modulate")], color=SURFACE)],
        [S.texture("glow", glow), S.texture("half", half)])
    add("phong_highlight_under_a_texture",
        [S.lit(S.quad(-0.9, -0.9, 0.9, 0.9, 0.5), [S.stage("base", "modulate", filt="linear")], color=S.WHITE,
               shading="phong", ks=0.6)],
        [S.texture("base", S.BASE)], lights=(b.point((0.2, 0.3, -0.2)), S.HEADLIGHT))
    return out


@st.composite
def strategy(draw, size):
    """1–2 lit surfaces (flat, Gouraud or Phong, with or without a highlight) under 1–2 stages of
    drawn combines, fogged or not; shrinks to one lit triangle with one 2×2 texture."""
    draws, textures = [], []
    for i in range(draw(st.integers(1, 2))):
        d, tex = draw(S.mixed_draw(f"t{i}_", lit_=True, alpha_=False, blend_=False, stencil_=False))
        draws.append(d)
        textures += tex
    light = b.directional((draw(floats(-0.6, 0.6)), draw(floats(-0.6, 0.6)), 1.0))
    return S.scene(size, FID, None, [b.make_pass(draws, lights=(light,))], textures)
