"""The numba backend against closed-form results (no other renderer involved).

Scenes use identity view/projection and positions given in NDC (or clip space) so that every
expected pixel can be worked out by hand: window x = (x_ndc + 1)/2·W, y = (1 − y_ndc)/2·H,
pixel centres at (i + ½, j + ½).
"""
from __future__ import annotations

import numpy as np
import pytest

from backends.base import Frame, Unsupported
from backends.numba_backend import NumbaBackend
from backends.numba_backend.planted import (PLANTED, AffineInterpolation, BottomRightFill,
                                            CoverageEpsilon, DepthFuncOffByOne, ModelViewNormals,
                                            NoPhongRenormalize, PerspectiveDepth,
                                            SpecularTimesMaterial, TransposedMatrices,
                                            TruncatedColor, UngatedSpecular)
from conformance.contract.precision import Precision
from conformance.contract.scene import (DEPTH_FUNCS, Draw, Light, Material, Mesh, Pass, RenderState,
                               Scene, Target)


@pytest.fixture(scope="module")
def nb():
    return NumbaBackend()


def ndc(x, y, w, h):
    """Window coordinates (y down) to NDC (y up)."""
    return 2.0 * x / w - 1.0, 1.0 - 2.0 * y / h


def wtri(pts, w, h, z=0.5):
    """A triangle given in window coordinates, as (3, 3) NDC positions at depth z."""
    return [[*ndc(x, y, w, h), z] for x, y in pts]


def scene(draws, *, width=8, height=8, lights=(), passes=None, **target):
    tg = Target(width=width, height=height, **target)
    if passes is None:
        passes = (Pass(draws=tuple(draws), lights=tuple(lights)),)
    return Scene(target=tg, passes=tuple(passes))


def unlit(positions, color=(1, 1, 1, 1), **kw):
    topology = kw.pop("topology", "triangles")
    colors = kw.pop("colors", None)
    return Draw(mesh=Mesh(positions=positions, colors=colors, topology=topology),
                material=Material(color=color), **kw)


def coverage(frame):
    """Pixels written (clear colour is black, draws are white-ish)."""
    return frame.color[..., :3].max(axis=-1) > 0


FULL_QUAD = [[-1, -1, 0.5], [1, -1, 0.5], [1, 1, 0.5], [-1, -1, 0.5], [1, 1, 0.5], [-1, 1, 0.5]]


# ---------------------------------------------------------------- protocol, shapes, dtypes

def test_protocol_and_declarations(nb):
    from backends.base import Backend
    from backends.registry import resolve
    assert isinstance(nb, Backend)
    assert resolve("numba") is NumbaBackend
    assert nb.name == "numba"
    d = nb.describe()
    assert d["driver"] == "numba" and d["renderer"] == "numba software rasterizer"
    import numba
    assert d["version"] == numba.__version__
    caps = nb.capabilities()
    for fid in ("mesh.triangles", "mesh.strip", "mesh.fan", "clip.frustum", "raster.coverage",
                "depth.precision", "shade.phong", "aa.supersample"):
        assert fid in caps
    p = nb.precision()
    assert isinstance(p, Precision)
    assert (p.subpixel_bits, p.vertex_mantissa_bits, p.color_bits) == (8, 24, 8)
    assert p.depth_formats == ("d16", "d24", "d32f") and p.derivative == "quad"
    names = {cls().name for cls in PLANTED}
    assert len(names) == len(PLANTED) and "planted-bottom-right" in names


def test_frame_shapes_and_dtypes(nb):
    f = nb.render(scene([unlit(FULL_QUAD, color=(0.5, 0.25, 1.0, 1.0))], width=5, height=3))
    assert isinstance(f, Frame)
    assert f.color.shape == (3, 5, 4) and f.color.dtype == np.float32
    assert f.depth.shape == (3, 5) and f.depth.dtype == np.float64
    assert f.stencil is None
    # RGBA8: round(c·255)/255, read back as float32
    np.testing.assert_array_equal(f.color[1, 2], np.float32(np.array([128, 64, 255, 255]) / 255))
    f = nb.render(scene([unlit(FULL_QUAD, color=(0.3, 0.2, 0.1, 1.0))], width=2, height=2,
                        color_format="rgba32f", depth_format="none", stencil_bits=8,
                        clear_stencil=7))
    assert f.depth is None
    np.testing.assert_array_equal(f.color[0, 0], np.float32([0.3, 0.2, 0.1, 1.0]))
    assert f.stencil.dtype == np.uint8 and (f.stencil == 7).all()


