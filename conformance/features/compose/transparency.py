"""§Transparency and the §Programmable pipeline figure, with §Textures: compose.alpha_cutout (the
alpha test reads the textured alpha: foliage, with fog and depth) and compose.textured_blend
(blending reads the textured and fogged colour and alpha: windows in front of a fogged scene).

What only shows where the stages meet: a texel with alpha 0 on a vertex of alpha 1 is cut out
(the test reads the colour after texturing); a vertex alpha and a texel alpha that each pass the
test may fail it modulated; a discarded fragment writes no depth, so a backdrop drawn after the
foliage shows through its holes; fog never changes what the test sees, but blending reads the
fogged colour.
"""
from __future__ import annotations

from hypothesis import strategies as st

from conformance.contract.fragment import AlphaTest
from conformance.features.compose import scenes as S
from conformance.features.strategies import floats

CUTOUT_FID = "compose.alpha_cutout"
BLEND_FID = "compose.textured_blend"
GREATER_HALF = AlphaTest("greater", 0.5)
HAZE = (0.6, 0.6, 0.7)
BACKDROP = (0.8, 0.4, 0.2, 1.0)         # whole 8-bit steps: (204, 102, 51)
WINDOW = S.texels2((255, 0, 0, 128), (0, 0, 255, 192), (0, 255, 0, 64), (255, 255, 255, 255))


def cutout_directed(size):
    out = []

    def add(name, draws, textures):
        out.append((name, S.scene(size, CUTOUT_FID, name, draws, textures)))

    haze = S.linear_fog(HAZE)
    # the foliage first, the backdrop behind it after: the holes wrote no depth
    add("alpha_tested_foliage_under_fog",
        [S.draw(S.quad(-0.75, -0.75, 0.75, 0.75, 0.3), [S.stage("leaf", "replace")], alpha=GREATER_HALF, fog=haze),
         S.draw(S.quad(-1, -1, 1, 1, 0.8, color=BACKDROP), fog=haze)],
        [S.texture("leaf", S.FOLIAGE)])
    # vertex alpha 0.1, texel alpha 1 or 0: the test must read the texel
    add("test_reads_the_texel_not_the_vertex",
        [S.draw(S.quad(-0.75, -0.75, 0.75, 0.75, 0.3, color=(0.9, 0.9, 0.9, 0.1)), [S.stage("leaf", "replace")],
                alpha=AlphaTest("gequal", 0.5)),
         S.draw(S.quad(-1, -1, 1, 1, 0.8, color=BACKDROP))],
        [S.texture("leaf", S.FOLIAGE)])
    # vertex alpha 0.6 × texel alpha 0.6 = 0.36: each passes `greater 0.5` alone, not together
    sixty = S.texels2((255, 255, 255, 153), (255, 255, 255, 255), (255, 255, 255, 255), (255, 255, 255, 153))
    add("modulated_alpha_fails_where_each_alone_passes",
        [S.draw(S.quad(-0.75, -0.75, 0.75, 0.75, 0.3, color=(0.3, 0.6, 0.9, 0.6)), [S.stage("a", "modulate")],
                alpha=GREATER_HALF),
         S.draw(S.quad(-1, -1, 1, 1, 0.8, color=BACKDROP))],
        [S.texture("a", sixty)])
    # foliage over foliage: the nearer cutout hides the farther one only where it is opaque
    add("two_cutouts_depth_tested_in_fog",
        [S.draw(S.quad(-0.9, -0.9, 0.5, 0.5, 0.3), [S.stage("leaf", "replace", transform=S.uv_scale(2))],
                alpha=GREATER_HALF, fog=haze),
         S.draw(S.quad(-0.5, -0.5, 0.9, 0.9, 0.6), [S.stage("leaf", "decal", filt="linear")],
                alpha=GREATER_HALF, fog=haze)],
        [S.texture("leaf", S.FOLIAGE)])
    return out


@st.composite
def cutout_strategy(draw, size):
    """1–2 alpha-tested textured surfaces (texels with holes) in drawn depth order, fogged or
    not, over a backdrop; shrinks to one cut-out triangle with a 2×2 texture over the backdrop."""
    draws, textures = [], []
    for i in range(draw(st.integers(1, 2))):
        d, tex = draw(S.mixed_draw(f"t{i}_", alpha_=True, alpha_texels=True, blend_=False, stencil_=False,
                                   stages=(1, 1)))
        draws.append(d)
        textures += tex
    backdrop = S.draw(S.backdrop(draw(floats(0.85, 0.95)), BACKDROP))
    draws.insert(draw(st.integers(0, len(draws))), backdrop)
    return S.scene(size, CUTOUT_FID, None, draws, textures)


# ---------------------------------------------------------------- blending

def blend_directed(size):
    out = []

    def add(name, draws, textures):
        out.append((name, S.scene(size, BLEND_FID, name, draws, textures)))

    grey = S.linear_fog((0.5, 0.5, 0.5))
    scenery = S.draw(S.quad(-1, -1, 1, 1, 0.8, color=(0.2, 0.8, 0.2, 1.0)), fog=grey)
    add("textured_window_in_front_of_a_fogged_scene",
        [scenery, S.draw(S.quad(-0.5, -0.5, 0.5, 0.5, 0.3), [S.stage("glass", "replace")], blend=S.OVER, fog=grey)],
        [S.texture("glass", WINDOW)])
    add("texel_alpha_blends_not_the_vertex_alpha",
        [S.draw(S.quad(-1, -1, 1, 1, 0.8, color=BACKDROP)),
         S.draw(S.quad(-0.5, -0.5, 0.5, 0.5, 0.3, color=(1.0, 1.0, 1.0, 1.0)), [S.stage("glass", "modulate")],
                blend=S.OVER)],
        [S.texture("glass", WINDOW)])
    # two windows sorted back to front by the application, the nearer one lit
    add("sorted_textured_windows",
        [S.draw(S.quad(-1, -1, 1, 1, 0.9, color=BACKDROP)),
         S.draw(S.quad(-0.8, -0.8, 0.3, 0.3, 0.6), [S.stage("glass", "replace")], blend=S.OVER, fog=grey),
         S.lit(S.quad(-0.3, -0.3, 0.8, 0.8, 0.3), [S.stage("glass", "modulate", filt="linear")], blend=S.OVER)],
        [S.texture("glass", WINDOW)])
    return out


@st.composite
def blend_strategy(draw, size):
    """A backdrop and 1–2 blended textured surfaces (texel alphas 0, ½, 1) with drawn factors,
    fogged or lit or not; shrinks to one blended triangle with a 2×2 texture over the backdrop."""
    draws = [S.draw(S.backdrop(0.95, BACKDROP), fog=draw(S.maybe(S.fog(), None)))]
    textures = []
    for i in range(draw(st.integers(1, 2))):
        d, tex = draw(S.mixed_draw(f"t{i}_", blend_=True, alpha_texels=True, alpha_=False, stencil_=False))
        draws.append(d)
        textures += tex
    return S.scene(size, BLEND_FID, None, draws, textures)
