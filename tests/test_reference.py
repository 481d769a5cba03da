"""The float64 reference against closed-form results (never against a backend).

Each test builds a Scene by hand, works the expected value out on paper (in the comments and
in plain numpy below), and asserts on the reference's numbers.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from conformance.contract.precision import Precision
from conformance.contract.scene import Draw, Light, Material, Mesh, Pass, RenderState, Scene, Target
from reference import Expectation, compilation_count, render

W = H = 16          # most tests: one small target, so the whole file compiles few programs

RED, GREEN, BLUE, WHITE = (1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 1, 1)


def scene(*draws, target=None, passes=None, **pass_kw) -> Scene:
    target = target or Target(width=W, height=H)
    passes = passes or (Pass(draws=tuple(draws), **pass_kw),)
    return Scene(target=target, passes=passes)


def tri(points, color=WHITE, colors=None, **draw_kw) -> Draw:
    colors = colors if colors is not None else [color] * len(points)
    return Draw(mesh=Mesh(positions=points, colors=colors), **draw_kw)


def quad(x0, y0, x1, y1, z=0.5, color=WHITE, **draw_kw) -> Draw:
    """Axis-aligned rectangle in NDC as two CCW triangles sharing the diagonal."""
    p = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y0, z), (x1, y1, z), (x0, y1, z)]
    return tri(p, color=color, **draw_kw)


def covered(e: Expectation, color) -> np.ndarray:
    return np.all(np.isclose(e.color, np.asarray(color, float)), axis=-1)


def ndc_of_pixel(i, j, width=W, height=H):
    """NDC of pixel (column i, row j)'s centre (spec §Clipping and the window)."""
    return 2 * (i + 0.5) / width - 1, 1 - 2 * (j + 0.5) / height


# ---------------------------------------------------------------- coverage


def test_full_window_quad_covers_every_pixel_exactly_once():
    lower = [(-1, -1, 0.5), (1, -1, 0.5), (1, 1, 0.5)]
    upper = [(-1, -1, 0.5), (1, 1, 0.5), (-1, 1, 0.5)]
    a = render(scene(tri(lower, RED)))
    b = render(scene(tri(upper, GREEN)))
    both = render(scene(tri(lower, RED), tri(upper, GREEN)))
    in_a, in_b = covered(a, RED), covered(b, GREEN)
    assert not np.any(in_a & in_b), "a pixel on the diagonal was drawn by both triangles"
    assert np.all(in_a | in_b), "a pixel was drawn by neither triangle"
    assert np.all(covered(both, RED) | covered(both, GREEN))
    # The diagonal pixels (centre exactly on the shared edge) belong to the lower-right
    # triangle: its interior lies to the right of the edge, a left edge (top-left rule).
    diag = [(i, H - 1 - i) for i in range(W)]
    assert all(in_a[j, i] for i, j in diag)
    assert in_a.sum() == W * (W + 1) // 2
    # Every vertex lies on the grid inside the window: nothing the backend may move.
    assert not both.ambiguous.any()
    assert both.info["exact_triangles"] == 2


def test_top_left_rule_on_a_vertical_and_a_horizontal_shared_edge():
    # A vertical edge through the centres of pixel column 8 (x_win = 8.5, NDC 1/16) shared by
    # two rectangles: it is the right rectangle's left edge, so column 8 is blue, in any order.
    x = 2 * 8.5 / W - 1
    left, right = quad(-1, -1, x, 1, color=RED), quad(x, -1, 1, 1, color=BLUE)
    for order in ((left, right), (right, left)):
        e = render(scene(*order))
        assert covered(e, BLUE)[:, 8:].all() and covered(e, RED)[:, :8].all()
        assert not e.ambiguous.any()
    # A horizontal edge through the centres of row 8 (y_win = 8.5, NDC −1/16): it is the top
    # edge of the rectangle below it in the window, which therefore owns the row.
    y = 1 - 2 * 8.5 / H
    top, bottom = quad(-1, y, 1, 1, color=RED), quad(-1, -1, 1, y, color=BLUE)
    for order in ((top, bottom), (bottom, top)):
        e = render(scene(*order))
        assert covered(e, BLUE)[8:].all() and covered(e, RED)[:8].all()
        assert not e.ambiguous.any()


def test_bottom_right_rule_would_be_caught():
    """The candidates must not excuse a wrong fill rule on an exact edge: the only legal
    colour of the edge column is the rule's."""
    x = 2 * 8.5 / W - 1
    e = render(scene(quad(-1, -1, x, 1, color=RED), quad(x, -1, 1, 1, color=BLUE)))
    wrong = e.color.copy()
    wrong[:, 8] = RED
    ok = np.any(np.all(np.abs(e.color_candidates - wrong[None]) <= e.color_tolerance[None], axis=-1), axis=0)
    assert not ok[:, 8].any()


