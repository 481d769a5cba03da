"""§Pixel processing (and §Visibility's culling): raster.coverage (pixel centres, the top-left
rule, shared edges, back-face culling) and raster.interpolation (perspective-correct attributes)."""
from __future__ import annotations

import math

from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.features import build as b
from conformance.profiles import ORDER_SWAP
from conformance.features.strategies import colors, floats, ring


def _px_tri(size, pts, color, z=0.5):
    return [(*b.px(x, y, size), z) for x, y in pts], [color] * 3


def _tri_list_draw(size, tris, cull="none"):
    """tris: list of (pixel points, colour) → one unindexed triangle-list draw, depth test off."""
    pos, col = [], []
    for pts, c in tris:
        p, cc = _px_tri(size, pts, c)
        pos += p
        col += cc
    return b.make_draw(b.mesh(pos, col), depth_test=False, cull=cull)


def coverage_directed(size):
    fid = "raster.coverage"
    s = size
    out = []

    def add(name, tris, cull="none"):
        out.append((name, b.make_scene(size, [_tri_list_draw(size, tris, cull)], meta=b.meta(fid, name))))

    lo, hi = 1.5, s - 1.5
    # window coordinates have y down; both triangles of the quad share the diagonal through centres
    add("shared_diagonal_through_pixel_centres",
        [([(lo, lo), (lo, hi), (hi, hi)], b.RED), ([(lo, lo), (hi, hi), (hi, lo)], b.GREEN)])
    add("shared_antidiagonal_through_pixel_centres",
        [([(lo, hi), (hi, hi), (hi, lo)], b.BLUE), ([(lo, hi), (hi, lo), (lo, lo)], b.YELLOW)])
    # rectangles whose edges run along pixel centres, tiling a region without gaps
    xs = [1.5, s / 4 + 0.5, s / 2 + 0.5, s - 2.5]
    ys = [2.5, s / 3 + 0.5, s - 3.5]
    tris, k = [], 0
    for j in range(len(ys) - 1):
        for i in range(len(xs) - 1):
            x0, x1, y0, y1 = xs[i], xs[i + 1], ys[j], ys[j + 1]
            tris += [([(x0, y0), (x0, y1), (x1, y1)], b.palette(k)), ([(x0, y0), (x1, y1), (x1, y0)], b.palette(k + 1))]
            k += 2
    add("axis_aligned_edges_on_pixel_centres", tris)
    # a closed fan of 8 triangles around a vertex on a pixel centre, rim on pixel centres
    cx = cy = math.floor(s / 2) + 0.5
    rr = math.floor(s / 3)
    rim = [(cx + rr, cy), (cx + rr, cy + rr), (cx, cy + rr), (cx - rr, cy + rr), (cx - rr, cy), (cx - rr, cy - rr),
           (cx, cy - rr), (cx + rr, cy - rr)]
    add("fan_around_pixel_centre", [([(cx, cy), rim[j], rim[(j + 1) % 8]], b.palette(j)) for j in range(8)])
    # lattice of pixel centres, cells split along alternating diagonals, every triangle its own colour
    n = 4
    step = max(1, math.floor((s - 3) / n))
    tris, k = [], 0
    for j in range(n):
        for i in range(n):
            x0, y0 = 1.5 + i * step, 1.5 + j * step
            x1, y1 = x0 + step, y0 + step
            if (i + j) % 2:
                tris += [([(x0, y0), (x0, y1), (x1, y0)], b.palette(k)), ([(x1, y0), (x0, y1), (x1, y1)], b.palette(k + 1))]
            else:
                tris += [([(x0, y0), (x0, y1), (x1, y1)], b.palette(k)), ([(x0, y0), (x1, y1), (x1, y0)], b.palette(k + 1))]
            k += 2
    add("lattice_32_triangles_pixel_centres", tris)
    # facing and culling: left triangle counter-clockwise on screen (front), right one clockwise
    ccw = ([(2.5, s - 3.5), (s / 2 - 1.5, s - 3.5), (s / 4, 2.5)], b.RED)      # y down: listed CW in window = CCW in NDC
    cw = ([(s / 2 + 1.5, s - 3.5), (3 * s / 4, 2.5), (s - 2.5, s - 3.5)], b.BLUE)
    for cull in ("none", "back", "front"):
        add(f"cull_{cull}_front_and_back_triangles", [ccw, cw], cull=cull)
    # sub-pixel triangles: some contain a pixel centre, some fall between centres
    tiny = []
    for k in range(6):
        x, y = 3 + 5 * k % (s - 6), 3 + (7 * k) % (s - 6)
        if k % 2:
            tiny.append(([(x + 0.3, y + 0.3), (x + 0.9, y + 0.35), (x + 0.4, y + 0.8)], b.palette(k)))   # holds (x+.5, y+.5)
        else:
            tiny.append(([(x + 0.55, y + 0.05), (x + 0.95, y + 0.1), (x + 0.7, y + 0.45)], b.palette(k)))  # holds none
    add("subpixel_triangles", tiny)
    add("long_thin_sliver", [([(1.2, 2.0), (s - 1.3, s / 2 + 0.5), (s - 1.0, s / 2 + 1.6)], b.CYAN)])
    # its layout needs 32 pixels: smaller runs draw it at 32, so every size has the same case ids
    out.append(("shared_edges_in_both_orders", _order_swap_scene(max(s, 32))))
    return out