def test_clear_values_and_pass_clears(nb):
    red = unlit(FULL_QUAD, color=(1, 0, 0, 1))
    small = unlit(wtri([(0, 0), (8, 0), (0, 8)], 8, 8, z=0.75), color=(0, 1, 0, 1))
    p1 = Pass(draws=(red,))
    # second pass keeps colour and depth: the farther triangle fails the depth test
    f = nb.render(scene(None, passes=(p1, Pass(draws=(small,), clear=()))))
    assert (f.color[..., 0] == 1).all() and (f.color[..., 1] == 0).all()
    # clearing depth only: the green triangle now draws over the kept red
    f = nb.render(scene(None, passes=(p1, Pass(draws=(small,), clear=("depth",)))))
    assert f.color[0, 0, 1] == 1 and f.color[7, 7, 0] == 1
    # clearing colour: red is gone, and the target's clear colour is back
    f = nb.render(scene(None, clear_color=(0, 0, 1, 1),
                        passes=(p1, Pass(draws=(small,), clear=("color", "depth")))))
    assert tuple(f.color[7, 7]) == (0, 0, 1, 1) and f.color[0, 0, 1] == 1


# ---------------------------------------------------------------- coverage and fill rule

@pytest.mark.parametrize("size", [(16, 16), (37, 23), (1, 1)])
def test_full_window_quad_covers_every_pixel_exactly_once(nb, size):
    w, h = size
    halves = [FULL_QUAD[:3], FULL_QUAD[3:]]
    masks = [coverage(nb.render(scene([unlit(t)], width=w, height=h))) for t in halves]
    count = masks[0].astype(int) + masks[1].astype(int)
    assert (count == 1).all()
    if w == h == 16:     # the diagonal runs through 16 pixel centres: one half owns them
        assert sorted(int(m.sum()) for m in masks) == [120, 136]


def test_shared_diagonal_through_centres_goes_to_the_left_edge(nb):
    n = 8
    upper_right = wtri([(0, 0), (n, 0), (n, n)], n, n)   # the diagonal is its left edge
    lower_left = wtri([(0, 0), (n, n), (0, n)], n, n)    # ... and this one's right edge
    ur = coverage(nb.render(scene([unlit(upper_right)], width=n, height=n)))
    ll = coverage(nb.render(scene([unlit(lower_left)], width=n, height=n)))
    i = np.arange(n)
    assert ur[i, i].all() and not ll[i, i].any()
    assert (ur.astype(int) + ll.astype(int) == 1).all()
    # the upper-right triangle owns every pixel with column >= row, the diagonal included
    jj, ii = np.mgrid[0:n, 0:n]
    np.testing.assert_array_equal(ur, ii >= jj)
    # the planted bottom-right rule gives the diagonal to the other triangle
    br = BottomRightFill()
    ur_b = coverage(br.render(scene([unlit(upper_right)], width=n, height=n)))
    ll_b = coverage(br.render(scene([unlit(lower_left)], width=n, height=n)))
    assert ll_b[i, i].all() and not ur_b[i, i].any()
    assert not np.array_equal(ur_b, ur)
    assert (ur_b.astype(int) + ll_b.astype(int) == 1).all()


def test_top_left_rule_on_axis_aligned_edges(nb):
    # rectangle from x = 2.5 to 5.5 and y = 1.5 to 3.5: edges through pixel centres
    w = h = 8
    x0, x1, y0, y1 = 2.5, 5.5, 1.5, 3.5
    rect = wtri([(x0, y0), (x1, y0), (x1, y1), (x0, y0), (x1, y1), (x0, y1)], w, h)
    cov = coverage(nb.render(scene([unlit(rect)], width=w, height=h)))
    expect = np.zeros((h, w), bool)
    expect[1:3, 2:5] = True          # top and left edges in, bottom and right out
    np.testing.assert_array_equal(cov, expect)
    cov_b = coverage(BottomRightFill().render(scene([unlit(rect)], width=w, height=h)))
    expect_b = np.zeros((h, w), bool)
    expect_b[2:4, 3:6] = True
    np.testing.assert_array_equal(cov_b, expect_b)
    # a horizontal edge at y = 4.5 through row 4's centres: in for the triangle below it
    # (a top edge), out for the triangle above it (a bottom edge)
    below = coverage(nb.render(scene([unlit(wtri([(0, 4.5), (8, 4.5), (8, 8)], w, h))],
                                     width=w, height=h)))
    above = coverage(nb.render(scene([unlit(wtri([(0, 0), (8, 4.5), (0, 4.5)], w, h))],
                                     width=w, height=h)))
    assert below[4].all() and not below[:4].any()
    assert not above[4].any() and above[3, 0]


