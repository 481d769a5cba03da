"""§Multipass and §Accumulation buffer: accum.buffer (accum, load, mult, add, return between
passes, on a float accumulator beside an RGBA8 or float colour buffer), accum.motion_blur
(a moving object drawn at several instants, averaged: an imitation of a shutter) and
accum.depth_of_field (several views whose eye moves on a lens and whose projection is sheared
so that the focal plane stays put: sharp there, blurred in front and behind).
"""
from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.fragment import Accum
from conformance.features import build as b
from conformance.features.strategies import colors, floats

PERSPECTIVE = g.perspective(50 * b.DEG, 1.0, 1.0, 20.0)


def _scene(size, passes, fid, name=None, color_format="rgba8"):
    return b.make_passes_scene(size, passes, accum_buffer=True, color_format=color_format, meta=b.meta(fid, name))


def _rect_pass(rect, color, accum, z=0.5, clear=("color", "depth", "stencil")):
    return b.make_pass([b.make_draw(b.rect_mesh(*rect, z, color))], accum=accum, clear=clear)


def buffer_directed(size):
    fid = "accum.buffer"
    out = []
    rects = [(-0.9, -0.9, 0.3, 0.3), (-0.3, -0.3, 0.9, 0.9), (-0.9, 0.0, 0.9, 0.5), (-0.2, -0.9, 0.2, 0.9)]
    for fmt in ("rgba8", "rgba32f"):
        def add(name, passes):
            out.append((f"{name}_{fmt}", _scene(size, passes, fid, f"{name}_{fmt}", fmt)))

        # the average of four passes: load the first, accum the others, return
        avg = [_rect_pass(r, b.palette(i), [Accum("load" if i == 0 else "accum", 0.25)]) for i, r in enumerate(rects)]
        avg[-1] = _rect_pass(rects[-1], b.palette(3), [Accum("accum", 0.25), Accum("return", 1.0)])
        add("average_of_four_passes", avg)
        # weights that do not sum to one, mult and add, return with a gain (RGBA8 clamps it)
        add("mult_add_and_gain", [_rect_pass(rects[0], b.RED, [Accum("load", 0.8)]),
                                  _rect_pass(rects[1], b.GREEN, [Accum("mult", 0.5), Accum("accum", 0.7)]),
                                  _rect_pass(rects[2], b.BLUE, [Accum("add", 0.1), Accum("return", 1.6)])])
        # return, then draw on top of the returned image in a pass that keeps colour
        add("draw_after_return", [_rect_pass(rects[0], b.YELLOW, [Accum("load", 0.5), Accum("return", 1.0)]),
                                  _rect_pass(rects[3], b.CYAN, [], clear=("depth",))])
        # negative weights: a difference image
        add("difference_of_two_passes", [_rect_pass(rects[0], b.WHITE, [Accum("load", 1.0)]),
                                         _rect_pass(rects[1], b.shade_of(b.WHITE, 0.5), [Accum("accum", -1.0),
                                                                                       Accum("return", 1.0)])])
    return out


def motion_passes(mesh, start, end, n, *, projection=None, lights=(), shading="unlit", gain=1.0):
    """n passes drawing `mesh` at the instants t = i/(n−1) between the world matrices start and
    end (translations interpolated), each accumulated with weight 1/n, the last returning with
    `gain` (above 1 an RGBA8 target clamps it)."""
    passes = []
    for i in range(n):
        t = i / (n - 1) if n > 1 else 0.0
        model = (1 - t) * np.asarray(start) + t * np.asarray(end)
        ops = [Accum("load" if i == 0 else "accum", 1.0 / n)] + ([Accum("return", gain)] if i == n - 1 else [])
        passes.append(b.make_pass([b.make_draw(mesh, model=model, shading=shading)], projection=projection,
                                  lights=lights, accum=ops))
    return passes


