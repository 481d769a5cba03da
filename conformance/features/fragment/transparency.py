"""§Transparency: blend.alpha (straight alpha with OpenGL's factors and equations, on RGBA8
and float targets), blend.premultiplied ([Rα, Gα, Bα, α] with ONE, ONE_MINUS_SRC_ALPHA) and
blend.sorted (semi-transparent faces drawn back to front, as the lecture requires, sorted here
by the application — the catalogue — from their view-space depth).

Blending reads what the colour buffer stores: on RGBA8 each layer is rounded to k/255 before
the next one reads it; a float target keeps values beyond [0, 1] (read back clamped).
"""
from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.fragment import BLEND_EQUATIONS, BLEND_FACTORS, Blend
from conformance.features import build as b
from conformance.features.strategies import colors, floats

OVER = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha",
             src_alpha="one", dst_alpha="one_minus_src_alpha")
PREMULTIPLIED = Blend(enabled=True, src_rgb="one", dst_rgb="one_minus_src_alpha",
                      src_alpha="one", dst_alpha="one_minus_src_alpha")
ADD = Blend(enabled=True, src_rgb="one", dst_rgb="one", src_alpha="one", dst_alpha="one")
PERSPECTIVE = g.perspective(50 * b.DEG, 1.0, 1.0, 20.0)


def _background(z=0.9, bands=4):
    """A backdrop of coloured bands (alphas 0.6–0.9), so every factor of the destination matters."""
    draws = []
    for k in range(bands):
        x0 = -1 + k * 2.0 / bands
        draws.append(b.make_draw(b.rect_mesh(x0, -1, x0 + 2.0 / bands, 1, z,
                                             b.shade_of(b.palette(k), 0.9)[:3] + (0.6 + 0.1 * k,))))
    return draws


def _layer(x0, y0, x1, y1, z, color, blend, **kw):
    """A rectangle drawn with `blend` (None: blending off)."""
    return b.make_draw(b.rect_mesh(x0, y0, x1, y1, z, color), blend=blend or Blend(), **kw)


def _cases(fid, size):
    out = []

    def add(name, draws, **kw):
        out.append((name, b.make_scene(size, draws, meta=b.meta(fid, name), **kw)))

    return out, add


def _target_scene(size, draws, fid, name, color_format):
    return b.make_passes_scene(size, [b.make_pass(draws)], color_format=color_format, meta=b.meta(fid, name))


def alpha_directed(size):
    fid = "blend.alpha"
    out, add = _cases(fid, size)
    glass = (0.9, 0.8, 0.2, 0.4)
    add("over_one_layer", _background() + [_layer(-0.7, -0.7, 0.7, 0.7, 0.5, glass, OVER)])
    add("over_two_layers_overlapping", _background() + [_layer(-0.8, -0.8, 0.4, 0.4, 0.5, (0.2, 0.4, 0.9, 0.5), OVER),
                                                        _layer(-0.4, -0.4, 0.8, 0.8, 0.4, (0.9, 0.2, 0.2, 0.5), OVER)])
    for eq in BLEND_EQUATIONS:
        bl = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one", src_alpha="one", dst_alpha="one",
                   equation_rgb=eq, equation_alpha=eq)
        add(f"equation_{eq}", _background() + [_layer(-0.7, -0.7, 0.7, 0.7, 0.5, (0.6, 0.3, 0.8, 0.5), bl)])
    # every factor once as source (destination ONE_MINUS_SRC_ALPHA) and once as destination
    # (source SRC_ALPHA), with a constant colour for the constant factors
    for f in BLEND_FACTORS:
        src = Blend(enabled=True, src_rgb=f, dst_rgb="one_minus_src_alpha", src_alpha=f, dst_alpha="zero",
                    color=(0.3, 0.6, 0.9, 0.35))
        add(f"source_factor_{f}", _background() + [_layer(-0.7, -0.7, 0.7, 0.7, 0.5, glass, src)])
        dst = Blend(enabled=True, src_rgb="src_alpha", dst_rgb=f, src_alpha="zero", dst_alpha=f,
                    color=(0.3, 0.6, 0.9, 0.35))
        add(f"destination_factor_{f}", _background() + [_layer(-0.7, -0.7, 0.7, 0.7, 0.5, glass, dst)])
    # RGBA8 clamps every stored value to [0, 1]; a float target does not: 0.8 + 0.8 − 0.9
    for fmt in ("rgba8", "rgba32f"):
        sub = Blend(enabled=True, src_rgb="one", dst_rgb="one", equation_rgb="reverse_subtract",
                    src_alpha="one", dst_alpha="zero")
        draws = [_layer(-0.9, -0.9, 0.9, 0.9, 0.5, (0.8, 0.8, 0.8, 1.0), None, depth_test=False),
                 _layer(-0.9, -0.9, 0.9, 0.9, 0.5, (0.8, 0.5, 0.1, 1.0), ADD, depth_test=False),
                 _layer(-0.6, -0.6, 0.6, 0.6, 0.5, (0.9, 0.9, 0.9, 1.0), sub, depth_test=False)]
        out.append((f"add_then_subtract_{fmt}", _target_scene(size, draws, fid, f"add_then_subtract_{fmt}", fmt)))
    # a gradient of alpha across a quad: the blend follows the interpolated alpha
    ramp = b.quad_mesh([(-0.9, -0.5, 0.5), (0.9, -0.5, 0.5), (0.9, 0.5, 0.5), (-0.9, 0.5, 0.5)],
                       [(1, 1, 1, 0.0), (1, 1, 1, 1.0), (1, 1, 1, 1.0), (1, 1, 1, 0.0)])
    add("alpha_gradient_over_bands", _background() + [b.make_draw(ramp, blend=OVER)])
    return out