# ---------------------------------------------------------------- culling and assembly

CCW = [[-0.5, -0.5, 0.5], [0.5, -0.5, 0.5], [0.0, 0.5, 0.5]]


@pytest.mark.parametrize("cull,order,drawn", [
    ("none", CCW, True), ("back", CCW, True), ("front", CCW, False),
    ("none", CCW[::-1], True), ("back", CCW[::-1], False), ("front", CCW[::-1], True)])
def test_culling_ccw_is_front(nb, cull, order, drawn):
    f = nb.render(scene([unlit(order, state=RenderState(cull=cull))]))
    assert coverage(f).any() == drawn
    if drawn:
        assert coverage(f).sum() == 8    # rows' centres: 0 + 2 + 2 + 4 inside


def test_zero_area_and_degenerate_draw_nothing(nb):
    line = [[-1, -1, 0.5], [0, 0, 0.5], [1, 1, 0.5]]
    point = [[0.1, 0.1, 0.5]] * 3
    f = nb.render(scene([unlit(line), unlit(point)]))
    assert not coverage(f).any() and (f.depth == 1.0).all()


def test_strip_and_fan_keep_one_winding_and_provoking_vertex(nb):
    quad = [[-1, -1, 0.5], [1, -1, 0.5], [-1, 1, 0.5], [1, 1, 0.5]]
    cols = [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 0, 1]]
    nrm = [[0, 0, 1]] * 4
    mat = Material(ka=1.0, kd=0.0, ks=0.0)
    strip = Draw(mesh=Mesh(positions=quad, colors=cols, normals=nrm, topology="strip"),
                 shading="flat", material=mat, state=RenderState(cull="back"))
    f = nb.render(scene([strip]))
    # both triangles are front-facing: the whole window is drawn
    assert coverage(f).all()
    # triangle 0 = (v0, v1, v2): provoking v2 (blue), lower-left; triangle 1 = (v2, v1, v3):
    # provoking v3 (yellow), upper-right
    np.testing.assert_array_equal(f.color[7, 0], [0, 0, 1, 1])
    np.testing.assert_array_equal(f.color[0, 7], [1, 1, 0, 1])
    # the same quad as a fan (v0, v1, v3, v2): triangles (v0,v1,v3), (v0,v3,v2)
    fan = Draw(mesh=Mesh(positions=quad, colors=cols, normals=nrm, indices=[0, 1, 3, 2],
                         topology="fan"), shading="flat", material=mat,
               state=RenderState(cull="back"))
    f = nb.render(scene([fan]))
    assert coverage(f).all()
    np.testing.assert_array_equal(f.color[7, 7], [1, 1, 0, 1])   # provoking v3
    np.testing.assert_array_equal(f.color[0, 0], [0, 0, 1, 1])   # provoking v2
    # a strip read with the odd triangle's order NOT swapped would be back-facing: culled
    f = nb.render(scene([Draw(mesh=Mesh(positions=quad, topology="strip"),
                              state=RenderState(cull="front"))]))
    assert not coverage(f).any()


# ---------------------------------------------------------------- depth