def test_known_rotation_moves_a_triangle_into_the_second_quadrant():
    # Row-vector R_z(90°): rows (cos, sin), (−sin, cos): (x, y) → (−y, x).
    a = math.pi / 2
    rz = np.eye(4)
    rz[0, :2] = (math.cos(a), math.sin(a))
    rz[1, :2] = (-math.sin(a), math.cos(a))
    pts = [(0.125, 0.125, 0.5), (0.875, 0.125, 0.5), (0.125, 0.875, 0.5)]   # first quadrant
    rotated = render(scene(tri(pts, RED, model=rz)))
    by_hand = render(scene(tri([(-y, x, z) for x, y, z in pts], RED)))
    got = covered(rotated, RED)
    assert got.sum() > 20
    assert not got[:, W // 2:].any() and not got[H // 2:, :].any()     # only the top-left quadrant
    assert np.array_equal(got, covered(by_hand, RED))


def test_lecture_projection_of_a_triangle_and_its_depth():
    # T·P with z_fr = 1: (x, y, z, 1) → (x, y, z − z_fr, z/z_fr); at z = 2 the NDC point is
    # (x/2, y/2) and its depth (z − z_fr)·z_fr/z = 1/2.
    z_fr = 1.0
    tp = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1 / z_fr], [0, 0, -z_fr, 0]], float)
    pts = [(0, 0, 2), (1, 0, 2), (0, 1, 2)]       # → NDC (0,0), (.5,0), (0,.5)
    target = Target(width=64, height=64, depth_format="d32f")
    e = render(scene(tri(pts, GREEN), target=target, projection=tp))
    # Window: (32, 32), (48, 32), (32, 16). Centres strictly inside: i ≥ 32, j ≤ 31 and
    # (i − 32) + (31 − j) ≤ 14; the hypotenuse is a right edge, so its centres are out.
    got = covered(e, GREEN)
    want = np.zeros((64, 64), bool)
    for j in range(64):
        for i in range(64):
            want[j, i] = i >= 32 and j <= 31 and (i - 32) + (31 - j) <= 14
    assert want.sum() == 120
    assert np.array_equal(got, want)
    assert np.all(e.depth[want] == 0.5)
    assert np.all(e.depth[~want] == 1.0)


# ---------------------------------------------------------------- lighting


def _lit_pixel(shading, light, target_format="rgba32f"):
    """A 1×1 target looking at the plane z = 0.5 under the identity projection: the sample is
    at view-space P = (0, 0, 0.5), so V = (0, 0, −1); the normal faces the viewer."""
    n = [(0, 0, -1)] * 3
    mat = Material(color=(0.8, 0.6, 0.4, 1.0), ka=0.1, kd=0.5, ks=0.3, shininess=2.0)
    big = [(-4, -4, 0.5), (4, -4, 0.5), (0, 4, 0.5)]
    d = Draw(mesh=Mesh(positions=big, normals=n), material=mat, shading=shading)
    target = Target(width=1, height=1, color_format=target_format, depth_format="none")
    return render(scene(d, target=target, lights=(light,)))


def _phong_by_hand(P, N, C, CL, L_of, ka, kd, ks, h):
    """The lecture's formula, written out once more in plain numpy for the expected values."""
    N = N / np.linalg.norm(N)
    V = -P / np.linalg.norm(P)
    L = L_of(P)
    nl = N.dot(L)
    R = 2 * nl * N - L
    spec = max(R.dot(V), 0.0) ** h if nl > 0 else 0.0
    return np.clip(C * ka + C * CL * kd * max(nl, 0.0) + CL * ks * spec, 0, 1)


LIGHTS = {
    "directional": (Light(type="directional", direction=(1, 0, 1), color=(1, 0.5, 1)),
                    lambda P: -np.array([1, 0, 1]) / math.sqrt(2)),
    "point": (Light(type="point", position=(0.5, 0, 0), color=(1, 0.5, 1)),
              lambda P: (np.array([0.5, 0, 0]) - P) / np.linalg.norm(np.array([0.5, 0, 0]) - P)),
}