def _order_swap_scene(size):
    """Triangles sharing edges through pixel centres (diagonal, vertical, horizontal, a fan around a
    centre, a lattice), each its own colour, in the left half; the right half holds the same
    triangles translated by half the width (GL's rasterization is invariant under integer
    translation) and drawn in the reverse order, depth test off. A sample covered exactly once
    shows its one owner in both halves; drawn twice, the later triangle of each order (they
    differ); drawn by neither, the clear colour. The `gl` profile checks the halves agree
    (conformance.profiles.ORDER_SWAP); `exact` holds every sample to its top-left owner anyway."""
    half = size // 2
    k = half // 16                                  # designed on a 16 × 32 grid of pixel centres
    at = lambda u, v: (u * k + 0.5, v * k + 0.5)
    groups = [
        [[(1, 1), (1, 7), (7, 7)], [(1, 1), (7, 7), (7, 1)]],                       # diagonal
        [[(8, 4), (11, 7), (11, 1)], [(11, 1), (11, 7), (15, 4)]],                  # vertical
        [[(1, 12), (7, 12), (4, 9)], [(1, 12), (4, 15), (7, 12)]],                  # horizontal
        [[(11, 12), r0, r1] for r0, r1 in zip(((14, 12), (11, 15), (8, 12), (11, 9)),
                                             ((11, 15), (8, 12), (11, 9), (14, 12)))],   # fan
    ]
    lattice = []
    for j in range(3):
        for i in range(3):
            x0, y0 = 1 + 4 * i, 17 + 4 * j
            x1, y1 = x0 + 4, y0 + 4
            if (i + j) % 2:
                lattice += [[(x0, y0), (x0, y1), (x1, y0)], [(x1, y0), (x0, y1), (x1, y1)]]
            else:
                lattice += [[(x0, y0), (x0, y1), (x1, y1)], [(x0, y0), (x1, y1), (x1, y0)]]
    tris = [([at(u, v) for u, v in t], b.palette(n)) for n, t in enumerate([t for grp in groups for t in grp] + lattice)]
    swapped = [([(x + half, y) for x, y in pts], c) for pts, c in reversed(tris)]
    name = "shared_edges_in_both_orders"
    return b.make_scene(size, [_tri_list_draw(size, tris + swapped)],
                        meta=dict(b.meta("raster.coverage", name), **{ORDER_SWAP: half}))