@pytest.mark.parametrize("func", DEPTH_FUNCS)
def test_depth_funcs(nb, func):
    clear = 0.5
    truth = {"never": (0, 0, 0), "less": (1, 0, 0), "equal": (0, 1, 0), "lequal": (1, 1, 0),
             "greater": (0, 0, 1), "notequal": (1, 0, 1), "gequal": (0, 1, 1),
             "always": (1, 1, 1)}[func]
    neighbour = {"less": "lequal", "lequal": "less", "greater": "gequal",
                 "gequal": "greater"}.get(func, func)
    off = DepthFuncOffByOne()
    for be, f_expect in ((nb, func), (off, neighbour)):
        expect = {"never": (0, 0, 0), "less": (1, 0, 0), "equal": (0, 1, 0),
                  "lequal": (1, 1, 0), "greater": (0, 0, 1), "notequal": (1, 0, 1),
                  "gequal": (0, 1, 1), "always": (1, 1, 1)}[f_expect]
        if be is nb:
            assert expect == truth
        for z, passes in zip((0.25, 0.5, 0.75), expect):
            quad = [[x, y, z] for x, y, _ in FULL_QUAD]
            fr = be.render(scene([unlit(quad, state=RenderState(depth_func=func))],
                                 width=2, height=2, clear_depth=clear, depth_format="d16"))
            assert bool(coverage(fr).all()) == bool(passes), (be.name, func, z)
            want = round(z * 65535) / 65535 if passes else round(clear * 65535) / 65535
            assert fr.depth[0, 0] == want


def test_depth_write_and_depth_test_flags(nb):
    near = [[x, y, 0.25] for x, y, _ in FULL_QUAD]
    far = [[x, y, 0.75] for x, y, _ in FULL_QUAD]
    # no depth write: the far quad is still drawn afterwards
    f = nb.render(scene([unlit(near, color=(1, 0, 0, 1), state=RenderState(depth_write=False)),
                         unlit(far, color=(0, 1, 0, 1))], width=2, height=2))
    assert (f.color[..., 1] == 1).all() and np.allclose(f.depth, round(0.75 * (2**24 - 1)) / (2**24 - 1))
    # depth test off: colour written, depth untouched
    f = nb.render(scene([unlit(far, state=RenderState(depth_test=False))], width=2, height=2))
    assert coverage(f).all() and (f.depth == 1.0).all()
    # later, nearer, wins; later, farther, loses
    f = nb.render(scene([unlit(far, color=(0, 1, 0, 1)), unlit(near, color=(1, 0, 0, 1)),
                         unlit(far, color=(0, 0, 1, 1))], width=2, height=2))
    assert (f.color[..., 0] == 1).all() and (f.color[..., 2] == 0).all()


def test_depth_quantisation_formats(nb):
    z = 0.3125       # z·65535 = 20479.6875: rounds up to 20480, no tie
    quad = [[x, y, z] for x, y, _ in FULL_QUAD]
    f16 = nb.render(scene([unlit(quad)], width=2, height=2, depth_format="d16"))
    assert (f16.depth == 20480 / 65535).all()
    f24 = nb.render(scene([unlit(quad)], width=2, height=2, depth_format="d24"))
    assert (f24.depth == round(z * (2**24 - 1)) / (2**24 - 1)).all()
    f32 = nb.render(scene([unlit(quad)], width=2, height=2, depth_format="d32f"))
    assert (f32.depth == z).all()
    # clear depth is quantised too
    fc = nb.render(scene([], width=2, height=2, depth_format="d16", clear_depth=0.123))
    assert (fc.depth == 8061 / 65535).all()   # 0.123·65535 = 8060.805
    # a tilted plane z = 0.25 + 0.25·x_ndc: linear in window space, quantised to d16
    tilt = [[x, y, 0.25 + 0.25 * x] for x, y, _ in FULL_QUAD]
    ft = nb.render(scene([unlit(tilt)], width=8, height=2, depth_format="d16"))
    xc = (np.arange(8) + 0.5) / 4 - 1
    np.testing.assert_array_equal(ft.depth[0], np.round((0.25 + 0.25 * xc) * 65535) / 65535)


def test_w_buffer_depth(nb):
    # clip-space positions with w = 2 everywhere: depth = (2 - 1)/(5 - 1) = 0.25 whatever z is
    quad = [[2 * x, 2 * y, 1.0, 2.0] for x, y, _ in FULL_QUAD]
    f = nb.render(scene([unlit(quad)], width=2, height=2, depth_mode="w", w_range=(1.0, 5.0),
                        depth_format="d24"))
    np.testing.assert_allclose(f.depth, 0.25, atol=2 / (2**24 - 1))


# ---------------------------------------------------------------- interpolation