@pytest.mark.parametrize("kind", ["directional", "point"])
def test_phong_value_worked_by_hand(kind):
    # At the sample P = (0, 0, 0.5), V = (0, 0, −1), N = (0, 0, −1). Directional:
    # L = −normalize((1,0,1)) = (−1,0,−1)/√2; point at (.5,0,0): L = normalize((.5,0,0) − P)
    # = (1,0,−1)/√2. Either way N·L = 1/√2 and R = 2(N·L)N − L gives R·V = 1/√2, so with h = 2
    # the specular factor is 1/2:  rgb = C·ka + C·C_L·kd/√2 + C_L·ks/2.
    C, CL = np.array([0.8, 0.6, 0.4]), np.array([1, 0.5, 1])
    s = 1 / math.sqrt(2)
    want = C * 0.1 + C * CL * 0.5 * s + CL * 0.3 * 0.5
    np.testing.assert_allclose(want, [0.512843, 0.241066, 0.331421], atol=1e-6)
    e = _lit_pixel("phong", LIGHTS[kind][0])
    np.testing.assert_allclose(e.color[0, 0, :3], want, atol=1e-6)
    assert e.color[0, 0, 3] == 1.0


@pytest.mark.parametrize("kind", ["directional", "point"])
def test_flat_and_gouraud_light_the_vertices(kind):
    # The pixel centre (0, 0) has barycentrics (1/4, 1/4, 1/2) in the triangle
    # (−4,−4), (4,−4), (0,4); Gouraud blends the three vertex colours with them, flat takes
    # the provoking (last) vertex's.
    light, L_of = LIGHTS[kind]
    C, CL = np.array([0.8, 0.6, 0.4]), np.array([1, 0.5, 1])
    verts = [np.array(p, float) for p in ((-4, -4, 0.5), (4, -4, 0.5), (0, 4, 0.5))]
    lit = [_phong_by_hand(P, np.array([0, 0, -1.0]), C, CL, L_of, 0.1, 0.5, 0.3, 2.0) for P in verts]
    gouraud = 0.25 * lit[0] + 0.25 * lit[1] + 0.5 * lit[2]
    np.testing.assert_allclose(_lit_pixel("gouraud", light).color[0, 0, :3], gouraud, atol=1e-6)
    np.testing.assert_allclose(_lit_pixel("flat", light).color[0, 0, :3], lit[2], atol=1e-6)
    # and they differ from per-pixel Phong here (the highlight depends on V and L per point)
    phong = _lit_pixel("phong", light).color[0, 0, :3]
    assert np.abs(phong - gouraud).max() > 0.01


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_normals_follow_the_inverse_transpose(shading):
    # Model S = diag(1, 2, 1). n = (0, 1, −1)/√2 becomes n·(S⁻¹)ᵀ = (0, ½, −1)/√2, normalised
    # (0, 1, −2)/√5; light head-on (L = (0, 0, −1)): N·L = 2/√5 ≈ 0.894. (n·S would give 1/√5.)
    n = np.array([0, 1, -1]) / math.sqrt(2)
    d = Draw(mesh=Mesh(positions=[(-4, -4, 0.5), (4, -4, 0.5), (0, 4, 0.5)], normals=[n] * 3),
             model=np.diag([1.0, 2.0, 1.0, 1.0]), shading=shading,
             material=Material(ka=0.0, kd=1.0, ks=0.0))
    target = Target(width=1, height=1, color_format="rgba32f", depth_format="none")
    e = render(scene(d, target=target, lights=(Light(direction=(0, 0, 1)),)))
    np.testing.assert_allclose(e.color[0, 0, :3], 2 / math.sqrt(5), atol=1e-6)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_no_highlight_from_a_light_behind_the_surface(shading):
    # The normal (0,0,1) faces away from the viewer; L = (.985, 0, −.174) makes N·L < 0, yet
    # its mirror R = (−.985, 0, −.174) points at the viewer for points near x = 2.83 (V ≈ R),
    # so without the N·L > 0 rule (R·V)^h would light them. Only the ambient term remains.
    L = np.array([0.985, 0.0, -0.174])
    light = Light(type="directional", direction=(-L).tolist())
    pts = [(1.6, -2, 0.5), (3.8, -2, 0.5), (2.7, 2, 0.5)]
    mat = Material(color=(1, 1, 1, 1), ka=0.1, kd=0.5, ks=1.0, shininess=1.0)
    d = Draw(mesh=Mesh(positions=pts, normals=[(0, 0, 1)] * 3), material=mat, shading=shading)
    target = Target(width=W, height=H, color_format="rgba32f", clear_color=(0, 0, 0, 0))
    e = render(scene(d, target=target, lights=(light,), projection=np.diag([0.25, 1, 1, 1.0])))
    drawn = e.color[..., 3] > 0
    assert drawn.sum() > 20
    np.testing.assert_allclose(e.color[drawn][:, :3], 0.1, atol=1e-7)


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_a_light_exactly_at_the_terminator_may_go_either_way(shading):
    # N = (0,0,−1), L = (1,0,0): N·L = 0 exactly, so the spec's rule gives no highlight; yet
    # R = −L points at the viewer for x > 0 (R·V = x/|P|), and a float backend's N·L may come
    # out a hair positive: those pixels are ambiguous, and a candidate shows the highlight.
    mat = Material(color=(1, 1, 1, 1), ka=0.1, kd=0.5, ks=0.5, shininess=1.0)
    pts = [(-4, -4, 0.5), (4, -4, 0.5), (0, 4, 0.5)]
    d = Draw(mesh=Mesh(positions=pts, normals=[(0, 0, -1)] * 3), material=mat, shading=shading)
    target = Target(width=W, height=H, color_format="rgba32f")
    e = render(scene(d, target=target, lights=(Light(direction=(-1, 0, 0)),)))
    np.testing.assert_allclose(e.color[..., :3], 0.1, atol=1e-7)
    right = np.zeros((H, W), bool)
    right[:, W // 2 + 1:] = True
    if shading == "gouraud":       # the vertex (4, −4) has R·V > 0: its variant tints all pixels
        assert e.ambiguous.all()
    else:
        assert e.ambiguous[right].all()
        assert np.all(e.color_candidates[:, :, : W // 2, :3] <= 0.1 + 1e-7)     # x < 0: R·V < 0
        j, i = 5, 12
        X, Y = ndc_of_pixel(i, j)
        want = 0.1 + 0.5 * X / math.sqrt(X * X + Y * Y + 0.25)
        assert np.any(np.abs(e.color_candidates[:, j, i, 0] - want) < 1e-6)


def test_flat_gouraud_phong_differ_in_the_known_direction():
    # A triangle whose vertex normals lean outwards by 60°; light head-on, viewer far enough
    # (z = 5) that V stays within ~10° of −z. Near the centre the interpolated normal faces
    # the viewer and Phong shows a highlight; at every vertex R is 120° off −z, so Gouraud's
    # and flat's specular is 0 and they keep the diffuse kd·C·cos 60° = 0.05 everywhere.
    pts = [(-0.9, -0.9, 5.0), (0.9, -0.9, 5.0), (0.0, 0.9, 5.0)]
    centre = np.mean(np.array(pts)[:, :2], axis=0)
    t = math.radians(60)
    normals = []
    for p in pts:
        d = (np.array(p[:2]) - centre) / np.linalg.norm(np.array(p[:2]) - centre)
        normals.append((math.sin(t) * d[0], math.sin(t) * d[1], -math.cos(t)))
    mat = Material(color=(0.5, 0.5, 0.5, 1), ka=0.0, kd=0.2, ks=1.0, shininess=64)
    light = Light(type="directional", direction=(0, 0, 1))
    target = Target(width=32, height=32, color_format="rgba32f", depth_format="none",
                    clear_color=(0, 0, 0, 0))
    proj = np.diag([1.0, 1.0, 0.1, 1.0])                          # z_ndc = z/10: inside the box
    out = {}
    for shading in ("flat", "gouraud", "phong"):
        d = Draw(mesh=Mesh(positions=pts, normals=normals), material=mat, shading=shading)
        out[shading] = render(scene(d, target=target, lights=(light,), projection=proj))
    mask = out["flat"].color[..., 3] > 0
    assert mask.sum() > 200
    for shading in ("flat", "gouraud"):
        np.testing.assert_allclose(out[shading].color[mask][:, :3], 0.05, atol=1e-9)
    j, i = 20, 16                                                  # the pixel at the centroid
    assert out["phong"].color[j, i, 0] > out["gouraud"].color[j, i, 0] + 0.3
    assert out["phong"].color[mask][:, 0].max() > 0.5
    assert out["phong"].color[mask][:, 0].min() < 0.1              # the highlight fades outwards
    # the highlight is steep: the sensitivity widens Phong's tolerance beyond the flat image's
    assert out["phong"].color_tolerance[mask].max() > out["flat"].color_tolerance[mask].max() + 1e-4


# ---------------------------------------------------------------- depth


@pytest.mark.parametrize("func, second_wins", [
    ("never", {0.25: False, 0.5: False, 0.75: False}),
    ("less", {0.25: True, 0.5: False, 0.75: False}),
    ("equal", {0.25: False, 0.5: True, 0.75: False}),
    ("lequal", {0.25: True, 0.5: True, 0.75: False}),
    ("greater", {0.25: False, 0.5: False, 0.75: True}),
    ("notequal", {0.25: True, 0.5: False, 0.75: True}),
    ("gequal", {0.25: False, 0.5: True, 0.75: True}),
    ("always", {0.25: True, 0.5: True, 0.75: True}),
])
def test_depth_compare_functions(func, second_wins):
    first = quad(-1, -1, 1, 1, z=0.5, color=RED)
    for z, wins in second_wins.items():
        second = quad(-1, -1, 1, 1, z=z, color=BLUE, state=RenderState(depth_func=func))
        e = render(scene(first, second))
        assert covered(e, BLUE if wins else RED).all(), (func, z)
        # the stored depth is the winner's (d24: nearest k/(2^24 − 1))
        stored = z if wins else 0.5
        np.testing.assert_allclose(e.depth, np.round(stored * (2**24 - 1)) / (2**24 - 1), rtol=0, atol=0)


def test_depth_write_off_and_test_off():
    first = quad(-1, -1, 1, 1, z=0.5, color=RED, state=RenderState(depth_write=False))
    second = quad(-1, -1, 1, 1, z=0.75, color=BLUE)
    e = render(scene(first, second))
    assert covered(e, BLUE).all()                       # 0.75 < cleared 1.0: the first never wrote
    third = quad(-1, -1, 1, 1, z=0.9, color=GREEN, state=RenderState(depth_test=False))
    e = render(scene(first, second, third))
    assert covered(e, GREEN).all()
    assert np.allclose(e.depth, round(0.75 * (2**24 - 1)) / (2**24 - 1))  # untested: not written


def test_d16_quantisation_value():
    target = Target(width=W, height=H, depth_format="d16")
    e = render(scene(quad(-1, -1, 1, 1, z=0.123), target=target))
    # 0.123 · 65535 = 8060.805 → 8061
    assert np.all(e.depth == 8061 / 65535)
    np.testing.assert_allclose(e.depth_tolerance, 2.0 / 65535, atol=1e-8)   # 2 steps, flat plane


def test_w_buffer_depth_value():
    # Perspective with w = z_view (P[2,3] = 1): a triangle in the plane z = 3 − x (tilted),
    # w_range = (1, 5): depth = (w − 1)/4 with w the view z of the point seen at the pixel.
    proj = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0.5, 1], [0, 0, 0, 0]], float)
    pts = [(-3, -3, 6), (2, -2, 1), (0, 3, 3)]          # all on z = 3 − x
    target = Target(width=W, height=H, depth_format="d32f", depth_mode="w", w_range=(1, 5))
    e = render(scene(tri(pts, RED), target=target, projection=proj))
    drawn = covered(e, RED)
    assert drawn.sum() > 30
    for j, i in zip(*np.nonzero(drawn)):
        X, Y = ndc_of_pixel(i, j)
        # ray (X t, Y t, t) meets z = 3 − x at t = 3/(1 + X)
        w = 3 / (1 + X)
        want = np.float32(min(max((w - 1) / 4, 0), 1))
        assert e.depth[j, i] == pytest.approx(float(want), abs=2e-7)


