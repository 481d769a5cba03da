"""§Accumulation buffer and §Anti-aliasing with §Textures: compose.multipass_textured — textured
(and fogged, lit) objects in motion blur and depth of field, and supersampled textured scenes:
the texture stages run per pass and per sample, inside the passes the accumulation buffer
averages and before the resolve that averages the samples.

The motion-blur square's texels are multiples of 4 and its fog halves them, so every average of
four instants is a whole number of 8-bit steps; the supersampled triangle's edge runs through pixel
centres, so an edge pixel holds exactly half its samples.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.fragment import Accum
from conformance.features import build as b
from conformance.features.compose import scenes as S
from conformance.features.fragment.accum import lens_views
from conformance.features.strategies import floats

FID = "compose.multipass_textured"
STRIPES = S.texels2((200, 0, 40, 255), (0, 40, 200, 255), (200, 0, 40, 255), (0, 40, 200, 255))
SQUARE = 0.25                               # half side of the moving square
SHIFTS = (-0.5, -1 / 6, 1 / 6, 0.5)         # its x offsets at the four instants


def averaged(draws_per_pass, **pass_kw):
    """One pass per instant (each a list of draws), loaded or accumulated with weight 1/n, the
    last returning the average."""
    n = len(draws_per_pass)
    passes = []
    for i, draws in enumerate(draws_per_pass):
        ops = [Accum("load" if i == 0 else "accum", 1.0 / n)] + ([Accum("return", 1.0)] if i == n - 1 else [])
        passes.append(b.make_pass(draws, lights=(S.HEADLIGHT,), accum=ops, **pass_kw))
    return passes


def edge_through_centres(size, px):
    """The NDC x of pixel column px's centre on a size-wide target."""
    return (px + 0.5) * 2.0 / size - 1.0


def directed(size):
    out = []

    def add(name, passes, textures, **target):
        out.append((name, S.scene(size, FID, name, passes, textures, **target)))

    square = S.quad(-SQUARE, -SQUARE, SQUARE, SQUARE, 0.5)
    fog = S.linear_fog((0.0, 0.0, 0.0))
    add("textured_square_in_motion_blur",
        averaged([[S.draw(square, [S.stage("stripes")], model=g.translate((dx, 0.0, 0.0)), fog=fog)] for dx in SHIFTS]),
        [S.texture("stripes", STRIPES)], accum_buffer=True)
    right = edge_through_centres(size, 5 * size // 8)
    add("supersampled_textured_quad",
        [S.draw(S.quad(-0.75, -0.75, right, 0.75, 0.5), [S.stage("stripes")])],
        [S.texture("stripes", STRIPES)], supersample=2)
    add("supersampled_lit_textured_quad_under_fog_k3",
        [S.lit(S.quad(-0.6, -0.8, 0.7, 0.6, 0.2, 0.8), [S.stage("base", "modulate", filt="linear")],
               fog=S.linear_fog((0.4, 0.4, 0.5)))],
        [S.texture("base", S.BASE)], supersample=3)
    focal = 5.0
    ring = [(0.15 * np.cos(a), 0.15 * np.sin(a)) for a in np.linspace(0, 2 * np.pi, 6, endpoint=False)]
    squares = [S.draw(S.quad(-0.4 * z / 3, -0.4 * z / 3, 0.4 * z / 3, 0.4 * z / 3, 0.0),
                      [S.stage("base", "replace", transform=S.uv_scale(2))],
                      model=g.translate((0.3 * (k - 1) * z / 3, 0.1 * k, z)))
               for k, z in enumerate((3.0, 5.0, 8.0))]
    passes = averaged([squares] * len(ring))
    passes = [replace(p, view=view, projection=proj) for p, (view, proj) in zip(passes, lens_views(ring, focal))]
    add("textured_squares_in_depth_of_field", passes, [S.texture("base", S.BASE)], accum_buffer=True)
    return out


@st.composite
def strategy(draw, size):
    """Either a textured surface (fogged, lit, alpha-tested or blended as drawn) moving over 2–4
    instants averaged in the accumulation buffer, or 1–2 textured surfaces on a k×k supersampled
    target; shrinks to one triangle with a 2×2 texture, two instants."""
    if draw(st.booleans()):
        d, textures = draw(S.mixed_draw("t", stencil_=False))
        n = draw(st.integers(2, 4))
        start, end = draw(floats(-0.5, 0.5)), draw(floats(-0.5, 0.5))
        instants = [[S.draw(d.mesh, d.stages, shading=d.shading, material=d.material, model=g.translate(
            (start + (end - start) * i / (n - 1), 0.0, 0.0)), fog=d.state.fog, alpha=d.state.alpha,
            blend=d.state.blend)] for i in range(n)]
        return S.scene(size, FID, None, averaged(instants), textures, accum_buffer=True)
    draws, textures = [], []
    for i in range(draw(st.integers(1, 2))):
        d, tex = draw(S.mixed_draw(f"t{i}_", stencil_=False))
        draws.append(d)
        textures += tex
    return S.scene(size, FID, None, draws, textures, supersample=draw(st.sampled_from((2, 3))))
