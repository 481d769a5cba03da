"""§Anti-aliasing: aa.supersample — k×k ordered-grid supersampling (samples at
(i + (a + ½)/k, j + (b + ½)/k)) resolved with a box filter: outlines get the pixels of
transitional colours the lecture shows.

Scenes are the classic aliasing cases: nearly horizontal and vertical edges (the jaggies),
thin slivers that a single centre sample misses, a fan of spokes meeting at a point and a
fine regular pattern, each at k = 2, 3 and 4.
"""
from __future__ import annotations

import math

from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.features import build as b
from conformance.features.strategies import colors, floats

FACTORS = (2, 3, 4)


def _scene(size, draws, k, fid, name=None, **kw):
    return b.make_passes_scene(size, [b.make_pass(draws, **kw)], supersample=k, meta=b.meta(fid, name))


def supersample_directed(size):
    fid = "aa.supersample"
    out = []
    for k in FACTORS:
        def add(name, draws, **kw):
            out.append((f"{name}_k{k}", _scene(size, draws, k, fid, f"{name}_k{k}", **kw)))

        add("nearly_horizontal_edge", [b.make_draw(b.mesh([(-0.95, -0.3, 0.5), (0.95, -0.1, 0.5), (0.95, 0.6, 0.5)],
                                                          [b.WHITE] * 3))])
        add("nearly_vertical_edge", [b.make_draw(b.mesh([(-0.2, -0.95, 0.5), (0.1, 0.95, 0.5), (-0.9, 0.95, 0.5)],
                                                        [b.YELLOW] * 3))])
        add("thin_slivers", [b.make_draw(b.mesh([(-0.9, y, 0.5), (0.9, y + 0.02 + 0.01 * i, 0.5), (0.9, y + 0.05, 0.5)],
                                                [b.palette(i)] * 3)) for i, y in enumerate((-0.8, -0.4, 0.0, 0.4))])
        spokes = b.fan_points(13, radius=0.95, sweep=2 * math.pi)
        cols = [b.WHITE] + [b.palette(j) for j in range(13)]
        add("spokes_meeting_at_a_point", [b.make_draw(b.mesh(spokes, cols, topology="fan"))])
        stripes = [b.make_draw(b.rect_mesh(-0.9 + 0.11 * i, -0.9, -0.9 + 0.11 * i + 0.05, 0.9, 0.5, b.WHITE))
                   for i in range(16)]
        add("fine_stripes", stripes)
        add("rotated_cube_perspective", [b.make_draw(b.cube_mesh(), model=g.rotate_y(0.5) @ g.rotate_x(0.4)
                                                     @ g.translate((0, 0, 3.0)), cull="back")],
            projection=g.perspective(50 * b.DEG, 1.0, 1.0, 10.0))
    return out


@st.composite
def supersample_strategy(draw, size):
    """1–3 triangles with sharp, arbitrary edges (flat colours over black) at a drawn k;
    shrinks to one triangle at k = 2."""
    k = draw(st.sampled_from(FACTORS))
    draws = []
    for _ in range(draw(st.integers(1, 3))):
        cx, cy = draw(floats(-0.6, 0.6)), draw(floats(-0.6, 0.6))
        pts = [(cx + draw(floats(-0.7, 0.7)), cy + draw(floats(-0.7, 0.7)), draw(floats(0.1, 0.9))) for _ in range(3)]
        draws.append(b.make_draw(b.mesh(pts, [draw(colors())] * 3)))
    return _scene(size, draws, k, "aa.supersample")