def test_clear_lists_and_passes():
    target = Target(width=W, height=H, clear_color=(0.2, 0.2, 0.2, 1))
    p1 = Pass(draws=(quad(-1, -1, 1, 1, z=0.25, color=RED),))
    p2 = Pass(draws=(quad(-1, -1, 0, 1, z=0.5, color=BLUE),), clear=("color",))   # keeps depth
    e = render(Scene(target=target, passes=(p1, p2)))
    grey = (51 / 255,) * 3 + (1,)                                      # 0.2 · 255 = 51
    assert covered(e, grey).all()                                      # blue failed the depth test
    p2 = Pass(draws=(quad(-1, -1, 0, 1, z=0.5, color=BLUE),), clear=("depth",))
    e = render(Scene(target=target, passes=(p1, p2)))
    assert covered(e, BLUE)[:, :W // 2].all() and covered(e, RED)[:, W // 2:].all()
    empty = Pass(draws=(), clear=("color", "depth"))
    e = render(Scene(target=target, passes=(p1, empty)))
    assert np.all(e.depth == 1.0)


def test_depth_ties_are_ambiguous_under_the_declared_depth_error():
    # Two coplanar but different triangulations of one square: `less` rejects the second in
    # exact arithmetic, but a backend's depths for different triangles may differ by a step:
    # the candidates must allow both (z-fighting).
    first = quad(-1, -1, 1, 1, z=0.5, color=RED)
    p = [(-1, -1, 0.5), (1, -1, 0.5), (-1, 1, 0.5), (1, -1, 0.5), (1, 1, 0.5), (-1, 1, 0.5)]
    other = tri(p, BLUE)                                   # split along the other diagonal
    e = render(scene(first, other))
    assert covered(e, RED).all()
    assert e.ambiguous.all()
    assert np.any(np.all(e.color_candidates == np.asarray(BLUE, float), axis=-1), axis=0).all()
    # well separated depths are not ambiguous
    e = render(scene(first, quad(-1, -1, 1, 1, z=0.6, color=BLUE)))
    assert not e.ambiguous.any()


@pytest.mark.parametrize("func, second_wins", [("less", False), ("lequal", True),
                                               ("greater", False), ("gequal", True),
                                               ("equal", True), ("notequal", False)])
def test_identical_geometry_drawn_twice_ties_exactly(func, second_wins):
    # GL's invariance rule: the same vertices through the same matrices give the same depths,
    # so `less` and `lequal` (say) must be told apart on a redraw: no candidate excuses either.
    first = quad(-0.5, -1, 1, 1, z=0.3, color=RED)
    again = quad(-0.5, -1, 1, 1, z=0.3, color=BLUE, state=RenderState(depth_func=func))
    e = render(scene(first, again))
    win, lose = (BLUE, RED) if second_wins else (RED, BLUE)
    assert covered(e, win)[:, 4:].all()
    assert not e.ambiguous.any()
    assert not np.any(np.all(e.color_candidates == np.asarray(lose, float), axis=-1)[:, :, 4:])


# ---------------------------------------------------------------- interpolation and clipping


def test_perspective_correct_interpolation_at_a_pixel():
    # Clip-space vertices with different w; colours red, green, blue.
    clip = np.array([(-0.8, -0.8, 0.2, 1.0), (1.6, -1.6, 1.0, 2.0), (0.0, 3.2, 2.0, 4.0)])
    target = Target(width=W, height=H, color_format="rgba32f", depth_format="d32f")
    e = render(scene(tri(clip.tolist(), colors=[RED, GREEN, BLUE]), target=target))
    i, j = 9, 7
    X, Y = ndc_of_pixel(i, j)
    ndc = clip[:, :2] / clip[:, 3:]
    # screen-space barycentrics of (X, Y) in the projected triangle
    T = np.array([[ndc[0, 0] - ndc[2, 0], ndc[1, 0] - ndc[2, 0]],
                  [ndc[0, 1] - ndc[2, 1], ndc[1, 1] - ndc[2, 1]]])
    s01 = np.linalg.solve(T, [X - ndc[2, 0], Y - ndc[2, 1]])
    sigma = np.array([s01[0], s01[1], 1 - s01.sum()])
    assert np.all(sigma > 0.05)                                   # well inside
    b = (sigma / clip[:, 3]) / np.sum(sigma / clip[:, 3])         # a/w and 1/w, then divide
    want = b                                                       # red, green, blue weights
    np.testing.assert_allclose(e.color[j, i, :3], want, atol=1e-6)
    affine = sigma
    assert np.abs(affine - want).max() > 0.05                      # the test can tell them apart
    # depth: z_ndc interpolated linearly in screen space
    zn = np.sum(sigma * clip[:, 2] / clip[:, 3])
    assert e.depth[j, i] == pytest.approx(float(np.float32(zn)), abs=1e-7)


def test_clipping_a_triangle_with_a_vertex_behind_the_eye():
    # Lecture projection with z_fr = 1 (w = z_view, z_clip = z_view − 1): the near plane is
    # z_view = 1. Vertex C is behind the eye. Clipping by hand at z = 1: A→C at t = 1/3 gives
    # (−2/3, −1/3, 1), B→C gives (2/3, −1/3, 1): the visible part projects to the trapezoid
    # (−.5,−.5), (.5,−.5), (2/3,−1/3), (−2/3,−1/3). Its plane is 3y + 2z = 1, so along the ray
    # through NDC (X, Y) the depth is z_ndc = 1 − 1/z_view = −1 − 3Y.
    tp = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, -1, 0]], float)
    pts = [(-1, -1, 2), (1, -1, 2), (0, 1, -1)]
    size = 64
    target = Target(width=size, height=size, depth_format="d32f")
    e = render(scene(tri(pts, GREEN), target=target, projection=tp))
    drawn = covered(e, GREEN)
    margin = 1e-6
    checked = 0
    for j in range(size):
        for i in range(size):
            X, Y = ndc_of_pixel(i, j, size, size)
            # the slanted sides pass through (±.5, −.5) and (±2/3, −1/3): |X| = 1 + Y
            inside = -0.5 + margin < Y < -1 / 3 - margin and abs(X) < 1 + Y - margin
            outside = Y < -0.5 - margin or Y > -1 / 3 + margin or abs(X) > 1 + Y + margin
            if inside:
                assert drawn[j, i], (i, j)
                assert e.depth[j, i] == pytest.approx(-1 - 3 * Y, abs=2e-7)
                checked += 1
            elif outside:
                assert not drawn[j, i], (i, j)
    assert checked > 50


