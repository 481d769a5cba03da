"""§Fog: fog.linear and fog.exp (with exp²). C = f·C_s + (1 − f)·C_f on RGB, f from the eye
distance z = |z_view| of the drawn point, clamped to [0, 1]; alpha is not fogged.

Under the identity view and projection the eye distance is the z written in the scene, so a
quad tilted from z = 0.05 to 0.95 shows the fog factor itself as a ramp; under perspective a
receding floor shows it as the lecture's picture.
"""
from __future__ import annotations

import math

from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.fragment import Blend, Fog
from conformance.contract.scene import Material
from conformance.features import build as b
from conformance.features.strategies import colors, floats

GREY = (0.7, 0.7, 0.75)
PERSPECTIVE = g.perspective(60 * b.DEG, 1.0, 0.5, 40.0)
OVER = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha")


def _ramp(col_near, col_far, z0=0.05, z1=0.95):
    """A quad over most of the window whose z (= eye distance) runs from z0 (left) to z1 (right)."""
    return b.quad_mesh([(-0.9, -0.9, z0), (0.9, -0.9, z1), (0.9, 0.9, z1), (-0.9, 0.9, z0)],
                       [col_near, col_far, col_far, col_near])


def _floor():
    return b.floor_grid(0.8, 36.0, -8, 8, -1.2, 4, 8)


def _sphere_draw(fog):
    sphere = b.sphere_mesh(stacks=5, slices=10, radius=1.2)
    return b.make_draw(sphere, model=g.translate((0.4, 0.0, 5.0)), shading="gouraud",
                       material=Material(ks=0.4, shininess=12.0), fog=fog)


def _cases(fid):
    """(list of named scenes, add(name, draws, size=…, **make_scene keywords))."""
    out = []

    def add(name, draws, **kw):
        out.append((name, b.make_scene(kw.pop("size"), draws, meta=b.meta(fid, name), **kw)))

    return out, add


def linear_directed(size):
    out, add = _cases("fog.linear")
    lin = lambda s, e, c=GREY: Fog(mode="linear", start=s, end=e, color=c)
    add("ramp_start_0.2_end_0.8", [b.make_draw(_ramp(b.RED, b.BLUE), fog=lin(0.2, 0.8))], size=size)
    add("ramp_whole_range_white", [b.make_draw(_ramp(b.WHITE, b.GREEN, 0.0, 1.0), fog=lin(0.0, 1.0, (1.0, 1.0, 1.0)))],
        size=size)
    add("end_before_start_reverses", [b.make_draw(_ramp(b.YELLOW, b.MAGENTA), fog=lin(0.9, 0.1))], size=size)
    add("all_beyond_end_is_fog_colour", [b.make_draw(_ramp(b.RED, b.GREEN, 0.6, 0.9), fog=lin(0.1, 0.5, (0.2, 0.4, 0.9)))],
        size=size)
    add("all_before_start_is_unfogged", [b.make_draw(_ramp(b.RED, b.GREEN, 0.1, 0.4), fog=lin(0.5, 0.9))], size=size)
    add("perspective_floor", [b.make_draw(_floor(), fog=lin(2.0, 30.0))], size=size, projection=PERSPECTIVE)
    add("perspective_lit_sphere", [_sphere_draw(lin(3.5, 7.0))], size=size, projection=PERSPECTIVE,
        lights=[b.directional((0.3, -0.5, 1.0))])
    # alpha is not fogged: a half-transparent fogged quad over an opaque one shows both alphas
    half = _ramp((0.9, 0.2, 0.2, 0.5), (0.2, 0.2, 0.9, 0.5), 0.2, 0.8)
    add("alpha_not_fogged", [b.make_draw(b.rect_mesh(-1, -1, 1, 1, 0.99, b.WHITE)),
                             b.make_draw(half, fog=lin(0.0, 1.0, (0.0, 0.0, 0.0)), blend=OVER)], size=size)
    # a view that moves the eye: eye distance is measured in view space, not in the model's
    view = g.translate((0.0, 0.0, 3.0))
    add("distance_after_the_view", [b.make_draw(_ramp(b.CYAN, b.ORANGE, -2.5, 2.0), fog=lin(1.0, 4.0))],
        size=size, view=view, projection=g.orthographic(-1, 1, -1, 1, 0.0, 6.0))
    return out