def _premultiply(c):
    return (c[0] * c[3], c[1] * c[3], c[2] * c[3], c[3])


def premultiplied_directed(size):
    fid = "blend.premultiplied"
    out, add = _cases(fid, size)
    layers = [((-0.8, -0.8, 0.3, 0.3), (0.2, 0.4, 0.9, 0.6)), ((-0.5, -0.3, 0.6, 0.6), (0.9, 0.3, 0.2, 0.5)),
              ((-0.2, -0.7, 0.8, 0.1), (0.3, 0.9, 0.3, 0.3))]
    for n in (1, 2, 3):
        draws = _background() + [_layer(*r, 0.5 - 0.1 * i, _premultiply(c), PREMULTIPLIED) for i, (r, c) in enumerate(layers[:n])]
        add(f"{n}_premultiplied_layers", draws)
    # premultiplied colour can add light: α = 0 with non-zero RGB is a glow, not "invisible"
    add("additive_glow_alpha_zero", _background() + [_layer(-0.6, -0.6, 0.6, 0.6, 0.5, (0.3, 0.2, 0.1, 0.0), PREMULTIPLIED)])
    # a premultiplied gradient: colour and coverage fall off together
    ramp = b.quad_mesh([(-0.9, -0.6, 0.5), (0.9, -0.6, 0.5), (0.9, 0.6, 0.5), (-0.9, 0.6, 0.5)],
                       [(0, 0, 0, 0), _premultiply((1, 0.9, 0.3, 1)), _premultiply((1, 0.9, 0.3, 1)), (0, 0, 0, 0)])
    add("premultiplied_gradient", _background() + [b.make_draw(ramp, blend=PREMULTIPLIED)])
    # over a transparent destination on a float target: the stored colour stays premultiplied
    draws = [_layer(-0.8, -0.8, 0.3, 0.3, 0.5, _premultiply((0.2, 0.4, 0.9, 0.6)), PREMULTIPLIED),
             _layer(-0.3, -0.3, 0.8, 0.8, 0.4, _premultiply((0.9, 0.5, 0.1, 0.5)), PREMULTIPLIED)]
    out.append(("over_transparent_float_target",
                b.make_passes_scene(size, [b.make_pass(draws)], color_format="rgba32f", clear_color=(0, 0, 0, 0),
                                    meta=b.meta(fid, "over_transparent_float_target"))))
    return out


def _sorted_faces(faces, world_view):
    """Faces (list of (corners, colour)) sorted back to front by their centroid's view-space z,
    as an application sorts them (the viewer looks along +z)."""
    def depth(face):
        c = np.mean(np.asarray(face[0], dtype=float), axis=0)
        return float((np.append(c, 1.0) @ world_view)[2])
    return sorted(faces, key=depth, reverse=True)