def test_everything_behind_the_eye_or_degenerate_draws_nothing():
    cases = [
        [(0, 0, 0.5, -1), (1, 0, 0.5, -1), (0, 1, 0.5, -1)],          # all w < 0
        [(0, 0, 0.5, 0), (1, 0, 0.5, 0), (0, 1, 0.5, 0)],             # all w = 0
        [(0, 0, 0.5), (0.5, 0.5, 0.5), (1, 1, 0.5)],                  # zero area
        [(0, 0, 0.5), (0, 0, 0.5), (0, 0, 0.5)],                      # a point
        [(-1, -1, 1.5), (1, -1, 1.5), (0, 1, 1.5)],                   # beyond the far plane
        [(-1, -1, -0.5), (1, -1, -0.5), (0, 1, -0.5)],                # before the near plane
    ]
    for pts in cases:
        e = render(scene(tri(pts, RED)))
        assert not covered(e, RED).any(), pts
        assert np.all(e.depth == 1.0)
        for a in (e.color, e.color_candidates, e.color_tolerance, e.depth, e.depth_tolerance):
            assert np.all(np.isfinite(a))
    short = Draw(mesh=Mesh(positions=[(0, 0, 0.5), (1, 0, 0.5)], topology="strip"))
    empty = Draw(mesh=Mesh(positions=np.zeros((0, 4))))
    for d in (short, empty, Draw(mesh=Mesh(positions=[(0, 0, 0.5), (1, 0, 0.5)], topology="fan"))):
        e = render(scene(d))
        assert np.all(e.color == (0, 0, 0, 1))