def _perspective_triangle():
    """Window-space triangle (0,0), (8,0), (0,8) on 8×8 with w = 1, 4, 1 and red 0, 1, 0."""
    pts = [(0, 0), (8, 0), (0, 8)]
    ws = [1.0, 4.0, 1.0]
    pos = [[*(np.array(ndc(x, y, 8, 8)) * w), 0.5 * w, w] for (x, y), w in zip(pts, ws)]
    cols = [[0, 0, 0, 1], [1, 0, 0, 1], [0, 0, 0, 1]]
    return unlit(pos, colors=cols), ws


def test_perspective_correct_interpolation_at_a_known_pixel(nb):
    draw, ws = _perspective_triangle()
    f = nb.render(scene([draw], color_format="rgba32f"))
    fa = AffineInterpolation().render(scene([draw], color_format="rgba32f"))
    # pixel (3, 1): centre (3.5, 1.5), screen barycentrics of (0,0), (8,0), (0,8)
    l1, l2 = 3.5 / 8, 1.5 / 8
    l0 = 1 - l1 - l2
    persp = (l1 / ws[1]) / (l0 / ws[0] + l1 / ws[1] + l2 / ws[2])
    assert abs(f.color[1, 3, 0] - persp) < 1e-5
    assert abs(fa.color[1, 3, 0] - l1) < 1e-5
    assert abs(persp - l1) > 0.2
    # with w = 1 everywhere both agree (the variant changes nothing else)
    flat_w = unlit([[*ndc(x, y, 8, 8), 0.5] for x, y in [(0, 0), (8, 0), (0, 8)]],
                   colors=[[0, 0, 0, 1], [1, 0, 0, 1], [0, 0, 0, 1]])
    np.testing.assert_array_equal(nb.render(scene([flat_w])).color,
                                  AffineInterpolation().render(scene([flat_w])).color)


# ---------------------------------------------------------------- clipping

def test_vertex_behind_the_eye_draws_the_right_half(nb):
    # V3 has w < 0; the visible part of the triangle is x_ndc >= 0 at z_ndc = 0.5
    tri = [[0, 3, 0.5, 1], [0, -3, 0.5, 1], [1, 0, -0.25, -0.5]]
    f = nb.render(scene([unlit(tri)], width=8, height=6))
    expect = np.zeros((6, 8), bool)
    expect[:, 4:] = True
    np.testing.assert_array_equal(coverage(f), expect)
    np.testing.assert_allclose(f.depth[:, 4:], 0.5, atol=4 / (2**24 - 1))
    assert (f.depth[:, :4] == 1).all()
    # all three behind the eye: nothing
    behind = [[0, 3, 0.5, -1], [0, -3, 0.5, -1], [1, 0, -0.25, -0.5]]
    assert not coverage(nb.render(scene([unlit(behind)]))).any()


def test_near_and_far_planes_clip(nb):
    # z = x_ndc: only x >= 0 survives the near plane z >= 0
    ramp = [[x, y, x] for x, y, _ in FULL_QUAD]
    cov = coverage(nb.render(scene([unlit(ramp)])))
    np.testing.assert_array_equal(cov, np.broadcast_to(np.arange(8) >= 4, (8, 8)))
    # z = 2·x_ndc: only 0 <= x <= 0.5 survives near and far (x centres 0.125, 0.375)
    steep = [[x, y, 2 * x] for x, y, _ in FULL_QUAD]
    cov = coverage(nb.render(scene([unlit(steep)])))
    np.testing.assert_array_equal(cov, np.broadcast_to((np.arange(8) >= 4) & (np.arange(8) <= 5), (8, 8)))


# ---------------------------------------------------------------- shading