def _cube_faces(alpha):
    faces = []
    for k, (quad, _) in enumerate(b.CUBE_FACES):
        corners = [tuple(b.CUBE_CORNERS[i]) for i in reversed(quad)]
        faces.append((corners, b.palette(k)[:3] + (alpha,)))
    return faces


def sorted_directed(size):
    fid = "blend.sorted"
    out, add = _cases(fid, size)
    planes = [((-0.8, -0.8, 0.4, 0.4), 0.3, (0.9, 0.2, 0.2, 0.5)), ((-0.5, -0.5, 0.7, 0.7), 0.5, (0.2, 0.9, 0.2, 0.5)),
              ((-0.2, -0.9, 0.9, 0.3), 0.7, (0.2, 0.3, 0.9, 0.5))]
    back_to_front = sorted(planes, key=lambda p: -p[1])
    mk = lambda p, **kw: _layer(*p[0], p[1], p[2], OVER, **kw)
    add("three_planes_back_to_front", _background() + [mk(p, depth_write=False) for p in back_to_front])
    # the lecture's warning: front to back with depth writes gives a different (wrong) picture,
    # and every renderer must still draw exactly that
    add("three_planes_front_to_back_depth_write", _background() + [mk(p) for p in reversed(back_to_front)])
    add("three_planes_front_to_back_no_depth_write", _background() + [mk(p, depth_write=False) for p in reversed(back_to_front)])
    for name, model in (("cube_turned", g.rotate_y(0.6) @ g.rotate_x(0.5) @ g.translate((0, 0, 4.0))),
                        ("cube_corner_on", g.rotate_y(0.785) @ g.rotate_x(0.615) @ g.translate((0.2, -0.1, 4.5)))):
        faces = _sorted_faces(_cube_faces(0.45), model)
        draws = _background(0.999) + [b.make_draw(b.mesh(c, [col] * 4, indices=[0, 1, 2, 0, 2, 3]), model=model,
                                                  blend=OVER, depth_write=False) for c, col in faces]
        add(name, draws, projection=PERSPECTIVE)
    return out


@st.composite
def _layers_scene(draw, size, fid, blend_of, premultiply=False, sort=False):
    """A backdrop and 1–3 semi-transparent surfaces (triangle or quad, first a triangle after
    shrinking) with drawn colours, alphas, depths and blend state, over a backdrop of 1–4 bands
    (one band after shrinking)."""
    fmt = draw(st.sampled_from(["rgba8", "rgba8", "rgba32f"]))
    layers = []
    for i in range(draw(st.integers(1, 3))):
        x0, y0 = draw(floats(-0.9, 0.1)), draw(floats(-0.9, 0.1))
        x1, y1 = x0 + draw(floats(0.5, 0.9)), y0 + draw(floats(0.5, 0.9))
        z = draw(floats(0.1, 0.8))
        a = draw(floats(0.0, 1.0))
        c = draw(colors(0.0))[:3] + (a,)
        c = _premultiply(c) if premultiply else c
        corners = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
        mesh = b.mesh(corners[:3], [c] * 3) if draw(st.booleans()) else b.quad_mesh(corners, c)
        layers.append((z, mesh, draw(blend_of)))
    if sort:
        layers.sort(key=lambda l: -l[0])
    draws = _background(bands=draw(st.integers(1, 4))) + [b.make_draw(m, blend=bl, depth_write=not sort)
                                                          for _, m, bl in layers]
    return b.make_passes_scene(size, [b.make_pass(draws)], color_format=fmt, meta=b.meta(fid))


def _any_blend():
    factor = st.sampled_from(BLEND_FACTORS)
    eq = st.sampled_from(BLEND_EQUATIONS)
    return st.one_of(st.just(OVER), st.builds(lambda sr, dr, sa, da, er, ea, c: Blend(
        enabled=True, src_rgb=sr, dst_rgb=dr, src_alpha=sa, dst_alpha=da, equation_rgb=er, equation_alpha=ea,
        color=c), factor, factor, factor, factor, eq, eq, colors(0.0).map(lambda c: c[:3] + (0.5,))))


def alpha_strategy(size):
    return _layers_scene(size, "blend.alpha", _any_blend())


def premultiplied_strategy(size):
    return _layers_scene(size, "blend.premultiplied", st.just(PREMULTIPLIED), premultiply=True)


def sorted_strategy(size):
    return _layers_scene(size, "blend.sorted", st.just(OVER), sort=True)