def test_one_by_one_target_and_mixed_w():
    e = render(scene(quad(-1, -1, 1, 1, color=BLUE), target=Target(width=1, height=1)))
    assert e.color.shape == (1, 1, 4) and covered(e, BLUE).all()
    assert e.color_candidates.shape[1:] == (1, 1, 4) and e.color_candidates.shape[0] <= 11
    # one vertex behind the eye, homogeneous positions: finite output, something drawn
    e = render(scene(tri([(-0.5, -0.5, 0.5, 1), (0.5, -0.5, 0.5, 1), (0, 0.5, 0.5, -0.5)], RED)))
    assert covered(e, RED).any() and np.all(np.isfinite(e.color_tolerance))


def test_culling_and_winding():
    ccw = [(-1, -1, 0.5), (1, -1, 0.5), (0, 1, 0.5)]
    cw = ccw[::-1]
    for pts, cull, drawn in [(ccw, "back", True), (ccw, "front", False), (cw, "back", False),
                             (cw, "front", True), (cw, "none", True)]:
        e = render(scene(tri(pts, RED, state=RenderState(cull=cull))))
        assert covered(e, RED).any() == drawn, (pts, cull)


def test_strip_and_fan_assembly():
    # a strip of 4 vertices = a quad; a fan around the centre of 6 vertices
    strip = Draw(mesh=Mesh(positions=[(-1, -1, .5), (1, -1, .5), (-1, 1, .5), (1, 1, .5)],
                           topology="strip"), state=RenderState(cull="back"))
    assert covered(render(scene(strip)), WHITE).all()              # both triangles front-facing
    fan = Draw(mesh=Mesh(positions=[(0, 0, .5), (-1, -1, .5), (1, -1, .5), (1, 1, .5), (-1, 1, .5),
                                    (-1, -1, .5)], topology="fan"), state=RenderState(cull="back"))
    assert covered(render(scene(fan)), WHITE).all()