def motion_blur_directed(size):
    fid = "accum.motion_blur"
    out = []
    quad = b.rect_mesh(-0.25, -0.25, 0.25, 0.25, 0.5, b.WHITE)
    for n in (4, 8):
        name = f"square_sliding_right_{n}_instants"
        out.append((name, _scene(size, motion_passes(quad, g.translate((-0.5, 0, 0)), g.translate((0.5, 0, 0)), n),
                                 fid, name)))
    name = "square_sliding_diagonally_float_target"
    out.append((name, _scene(size, motion_passes(quad, g.translate((-0.5, -0.4, 0)), g.translate((0.4, 0.5, 0)), 6),
                             fid, name, "rgba32f")))
    cube = b.cube_mesh(face_colors=[b.palette(k) for k in range(6)], normals=True)
    start = g.rotate_y(0.4) @ g.translate((-0.8, 0.0, 4.0))
    end = g.rotate_y(0.4) @ g.translate((0.8, 0.3, 4.0))
    name = "lit_cube_moving_in_perspective"
    out.append((name, _scene(size, motion_passes(cube, start, end, 5, projection=PERSPECTIVE, shading="gouraud",
                                                 lights=[b.directional((0.3, -0.5, 1.0))]), fid, name)))
    # a return value other than 1: a gain above 1 that RGBA8 clamps, a half-exposure on a float target
    grey = b.rect_mesh(-0.25, -0.25, 0.25, 0.25, 0.5, b.shade_of(b.WHITE, 0.6))
    for gain, fmt in ((2.5, "rgba8"), (0.5, "rgba32f")):
        name = f"square_sliding_right_return_{gain:g}_{fmt}"
        out.append((name, _scene(size, motion_passes(grey, g.translate((-0.5, 0, 0)), g.translate((0.5, 0, 0)), 4,
                                                     gain=gain), fid, name, fmt)))
    return out


def lens_views(eye_offsets, focal):
    """(view, projection) per lens sample: the eye moved by (dx, dy) in its own plane and the
    view-space shear x += dx·z/focal, y += dy·z/focal that brings the focal plane back."""
    out = []
    for dx, dy in eye_offsets:
        shear = np.eye(4)
        shear[2, 0], shear[2, 1] = dx / focal, dy / focal
        out.append((g.translate((-dx, -dy, 0.0)) @ shear, PERSPECTIVE))
    return out


def dof_passes(draws, offsets, focal, gain=1.0):
    n = len(offsets)
    passes = []
    for i, (view, proj) in enumerate(lens_views(offsets, focal)):
        ops = [Accum("load" if i == 0 else "accum", 1.0 / n)] + ([Accum("return", gain)] if i == n - 1 else [])
        passes.append(b.make_pass(draws, view=view, projection=proj, accum=ops))
    return passes


def _three_depths():
    """Three squares at view depths 3, 5 and 8, overlapping on screen."""
    return [b.make_draw(b.rect_mesh(-0.9 * z / 3, -0.5 * z / 3, -0.1 * z / 3, 0.3 * z / 3, 0.0, b.palette(k)),
                        model=g.translate((0.25 * k * z / 3, 0.1 * k * z / 3, z)))
            for k, z in enumerate((3.0, 5.0, 8.0))]


