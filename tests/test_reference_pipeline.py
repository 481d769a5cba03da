"""The reference follows docs/spec.md's one fragment pipeline across families: texture stages
after shading and before the alpha test, fog and blending (issue 19's cross-family scenes, with
pixels computed by hand here), supersampled textured targets and cube textures in stages."""
import numpy as np
import pytest

from conformance.contract.fragment import AlphaTest, Blend, Fog
from conformance.contract.precision import Precision
from conformance.contract.scene import Draw, Mesh, Pass, RenderState, Scene, Target
from conformance.contract.texture import Sampler, Texture, TextureStage
from reference import render

QUAD = dict(positions=[[-1, -1, 0.5], [1, -1, 0.5], [1, 1, 0.5], [-1, 1, 0.5]], indices=[0, 1, 2, 0, 2, 3],
            uvs=[[0, 0], [1, 0], [1, 1], [0, 1]])
OVER = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha",
             src_alpha="src_alpha", dst_alpha="one_minus_src_alpha")
HALF_FOG = Fog(mode="linear", color=(0.0, 0.0, 1.0), start=0.0, end=1.0)   # z_view = 0.5: f = ½


def _texture(texels, name="t"):
    texels = np.asarray(texels, np.uint8)
    return Texture(name=name, kind="2d", size=(texels.shape[1], texels.shape[0]), texels=texels)


def _stage(combine="replace", name="t"):
    return TextureStage(sampler=Sampler(texture=name, min_filter="nearest", mag_filter="nearest"), combine=combine)


def _scene(draws, textures, size=16, k=1):
    return Scene(target=Target(width=size, height=size, supersample=k), textures=tuple(textures),
                 passes=(Pass(draws=tuple(draws)),))


def _blue_under():
    """An opaque blue quad drawn first, depth test off (the destination of the blends)."""
    mesh = Mesh(positions=QUAD["positions"], indices=QUAD["indices"], colors=[[0, 0, 1, 1]] * 4)
    return Draw(mesh=mesh, state=RenderState(depth_test=False))


def _textured(state, colors=None, combine="replace"):
    mesh = Mesh(**QUAD, colors=colors)
    return Draw(mesh=mesh, state=state, stages=(_stage(combine),))


def _pixel(scene, y=8, x=8):
    exp = render(scene, Precision())
    return exp, exp.color_exact[y, x]


def test_issue_19_textured_fog_scene():
    """combine = replace, a red 2×2 texture, linear fog f = ½ towards blue: (0.5, 0, 0.5, 1)."""
    tex = _texture([[[255, 0, 0, 255]] * 2] * 2, name="red")
    mesh = Mesh(positions=[[-0.9, -0.9, 0.5], [0.9, -0.9, 0.5], [0.0, 0.9, 0.5]], colors=[[1, 1, 1, 1]] * 3,
                uvs=[[0, 0], [1, 0], [0.5, 1]])
    draw = Draw(mesh=mesh, state=RenderState(fog=HALF_FOG), stages=(_stage(name="red"),))
    exp, got = _pixel(_scene([draw], [tex]))
    assert got == pytest.approx([0.5, 0.0, 0.5, 1.0], abs=1e-12)
    assert np.all(np.abs(exp.color[8, 8] - got) <= exp.color_tolerance[8, 8])


def test_texture_alpha_decides_the_alpha_test():
    """Left texel opaque green, right texel red with alpha 0: `greater 0.5` keeps only the left
    half; the right half shows the clear colour (the vertex colour's alpha 1 would keep all)."""
    tex = _texture([[[0, 255, 0, 255], [255, 0, 0, 0]]])
    draw = _textured(RenderState(alpha=AlphaTest(func="greater", ref=0.5)), colors=[[1, 1, 1, 1]] * 4)
    exp = render(_scene([draw], [tex]), Precision())
    assert exp.color_exact[8, 3] == pytest.approx([0, 1, 0, 1])
    assert exp.color_exact[8, 12] == pytest.approx([0, 0, 0, 1])            # cleared, not red