def test_supersample_resolve_on_a_half_covered_pixel():
    # k = 2: samples of pixel column 1 at x = 1.25 and 1.75; an edge at x_win = 1.5 covers half.
    target = Target(width=4, height=4, supersample=2, color_format="rgba32f")
    x = 2 * 1.5 / 4 - 1
    e = render(scene(quad(-1, -1, x, 1, color=WHITE), target=target))
    np.testing.assert_array_equal(e.color[:, 0], np.ones((4, 4)))
    np.testing.assert_array_equal(e.color[:, 1, :3], np.full((4, 3), 0.5))
    np.testing.assert_array_equal(e.color[:, 2:, :3], np.zeros((4, 2, 3)))
    assert np.all(e.color[..., 3] == 1.0)


# ---------------------------------------------------------------- candidates and bookkeeping


def test_off_grid_edges_near_a_centre_are_ambiguous_and_others_are_not():
    # An edge at x_win = 8.5 + 0.001 px: the backend's snapped vertex may land on either side.
    prec = Precision()
    x = 2 * (8.5 + 0.001) / W - 1
    e = render(scene(quad(-1, -1, x, 1, color=RED)), prec)
    assert e.ambiguous[:, 8].all()
    assert not e.ambiguous[:, :8].any() and not e.ambiguous[:, 9:].any()
    assert covered(e, RED)[:, 8].all()                               # ideal: the centre is inside
    # 0.01 px away is beyond half a subpixel step (1/512): certain
    x = 2 * (8.5 + 0.01) / W - 1
    assert not render(scene(quad(-1, -1, x, 1, color=RED)), prec).ambiguous.any()
    # with 4 subpixel bits (step 1/16) the same edge is ambiguous again
    assert render(scene(quad(-1, -1, x, 1, color=RED)), Precision(subpixel_bits=4)).ambiguous[:, 8].all()