@st.composite
def coverage_strategy(draw, size):
    s = size
    mode = draw(st.sampled_from(["grid", "fan", "free"]))
    tris = []
    if mode == "grid":
        cols, rows = draw(st.integers(1, 4)), draw(st.integers(1, 4))
        sx = draw(st.integers(2, max(2, (s - 4) // cols)))
        sy = draw(st.integers(2, max(2, (s - 4) // rows)))
        frac = draw(st.sampled_from([0.5, 0.0, 0.25, 0.75]))
        ox = draw(st.integers(1, max(1, s - cols * sx - 2))) + frac
        oy = draw(st.integers(1, max(1, s - rows * sy - 2))) + frac
        k = 0
        for j in range(rows):
            for i in range(cols):
                x0, y0 = ox + i * sx, oy + j * sy
                x1, y1 = x0 + sx, y0 + sy
                if draw(st.booleans()):
                    pair = [[(x0, y0), (x0, y1), (x1, y1)], [(x0, y0), (x1, y1), (x1, y0)]]
                else:
                    pair = [[(x0, y0), (x0, y1), (x1, y0)], [(x1, y0), (x0, y1), (x1, y1)]]
                for p in pair:
                    if draw(st.booleans()):
                        p = [p[0], p[2], p[1]]
                    tris.append((p, b.palette(k)))
                    k += 1
    elif mode == "fan":
        cx, cy = draw(st.integers(s // 4, 3 * s // 4)) + 0.5, draw(st.integers(s // 4, 3 * s // 4)) + 0.5
        k = draw(st.integers(3, 8))
        r = draw(floats(2.0, max(2.0, s / 3)))
        phase = draw(floats(0, 2 * math.pi))
        rim = [(math.floor(cx + r * math.cos(phase + 2 * math.pi * j / k)) + 0.5,
                math.floor(cy + r * math.sin(phase + 2 * math.pi * j / k)) + 0.5) for j in range(k)]
        closed = draw(st.booleans())
        for j in range(k if closed else k - 1):
            p = [(cx, cy), rim[j], rim[(j + 1) % k]]
            if draw(st.booleans()):
                p = [p[0], p[2], p[1]]
            tris.append((p, b.palette(j)))
    else:
        q = int(s * 1.2)                                   # offsets in quarter pixels: ±0.3 of the target
        for i in range(draw(st.integers(1, 6))):
            pts = []
            for j in range(3):
                tx, ty = ring(3, j, radius=0.3 * s, phase=math.pi / 2 + i)
                pts.append((s / 2 + round(tx) + draw(st.integers(-q, q)) / 4.0,
                            s / 2 + round(ty) + draw(st.integers(-q, q)) / 4.0))
            tris.append((pts, b.palette(i)))
    cull = draw(st.sampled_from(["none", "back", "front"]))
    return b.make_scene(size, [_tri_list_draw(size, tris, cull)], meta=b.meta("raster.coverage"))


INTERP_PROJECTION = g.perspective(60 * b.DEG, 1.0, 0.5, 50.0)


def interpolation_directed(size):
    fid = "raster.interpolation"
    out = []

    def add(name, draws, projection=INTERP_PROJECTION):
        out.append((name, b.make_scene(size, draws, projection=projection, meta=b.meta(fid, name))))

    floor = b.quad_mesh([(-1.2, -1.0, 1.0), (1.2, -1.0, 1.0), (1.2, -1.0, 12.0), (-1.2, -1.0, 12.0)],
                        [b.RED, (1.0, 1.0, 0.2, 1.0), (0.1, 0.1, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0)])
    add("textbook_receding_quad_vertex_colours", [b.make_draw(floor, depth_test=False)])
    # the same quad, but the far vertices black: the colour midpoint must sit far beyond the screen midpoint
    floor2 = b.quad_mesh([(-1.5, -1.0, 0.8), (1.5, -1.0, 0.8), (1.5, -1.0, 20.0), (-1.5, -1.0, 20.0)],
                         [b.WHITE, b.WHITE, (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0, 1.0)])
    add("receding_quad_white_to_black", [b.make_draw(floor2, depth_test=False)])
    wall = b.quad_mesh([(0.8, -1.0, 1.0), (0.8, -1.0, 15.0), (0.8, 1.0, 15.0), (0.8, 1.0, 1.0)],
                       [b.GREEN, b.BLUE, b.MAGENTA, b.YELLOW])
    add("wall_receding_sideways", [b.make_draw(wall, depth_test=False)])
    ident = g.identity()
    tri = [(-0.9, -0.8, 0.5), (0.9, -0.7, 0.5), (-0.1, 0.9, 0.5)]
    for name, ws in (("homogeneous_w_1_4_8", (1.0, 4.0, 8.0)), ("homogeneous_equal_w_control", (2.0, 2.0, 2.0)),
                     ("homogeneous_w_8_1_1", (8.0, 1.0, 1.0))):
        pos = [(x * w, y * w, z * w, w) for (x, y, z), w in zip(tri, ws)]
        add(name, [b.make_draw(b.mesh(pos, [b.RED, b.GREEN, b.BLUE]), depth_test=False)], projection=ident)
    return out


@st.composite
def interpolation_strategy(draw, size):
    mode = draw(st.sampled_from(["homogeneous", "camera"]))
    draws = []
    if mode == "homogeneous":
        proj = g.identity()
        for i in range(draw(st.integers(1, 3))):
            pos = []
            for j in range(3):
                tx, ty = ring(3, j, radius=0.6, phase=math.pi / 2 + i)
                x, y, z = tx + draw(floats(-0.3, 0.3)), ty + draw(floats(-0.3, 0.3)), draw(floats(0.05, 0.95))
                w = draw(floats(0.25, 8.0))
                pos.append((x * w, y * w, z * w, w))
            cols = [draw(colors(0.0)) for _ in range(3)]
            draws.append(b.make_draw(b.mesh(pos, cols), depth_test=False))
    else:
        proj = INTERP_PROJECTION
        y0 = draw(floats(-1.5, -0.3))
        z0 = draw(floats(0.8, 3.0))
        z1 = z0 + draw(floats(3.0, 30.0))
        hw = draw(floats(0.5, 3.0))
        roll = draw(floats(-math.pi / 4, math.pi / 4))
        quad = b.quad_mesh([(-hw, y0, z0), (hw, y0, z0), (hw, y0, z1), (-hw, y0, z1)],
                           [draw(colors(0.0)) for _ in range(4)])
        draws.append(b.make_draw(quad, model=g.rotate_z(roll), depth_test=False))
    return b.make_scene(size, draws, projection=proj, meta=b.meta("raster.interpolation"))