def depth_of_field_directed(size):
    fid = "accum.depth_of_field"
    out = []
    ring = [(0.15 * np.cos(a), 0.15 * np.sin(a)) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
    for focal in (3.0, 5.0, 8.0):
        name = f"three_squares_focus_at_{focal:g}"
        out.append((name, _scene(size, dof_passes(_three_depths(), ring, focal), fid, name)))
    grid = [(dx, dy) for dx in (-0.1, 0.0, 0.1) for dy in (-0.1, 0.0, 0.1)]
    name = "grid_lens_3x3_focus_at_5"
    out.append((name, _scene(size, dof_passes(_three_depths(), grid, 5.0), fid, name)))
    for gain, fmt in ((1.8, "rgba8"), (0.4, "rgba32f")):       # return values other than 1, clamped and not
        name = f"three_squares_focus_at_5_return_{gain:g}_{fmt}"
        out.append((name, _scene(size, dof_passes(_three_depths(), ring[::2], 5.0, gain), fid, name, fmt)))
    return out


@st.composite
def buffer_strategy(draw, size):
    """2–4 passes of one triangle or rectangle each, with drawn accumulation ops (the first a
    load or accum, the last returning); shrinks to two passes of one triangle."""
    passes = []
    n = draw(st.integers(2, 4))
    for i in range(n):
        x0, y0 = draw(floats(-0.9, 0.1)), draw(floats(-0.9, 0.1))
        x1, y1 = x0 + draw(floats(0.5, 0.9)), y0 + draw(floats(0.5, 0.9))
        corners = [(x0, y0, 0.5), (x1, y0, 0.5), (x1, y1, 0.5), (x0, y1, 0.5)]
        c = draw(colors())
        mesh = b.mesh(corners[:3], [c] * 3) if draw(st.booleans()) else b.quad_mesh(corners, c)
        ops = [Accum(draw(st.sampled_from(["load", "accum"]) if i == 0 else st.sampled_from(["accum", "accum", "mult", "add"])),
                     draw(floats(-0.5, 1.0)))]
        if i == n - 1:
            ops.append(Accum("return", draw(floats(0.5, 2.0))))
        passes.append(b.make_pass([b.make_draw(mesh)], accum=ops))
    return _scene(size, passes, "accum.buffer", color_format=draw(st.sampled_from(["rgba8", "rgba32f"])))


@st.composite
def motion_blur_strategy(draw, size):
    """A triangle or square moving along a drawn segment, seen at 2–8 instants, returned with a
    drawn gain on an RGBA8 or float target."""
    s = draw(floats(0.15, 0.4))
    c = draw(colors())
    mesh = (b.mesh([(-s, -s, 0.5), (s, -s, 0.5), (0, s, 0.5)], [c] * 3) if draw(st.booleans())
            else b.rect_mesh(-s, -s, s, s, 0.5, c))
    start = g.translate((draw(floats(-0.6, 0.6)), draw(floats(-0.6, 0.6)), 0.0))
    end = g.translate((draw(floats(-0.6, 0.6)), draw(floats(-0.6, 0.6)), 0.0))
    return _scene(size, motion_passes(mesh, start, end, draw(st.integers(2, 8)), gain=draw(_gain())), "accum.motion_blur",
                  color_format=draw(st.sampled_from(["rgba8", "rgba32f"])))


def _gain():
    """The return value: 1 (the plain average) or a gain on either side, up to one that clamps."""
    return st.one_of(st.just(1.0), floats(0.25, 3.0))


@st.composite
def depth_of_field_strategy(draw, size):
    """1–3 squares at drawn depths, 2–8 lens samples on a ring of drawn radius, a drawn focal
    distance."""
    draws = []
    for k in range(draw(st.integers(1, 3))):
        z = draw(floats(2.5, 9.0))
        h = 0.35 * z * draw(floats(0.3, 0.8))
        draws.append(b.make_draw(b.rect_mesh(-h, -h, h, h, 0.0, b.palette(k)),
                                 model=g.translate((draw(floats(-0.3, 0.3)) * z, draw(floats(-0.3, 0.3)) * z, z))))
    n = draw(st.integers(2, 8))
    r = draw(floats(0.02, 0.2))
    offsets = [(r * np.cos(2 * np.pi * i / n), r * np.sin(2 * np.pi * i / n)) for i in range(n)]
    return _scene(size, dof_passes(draws, offsets, draw(floats(2.5, 9.0)), draw(_gain())), "accum.depth_of_field",
                  color_format=draw(st.sampled_from(["rgba8", "rgba32f"])))