def test_tolerance_terms():
    e = render(scene(quad(-1, -1, 1, 1, color=(0.5, 0.5, 0.5, 1))), Precision(shading_ulps=1, color_bits=8))
    np.testing.assert_allclose(e.color_tolerance, 0.5 / 255 + 1 / 256, atol=1e-7)
    grad = tri([(-1, -1, 0.5), (3, -1, 0.5), (-1, 3, 0.5)], colors=[(0, 0, 0, 1), (1, 0, 0, 1), (0, 0, 0, 1)])
    e = render(scene(grad), Precision(subpixel_bits=2))
    # red rises by 1 over 4 NDC = 32 px: ∂r/∂x = 1/32 per px; δ ≈ half of 1/4 px
    sens = e.color_tolerance[..., 0] - (0.5 / 255 + 1 / 256)
    assert np.allclose(sens[e.color[..., 3] > 0], (1 / 32) * (0.125 * 17 / 16), rtol=1e-3, atol=1e-6)


def test_compilations_are_counted_and_bounded():
    e = render(scene(quad(-1, -1, 1, 1)))
    assert e.info["bucket"] == 16 and e.info["tile_shape"] == [H, W]
    assert e.info["compilations"] == compilation_count()
    before = compilation_count()
    # other triangles, other states, same shapes: no new program
    e2 = render(scene(quad(-0.5, -1, 1, 1, state=RenderState(depth_func="greater")),
                      tri([(-1, -1, 0.2), (1, -1, 0.7), (0, 1, 0.1)], RED)))
    assert compilation_count() == before
    assert e2.info["compilations"] == before


def test_reference_never_imports_backends():
    import pathlib
    import re
    root = pathlib.Path(__file__).resolve().parent.parent / "reference"
    for path in root.glob("*.py"):
        text = path.read_text()
        assert not re.search(r"^\s*(from|import)\s+backends", text, re.M), path
        for m in re.finditer(r"^\s*(?:from|import)\s+(conformance[\w.]*)", text, re.M):
            assert m.group(1).startswith("conformance.contract."), (path, m.group(0))


def test_tiles_are_stitched_where_the_target_is_wider_than_a_tile():
    # 130 px wide: two tiles of 128 samples; red ramps linearly from the left to the right
    # border, r = (x_ndc + 1)/2 = x_win/130 at every pixel centre (w = 1: affine).
    width = 130
    target = Target(width=width, height=4, color_format="rgba32f", depth_format="none")
    ramp = Draw(mesh=Mesh(positions=[(-1, -1, .5), (1, -1, .5), (1, 1, .5), (-1, -1, .5), (1, 1, .5), (-1, 1, .5)],
                          colors=[(0, 0, 0, 1), (1, 0, 0, 1), (1, 0, 0, 1), (0, 0, 0, 1), (1, 0, 0, 1), (0, 0, 0, 1)]))
    e = render(scene(ramp, target=target))
    assert e.info["tiles"] == 2
    want = (np.arange(width) + 0.5) / width
    np.testing.assert_allclose(e.color[..., 0], np.broadcast_to(want, (4, width)), atol=1e-7)
    assert not e.ambiguous.any()


def test_a_long_run_drops_its_programs_before_the_mapping_limit(monkeypatch):
    """XLA's CPU programs hold ~1,000 memory mappings each; past the headroom of
    vm.max_map_count the reference drops them (reference/jaxconfig.py), or a search over many
    scene structures segfaults XLA. A dropped program comes back from the persistent cache
    and draws the same image."""
    from reference import jaxconfig, raster
    if jaxconfig._map_limit() is None:                   # not Linux: no limit, nothing dropped
        monkeypatch.setattr(jaxconfig, "MAP_HEADROOM", 0.0)
        assert not jaxconfig.relieve_map_pressure()
        return
    s = scene(quad(-0.5, -0.5, 0.5, 0.5, color=GREEN))
    first = render(s)
    held = jaxconfig.mapped_regions()
    assert raster.cached_programs() > 0
    monkeypatch.setattr(jaxconfig, "MAP_HEADROOM", 1.0)
    assert not jaxconfig.relieve_map_pressure()
    monkeypatch.setattr(jaxconfig, "MAP_HEADROOM", 0.0)
    assert jaxconfig.relieve_map_pressure()
    assert raster.cached_programs() == 0
    assert jaxconfig.mapped_regions() < held - 100        # the programs' mappings went with them
    again = render(s)                  # builds the program again, and render() itself relieves
    assert raster.cached_programs() == 0
    np.testing.assert_array_equal(again.color, first.color)