def test_lighting_values_by_hand(nb):
    nrm = [[0, 0, 1]] * 6
    mat = Material(color=(1.0, 0.5, 0.25, 1.0), ka=0.2, kd=0.6, ks=0.0)
    # directional light travelling -z: L = (0,0,1) = N, diffuse 1: rgb = C·(ka + kd)
    light = Light(direction=(0, 0, -1), color=(1, 1, 1))
    for shading in ("flat", "gouraud", "phong"):
        d = Draw(mesh=Mesh(positions=FULL_QUAD, normals=nrm), material=mat, shading=shading)
        f = nb.render(scene([d], lights=[light], color_format="rgba32f", width=4, height=4))
        np.testing.assert_allclose(f.color[2, 1], [0.8, 0.4, 0.2, 1.0], atol=1e-6)
    # light from behind the surface: ambient only, no highlight even with ks (spec: Lighting)
    back = Light(direction=(0, 0, 1))
    d = Draw(mesh=Mesh(positions=FULL_QUAD, normals=nrm), shading="phong",
             material=Material(ka=0.25, kd=0.5, ks=1.0, shininess=0.0))
    f = nb.render(scene([d], lights=[back], color_format="rgba32f", width=4, height=4))
    np.testing.assert_allclose(f.color[..., :3], 0.25, atol=1e-6)
    # specular with h = 0: max(0, R·V)^0 = 1 wherever N·L > 0 -> ka + kd·1 + ks·1, clamped
    d = Draw(mesh=Mesh(positions=FULL_QUAD, normals=nrm), shading="phong",
             material=Material(ka=0.1, kd=0.2, ks=0.3, shininess=0.0))
    f = nb.render(scene([d], lights=[light], color_format="rgba32f", width=4, height=4))
    np.testing.assert_allclose(f.color[..., :3], 0.6, atol=1e-6)


def test_point_light_specular_at_a_pixel(nb):
    # surface z = 0.5 (view space), normal +z, viewer at origin, point light at (0, 0, 2)
    nrm = [[0, 0, 1]] * 6
    mat = Material(color=(1, 1, 1, 1), ka=0.0, kd=0.5, ks=0.5, shininess=4.0)
    light = Light(type="point", position=(0, 0, 2), color=(1, 1, 1))
    d = Draw(mesh=Mesh(positions=FULL_QUAD, normals=nrm), shading="phong", material=mat)
    f = nb.render(scene([d], lights=[light], color_format="rgba32f", width=4, height=4))
    # pixel (2, 1): centre ndc (0.25, 0.25) -> P = (0.25, 0.25, 0.5)
    P = np.array([0.25, 0.25, 0.5])
    N = np.array([0, 0, 1.0])
    L = (np.array([0, 0, 2.0]) - P) / np.linalg.norm(np.array([0, 0, 2.0]) - P)
    V = -P / np.linalg.norm(P)
    R = 2 * N.dot(L) * N - L
    want = 0.5 * N.dot(L) + 0.5 * max(0.0, R.dot(V)) ** 4
    np.testing.assert_allclose(f.color[1, 2, :3], min(want, 1.0), atol=2e-6)


def test_phong_renormalises_the_interpolated_normal(nb):
    # normals tilted ±60° in x across the quad: halfway they average to a short vector
    s = np.sin(np.pi / 3)
    c = np.cos(np.pi / 3)
    pos = [[-1, -1, 0.5], [1, -1, 0.5], [1, 1, 0.5], [-1, 1, 0.5]]
    nrm = [[-s, 0, c], [s, 0, c], [s, 0, c], [-s, 0, c]]
    mesh = Mesh(positions=pos, normals=nrm, indices=[0, 1, 2, 0, 2, 3])
    d = Draw(mesh=mesh, shading="phong", material=Material(ka=0.0, kd=1.0, ks=0.0))
    sc = scene([d], lights=[Light(direction=(0, 0, -1))], color_format="rgba32f")
    f = nb.render(sc)
    g = NoPhongRenormalize().render(sc)
    # pixel (4, 3): x_ndc = 0.125: N ∝ (0.125·s, 0, c) renormalised; N·L = N_z
    nz = c / np.hypot(0.125 * s, c)
    assert abs(f.color[3, 4, 0] - nz) < 1e-5
    assert abs(g.color[3, 4, 0] - c) < 1e-5            # unnormalised: N_z stays cos 60°
    # unlit and gouraud scenes are identical under the variant
    dg = Draw(mesh=mesh, shading="gouraud", material=Material(ka=0.0, kd=1.0))
    sg = scene([dg], lights=[Light(direction=(0, 0, -1))])
    np.testing.assert_array_equal(nb.render(sg).color, NoPhongRenormalize().render(sg).color)


def test_transposed_matrices_variant(nb):
    # a translation in the fourth row moves the triangle right by one NDC unit
    model = np.eye(4)
    model[3, 0] = 1.0
    d = Draw(mesh=Mesh(positions=CCW), model=model)
    f = nb.render(scene([d]))
    cov = coverage(f)
    assert cov[:, 6:].any() and not cov[:, :4].any()
    g = TransposedMatrices().render(scene([d]))
    assert not np.array_equal(coverage(g), cov)
    # symmetric matrices are their own transpose: identical images
    sym = Draw(mesh=Mesh(positions=CCW), model=np.diag([1.5, 0.5, 1.0, 1.0]))
    np.testing.assert_array_equal(nb.render(scene([sym])).color,
                                  TransposedMatrices().render(scene([sym])).color)