def test_texture_alpha_blends():
    """Texel (1, 0, 0, 0.2) replaced, blended `over` opaque blue: rgb 0.2·red + 0.8·blue,
    alpha 0.2·0.2 + 0.8·1."""
    tex = _texture([[[255, 0, 0, 51]]])
    draw = _textured(RenderState(depth_test=False, blend=OVER))
    _, got = _pixel(_scene([_blue_under(), draw], [tex]))
    assert got == pytest.approx([0.2, 0.0, 0.8, 0.84], abs=1e-12)


def test_texture_fog_then_blend():
    """White texel with alpha 0.4, fogged ½ towards black (rgb 0.5, alpha kept), then blended
    `over` blue: rgb 0.4·0.5 + 0.6·(0, 0, 1), alpha 0.4·0.4 + 0.6."""
    tex = _texture([[[255, 255, 255, 102]]])
    fog = Fog(mode="linear", color=(0.0, 0.0, 0.0), start=0.0, end=1.0)
    draw = _textured(RenderState(depth_test=False, blend=OVER, fog=fog))
    _, got = _pixel(_scene([_blue_under(), draw], [tex]))
    assert got == pytest.approx([0.2, 0.2, 0.8, 0.76], abs=1e-12)


def test_modulate_then_fog():
    """Vertex colour (0.5, 1, 1) × texel (1, 0.5, 0) = (0.5, 0.5, 0), fogged ½ towards blue:
    (0.25, 0.25, 0.5). Fog before the modulate would give (0.25, 0.25, 0)."""
    tex = Texture(name="t", kind="2d", size=(1, 1), texels=[[[1.0, 0.5, 0.0, 1.0]]], format="rgba32f")
    draw = _textured(RenderState(fog=HALF_FOG), colors=[[0.5, 1, 1, 1]] * 4, combine="modulate")
    _, got = _pixel(_scene([draw], [tex]))
    assert got == pytest.approx([0.25, 0.25, 0.5, 1.0], abs=1e-12)


def test_supersampled_textured_quad():
    """k = 2: a 16×16 texture over 8×8 pixels, nearest: each pixel averages its 2×2 texels."""
    rng = np.random.default_rng(5)
    texels = rng.integers(0, 256, (16, 16, 4)).astype(np.uint8)
    texels[..., 3] = 255
    draw = Draw(mesh=Mesh(**QUAD), stages=(_stage(),))
    exp = render(_scene([draw], [_texture(texels)], size=8, k=2), Precision())
    want = texels[::-1].astype(np.float64).reshape(8, 2, 8, 2, 4).mean(axis=(1, 3)) / 255.0
    assert np.all(np.abs(exp.color - want) <= exp.color_tolerance + 1e-12)
    assert np.abs(exp.color - want).max() <= 0.5 / 255 + 1e-12       # the mean, rounded once
    assert exp.color_tolerance.max() <= 2.5 / 255                      # and judged tightly


def test_cube_texture_in_a_stage_reads_the_face_of_the_direction():
    """uvw = (0.1, −1, 0.2) everywhere: major axis −y, face 3 (OpenGL's table); (x, −0.9, z)
    on the right half: still −y; (1, 0.2, 0.3) on the left... one face per half."""
    faces = np.zeros((6, 2, 2, 4), np.uint8)
    for f in range(6):
        faces[f] = [40 * f + 20, 255 - 40 * f, 7 * f, 255]
    cube = Texture(name="c", kind="cube", size=(2, 2), texels=faces)
    uvw = [[1.0, 0.2, 0.3], [0.1, -1.0, 0.2], [0.1, -1.0, 0.2], [1.0, 0.2, 0.3]]
    mesh = Mesh(positions=QUAD["positions"], indices=QUAD["indices"], uvw=uvw)
    stage = TextureStage(sampler=Sampler(texture="c", min_filter="nearest", mag_filter="nearest"),
                         coords="uvw", combine="replace")
    exp = render(_scene([Draw(mesh=mesh, stages=(stage,))], [cube]), Precision())
    assert exp.color_exact[8, 15] * 255 == pytest.approx(faces[3, 0, 0])      # right edge: −y
    assert exp.color_exact[8, 0] * 255 == pytest.approx(faces[0, 0, 0])       # left edge: +x
