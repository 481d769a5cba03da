"""§Programmable GPU and shaders (the pipeline figure: pixel shader → alpha test → stencil →
Z → fog): alpha.test, the compare functions against the reference value.

A quad whose alpha runs 0 → 1 across the window is alpha-tested over an opaque background,
so the boundary where `alpha FUNC ref` flips is a vertical line at a known place. A fragment
whose alpha lies within one 8-bit step of ref may go either way (an implementation may round
both to 8 bits first): the reference marks those pixels ambiguous.
"""
from __future__ import annotations

from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.fragment import COMPARE_FUNCS, AlphaTest, Blend
from conformance.features import build as b
from conformance.features.strategies import colors, floats


def _gradient(z=0.5, a0=0.0, a1=1.0, col=b.RED):
    c0, c1 = col[:3] + (a0,), col[:3] + (a1,)
    return b.quad_mesh([(-0.9, -0.9, z), (0.9, -0.9, z), (0.9, 0.9, z), (-0.9, 0.9, z)], [c0, c1, c1, c0])


def _background():
    return b.make_draw(b.rect_mesh(-1, -1, 1, 1, 0.9, (0.2, 0.3, 0.2, 1.0)))


def alpha_directed(size):
    fid = "alpha.test"
    out = []

    def add(name, draws):
        out.append((name, b.make_scene(size, draws, meta=b.meta(fid, name))))

    for func in COMPARE_FUNCS:
        add(f"gradient_{func}_ref_0.4", [_background(), b.make_draw(_gradient(), alpha=AlphaTest(func=func, ref=0.4))])
    add("ref_0_gequal_keeps_all", [_background(), b.make_draw(_gradient(), alpha=AlphaTest(func="gequal", ref=0.0))])
    add("ref_1_less_drops_opaque", [_background(), b.make_draw(_gradient(), alpha=AlphaTest(func="less", ref=1.0))])
    add("ref_1_equal_keeps_opaque_only", [_background(), b.make_draw(_gradient(a0=0.5), alpha=AlphaTest(func="equal", ref=1.0))])
    # the test comes before the depth test: a dropped fragment writes no depth, so what is
    # drawn behind it later still shows
    cut = b.make_draw(_gradient(z=0.3, col=b.BLUE), alpha=AlphaTest(func="greater", ref=0.5))
    add("dropped_fragments_write_no_depth", [cut, b.make_draw(b.rect_mesh(-1, -1, 1, 1, 0.6, b.YELLOW))])
    # cut-out with blending on: the kept fragments are blended with their own alpha
    blend = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha")
    add("cutout_then_blend", [_background(), b.make_draw(_gradient(col=b.WHITE), alpha=AlphaTest(func="gequal", ref=0.25),
                                                        blend=blend)])
    # per-vertex alpha on a lit surface: lighting carries the material's alpha through
    lit = b.make_draw(b.sphere_mesh(4, 8, 0.8, color_fn=lambda n: (0.8, 0.7, 0.3, 0.5 + 0.5 * n[0])),
                      model=g.translate((0, 0, 0.5)), shading="gouraud",
                      alpha=AlphaTest(func="lequal", ref=0.6))
    out.append(("lit_sphere_alpha_from_vertex_colour",
                b.make_scene(size, [_background(), lit], lights=[b.directional((0.2, -0.4, 1.0))],
                             projection=g.orthographic(-1, 1, -1, 1, -1.5, 2.5), meta=b.meta(fid, "lit_sphere"))))
    return out


@st.composite
def alpha_strategy(draw, size):
    """A background and 1–2 surfaces (triangle first) with per-vertex alpha and a drawn compare
    function and reference value; shrinks to one triangle with a single compare."""
    draws = [_background()]
    for i in range(draw(st.integers(1, 2))):
        x0, y0 = draw(floats(-0.9, 0.1)), draw(floats(-0.9, 0.1))
        x1, y1 = x0 + draw(floats(0.6, 0.9)), y0 + draw(floats(0.6, 0.9))
        z = draw(floats(0.1, 0.8))
        alphas = [draw(floats(0.0, 1.0)) for _ in range(4)]
        cols = [draw(colors())[:3] + (a,) for a in alphas]
        corners = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
        mesh = b.mesh(corners[:3], cols[:3]) if draw(st.booleans()) else b.quad_mesh(corners, cols)
        test = AlphaTest(func=draw(st.sampled_from(COMPARE_FUNCS)), ref=draw(floats(0.0, 1.0)))
        draws.append(b.make_draw(mesh, alpha=test))
    return b.make_scene(size, draws, meta=b.meta("alpha.test"))