def test_blind_spot_variants_by_hand(nb):
    # truncation: 0.5·255 = 127.5 stores 127, not 128; an exact level is unchanged
    sc = scene([unlit(FULL_QUAD, color=(0.5, 0.2, 1.0, 1.0))], width=2, height=2)
    assert (nb.render(sc).color[0, 0] * 255).round().tolist() == [128, 51, 255, 255]
    assert (TruncatedColor().render(sc).color[0, 0] * 255).round().tolist() == [127, 51, 255, 255]
    # coverage epsilon: an edge 1/128 pixel right of the sample centres x = 2.5 covers them
    # only when samples up to 1/64 pixel outside count (the edge is on the 8-bit grid)
    x = 2.5 + 2 / 256
    rect = wtri([(x, 0), (8, 0), (8, 4), (x, 0), (8, 4), (x, 4)], 8, 4)
    assert not coverage(nb.render(scene([unlit(rect)], width=8, height=4)))[:, 2].any()
    assert coverage(CoverageEpsilon().render(scene([unlit(rect)], width=8, height=4)))[:, 2].all()
    # normals under diag(2, 1, 1): the inverse transpose takes (1, 1, 0)/√2 to ∝ (0.5, 1, 0), the
    # matrix itself to ∝ (2, 1, 0); a light along +x shows N_x as the diffuse term
    n = [[2 ** -0.5, 2 ** -0.5, 0.0]] * 6
    lit = Draw(mesh=Mesh(positions=FULL_QUAD, normals=n), model=np.diag([2.0, 1.0, 1.0, 1.0]), shading="flat",
               material=Material(ka=0.0, kd=1.0, ks=0.0))
    sc = scene([lit], lights=[Light(direction=(-1, 0, 0))], color_format="rgba32f", width=2, height=2)
    np.testing.assert_allclose(nb.render(sc).color[0, 0, 0], 0.5 / np.hypot(0.5, 1), atol=1e-6)
    np.testing.assert_allclose(ModelViewNormals().render(sc).color[0, 0, 0], 2 / np.hypot(2, 1), atol=1e-6)
    # depth: z/w linear in window space, or (the bug) perspective-correct, differ where w varies
    tri = [[-1, -1, 0.1, 1.0], [4, -4, 3.6, 4.0], [-1, 1, 0.1, 1.0]]
    sc = scene([unlit(tri)], width=8, height=8)
    a, b = nb.render(sc).depth, PerspectiveDepth().render(sc).depth
    assert np.abs(a - b).max() > 0.05
    flat = scene([unlit(CCW)], width=8, height=8)                           # w = 1: no difference
    np.testing.assert_array_equal(nb.render(flat).depth, PerspectiveDepth().render(flat).depth)
    # light from behind (N·L < 0) with h = 0: the highlight max(0, R·V)^0 = 1 only without the gate
    nrm = [[0, 0, 1]] * 6
    back = Draw(mesh=Mesh(positions=FULL_QUAD, normals=nrm), shading="phong",
                material=Material(ka=0.25, kd=0.5, ks=0.5, shininess=0.0))
    sc = scene([back], lights=[Light(direction=(0, 0, 1))], color_format="rgba32f", width=2, height=2)
    np.testing.assert_allclose(nb.render(sc).color[..., :3], 0.25, atol=1e-6)
    np.testing.assert_allclose(UngatedSpecular().render(sc).color[..., :3], 0.75, atol=1e-6)
    # specular × material colour: ka + kd + ks with h = 0 and C = (1, 0.5, 0.25)
    front = Draw(mesh=Mesh(positions=FULL_QUAD, normals=nrm), shading="gouraud",
                 material=Material(color=(1.0, 0.5, 0.25, 1.0), ka=0.1, kd=0.2, ks=0.3, shininess=0.0))
    sc = scene([front], lights=[Light(direction=(0, 0, -1))], color_format="rgba32f", width=2, height=2)
    np.testing.assert_allclose(nb.render(sc).color[0, 0, :3], [0.6, 0.45, 0.375], atol=1e-6)
    np.testing.assert_allclose(SpecularTimesMaterial().render(sc).color[0, 0, :3], [0.6, 0.3, 0.15], atol=1e-6)