def exp_directed(size):
    out, add = _cases("fog.exp")
    for mode in ("exp", "exp2"):
        for density in (1.0, 3.0):
            add(f"ramp_{mode}_density_{density:g}", [b.make_draw(_ramp(b.RED, b.BLUE, 0.0, 1.0),
                                                                 fog=Fog(mode=mode, density=density, color=GREY))],
                size=size)
        add(f"perspective_floor_{mode}", [b.make_draw(_floor(), fog=Fog(mode=mode, density=0.08, color=GREY))],
            size=size, projection=PERSPECTIVE)
        add(f"perspective_lit_sphere_{mode}", [_sphere_draw(Fog(mode=mode, density=0.25, color=(0.9, 0.9, 1.0)))],
            size=size, projection=PERSPECTIVE, lights=[b.directional((0.3, -0.5, 1.0))])
    add("density_zero_is_no_fog", [b.make_draw(_ramp(b.GREEN, b.YELLOW), fog=Fog(mode="exp", density=0.0))], size=size)
    return out


@st.composite
def _fog_scene(draw, size, modes):
    """1–2 surfaces (a triangle or a quad, z in [0, 1], or a tilted quad under perspective) with
    fog of a drawn mode and parameters; shrinks to one triangle under the identity projection."""
    mode = draw(st.sampled_from(modes))
    perspective = draw(st.booleans())
    draws = []
    for i in range(draw(st.integers(1, 2))):
        if perspective:
            z0, z1 = draw(floats(1.0, 20.0)), draw(floats(1.0, 20.0))
            h0, h1 = 0.5 * z0 * math.tan(30 * b.DEG), 0.5 * z1 * math.tan(30 * b.DEG)
            corners = [(-h0, -h0, z0), (h1, -h1, z1), (h1, h1, z1), (-h0, h0, z0)]
        else:
            x0, y0 = draw(floats(-0.9, 0.1)), draw(floats(-0.9, 0.1))
            x1, y1 = x0 + draw(floats(0.6, 0.9)), y0 + draw(floats(0.6, 0.9))
            za, zb = draw(floats(0.0, 1.0)), draw(floats(0.0, 1.0))
            corners = [(x0, y0, za), (x1, y0, zb), (x1, y1, zb), (x0, y1, za)]
        c0, c1 = draw(colors()), draw(colors())
        if draw(st.booleans()):
            mesh = b.mesh(corners[:3], [c0, c1, c1])
        else:
            mesh = b.quad_mesh(corners, [c0, c1, c1, c0])
        if mode == "linear":
            lo, hi = (0.5, 25.0) if perspective else (-0.2, 1.2)
            start, end = draw(floats(lo, hi)), draw(floats(lo, hi))
            if abs(end - start) < 0.05:
                end = start + 0.5
            fog = Fog(mode="linear", start=start, end=end, color=draw(colors(0.0))[:3])
        else:
            fog = Fog(mode=mode, density=draw(floats(0.0, 0.3 if perspective else 4.0)), color=draw(colors(0.0))[:3])
        draws.append(b.make_draw(mesh, fog=fog))
    return b.make_scene(size, draws, projection=PERSPECTIVE if perspective else None,
                        meta=b.meta("fog." + ("linear" if modes == ("linear",) else "exp")))


def linear_strategy(size):
    return _fog_scene(size, ("linear",))


def exp_strategy(size):
    return _fog_scene(size, ("exp", "exp2"))