# ---------------------------------------------------------------- supersampling

def test_supersample_resolves_a_half_covered_pixel(nb):
    # vertical edge at window x = 2.5: pixel 2 has 2 of 4 samples (k = 2) covered
    rect = wtri([(2.5, 0), (8, 0), (8, 4), (2.5, 0), (8, 4), (2.5, 4)], 8, 4)
    f = nb.render(scene([unlit(rect)], width=8, height=4, supersample=2))
    np.testing.assert_array_equal(f.color[0, :, 0],
                                  np.float32(np.array([0, 0, 128, 255, 255, 255, 255, 255]) / 255))
    assert f.color.shape == (4, 8, 4)
    np.testing.assert_allclose(f.depth[0, 2], (1.0 + 0.5) / 2, atol=1e-6)


# ---------------------------------------------------------------- robustness

def test_hostile_input_stays_finite(nb):
    big = 1e30
    meshes = [
        [[big, 0, 0], [0, big, 0], [-big, -big, -1]],
        [[big, big, big], [-big, big, -big], [big, -big, big]],
        [[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0]],            # all w = 0
        [[1e30, 1e30, 1e30, -1e30], [1, 2, 3, 0], [-1e30, 1e30, 0, 1e-30]],
        [[-1e-30, 0, 0.5], [1e-30, 0, 0.5], [0, 1e-30, 0.5]],
    ]
    proj = np.eye(4) * 1e30
    for pos in meshes:
        for shading in ("unlit", "phong", "gouraud"):
            m = Mesh(positions=pos, normals=[[1e30, 0, 0]] * 3, topology="fan")
            for tg in ({"width": 1, "height": 1}, {"width": 5, "height": 3, "supersample": 3,
                                                    "depth_mode": "w", "w_range": (0, 1e30)}):
                for p in (np.eye(4), proj):
                    sc = scene(None, passes=(Pass(projection=p, draws=(
                        Draw(mesh=m, shading=shading),
                        Draw(mesh=Mesh(positions=np.zeros((0, 4))))),
                        lights=(Light(type="point", position=(1e30, 0, 0)),)),), **tg)
                    f = nb.render(sc)
                    assert np.isfinite(f.color).all() and np.isfinite(f.depth).all()
                    assert f.color.min() >= 0 and f.color.max() <= 1
    # a pass with no draws at all
    f = nb.render(scene([]))
    assert (f.color == np.float32([0, 0, 0, 1])).all()


def test_variants_agree_with_the_backend_away_from_their_bug(nb):
    # an unlit, depth-separated, orthographic scene with no sample on an edge and only
    # symmetric matrices: no planted bug is reachable, every variant draws the same image
    tri = wtri([(0.3, 0.2), (7.1, 1.3), (2.2, 6.9)], 8, 8, z=0.5)
    tri2 = wtri([(1.1, 7.6), (7.7, 0.4), (7.8, 7.7)], 8, 8, z=0.25)
    sc = scene([unlit(tri, color=(1, 0, 0, 1)), unlit(tri2, color=(0, 1, 0, 1))])
    want = nb.render(sc)
    for cls in PLANTED:
        got = cls().render(sc)
        np.testing.assert_array_equal(got.color, want.color, err_msg=cls.__name__)
        np.testing.assert_array_equal(got.depth, want.depth, err_msg=cls.__name__)


def test_later_features_are_unsupported(nb, monkeypatch):
    # a field the core pipeline does not know, set to a non-default value, is refused
    import dataclasses
    from backends.numba_backend import backend as mod

    @dataclasses.dataclass(frozen=True, eq=False)
    class FancyState(RenderState):
        logic_op: str = "copy"

    monkeypatch.setitem(mod._KNOWN_FIELDS, FancyState, mod._KNOWN_FIELDS[RenderState])
    d = Draw(mesh=Mesh(positions=CCW), state=FancyState(logic_op="xor"))
    with pytest.raises(Unsupported):
        nb.render(scene([d]))
    d = Draw(mesh=Mesh(positions=CCW), state=FancyState())
    assert coverage(nb.render(scene([d]))).any()
