"""The numba backend's one fragment pipeline, where families meet (docs/spec.md's order:
shading → texture stages → alpha test → stencil → depth → fog → blend → colour write).

Every expected pixel is worked out by hand from the spec's formulas: a full-window quad at
z = 0.5 under identity view and projection, so the eye distance |z_view| is 0.5 and linear fog
from 0 to 1 has f = 0.5; rgba8 stores round(c·255). The cross-stage planted bugs (fog before
texturing, a combine result clamped late, the alpha test before texturing) change these scenes
and no untextured one.
"""
from __future__ import annotations

import numpy as np
import pytest

from backends.numba_backend import NumbaBackend, bugs, planted
from conformance.contract.fragment import AlphaTest, Blend, Fog
from conformance.contract.scene import Draw, Mesh, Pass, RenderState, Scene, Target
from conformance.contract.texture import Sampler, Texture, TextureStage

QUAD = [[-1, -1, 0.5], [1, -1, 0.5], [1, 1, 0.5], [-1, -1, 0.5], [1, 1, 0.5], [-1, 1, 0.5]]
QUAD_UV = [[0, 0], [1, 0], [1, 1], [0, 0], [1, 1], [0, 1]]
OVER = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha", src_alpha="one", dst_alpha="zero")


@pytest.fixture(scope="module")
def nb():
    return NumbaBackend()


def _texture(name, texel, columns=None):
    """A 2×2 rgba8 texture of one texel value (or a left and a right column)."""
    left, right = columns or (texel, texel)
    return Texture(name=name, kind="2d", size=(2, 2), texels=[[list(left), list(right)]] * 2)


def _textured(texture, combine, color=(1, 1, 1, 1), **state):
    stage = TextureStage(sampler=Sampler(texture=texture, min_filter="nearest", mag_filter="nearest"),
                         combine=combine)
    mesh = Mesh(positions=QUAD, colors=[list(color)] * 6, uvs=QUAD_UV)
    return Draw(mesh=mesh, state=RenderState(depth_test=False, **state), stages=(stage,))


def _backdrop(color):
    return Draw(mesh=Mesh(positions=QUAD, colors=[list(color)] * 6), state=RenderState(depth_test=False))


def _scene(draws, textures, size=16, **target):
    return Scene(target=Target(width=size, height=size, **target), passes=(Pass(draws=tuple(draws)),),
                 textures=tuple(textures))


def _rgba8(*values):
    """What an rgba8 target reads back for the exact colour `values`."""
    return np.floor(np.asarray(values, np.float64) * 255.0 + 0.5) / 255.0


def issue_scene() -> Scene:
    """The issue's scene: a red texture replacing the colour of a triangle under linear fog
    (f = 0.5) towards blue."""
    tex = Texture(name="red", kind="2d", size=(2, 2), texels=[[[255, 0, 0, 255]] * 2] * 2)
    mesh = Mesh(positions=[[-0.9, -0.9, 0.5], [0.9, -0.9, 0.5], [0.0, 0.9, 0.5]], colors=[[1, 1, 1, 1]] * 3,
                uvs=[[0, 0], [1, 0], [0.5, 1]])
    state = RenderState(fog=Fog(mode="linear", color=(0.0, 0.0, 1.0), start=0.0, end=1.0))
    stage = TextureStage(sampler=Sampler(texture="red", min_filter="nearest", mag_filter="nearest"),
                         combine="replace")
    return Scene(target=Target(width=16, height=16), textures=(tex,),
                 passes=(Pass(draws=(Draw(mesh=mesh, state=state, stages=(stage,)),)),))


FOG_HALF_BLUE = Fog(mode="linear", color=(0.0, 0.0, 1.0), start=0.0, end=1.0)


def alpha_test_scene() -> Scene:
    """Texture alpha 0.2 on the left half, 0.8 on the right, modulating a white-alpha colour;
    alpha test greater 0.5: only the right half is drawn, with alpha 204/255."""
    tex = _texture("a", None, ((255, 255, 255, 51), (255, 255, 255, 204)))
    draw = _textured("a", "modulate", color=(0.2, 0.6, 1.0, 1.0), alpha=AlphaTest(func="greater", ref=0.5))
    return _scene([draw], [tex])


def blend_scene() -> Scene:
    """A red texel of alpha 64/255 blended (src_alpha, one_minus_src_alpha) over opaque blue."""
    tex = _texture("t", (255, 0, 0, 64))
    return _scene([_backdrop((0, 0, 1, 1)), _textured("t", "modulate", blend=OVER)], [tex])


def fog_blend_scene() -> Scene:
    """A green texel of alpha 128/255 replacing the colour, fogged half way to red, then blended
    over opaque blue: rgb = ½(green + red)·a + blue·(1 − a), alpha = a (fog leaves it alone)."""
    tex = _texture("t", (0, 255, 0, 128))
    fog = Fog(mode="linear", color=(1.0, 0.0, 0.0), start=0.0, end=1.0)
    return _scene([_backdrop((0, 0, 1, 1)), _textured("t", "replace", fog=fog, blend=OVER)], [tex])


def modulate_fog_scene() -> Scene:
    """Colour (0.8, 0.4, 0.2) × texel (128, 255, 64)/255, fogged half way to blue."""
    tex = _texture("t", (128, 255, 64, 255))
    return _scene([_textured("t", "modulate", color=(0.8, 0.4, 0.2, 1.0), fog=FOG_HALF_BLUE)], [tex])


def add_fog_scene() -> Scene:
    """Colour (0.75, 0.25, 0.5) + texel (128, 128, 0)/255: red reaches 1.25 and is clamped to 1
    before fog (f = 0.75 towards black: linear from 0 to 2 at z = 0.5)."""
    tex = _texture("t", (128, 128, 0, 255))
    fog = Fog(mode="linear", color=(0.0, 0.0, 0.0), start=0.0, end=2.0)
    return _scene([_textured("t", "add", color=(0.75, 0.25, 0.5, 1.0), fog=fog)], [tex])


a64, a128 = 64 / 255, 128 / 255
# scene -> {(row, column): the exact colour before the rgba8 write}
EXPECTED = {
    issue_scene: {(8, 8): (0.5, 0.0, 0.5, 1.0)},
    alpha_test_scene: {(8, 3): (0.0, 0.0, 0.0, 1.0), (8, 12): (0.2, 0.6, 1.0, 204 / 255)},
    blend_scene: {(8, 8): (a64, 0.0, 1.0 - a64, a64)},
    fog_blend_scene: {(8, 8): (0.5 * a128, 0.5 * a128, 1.0 - a128, a128)},
    modulate_fog_scene: {(8, 8): (0.5 * 0.8 * a128, 0.5 * 0.4, 0.5 * 0.2 * 64 / 255 + 0.5, 1.0)},
    add_fog_scene: {(8, 8): (0.75, 0.75 * (0.25 + a128), 0.75 * 0.5, 1.0)},
}


@pytest.mark.parametrize("make", list(EXPECTED), ids=lambda f: f.__name__)
def test_cross_family_pixels_by_hand(nb, make):
    frame = nb.render(make())
    for (row, col), want in EXPECTED[make].items():
        got = frame.color[row, col]
        # the issue's 0.5 is a rounding tie: 127.5 stores 128 (round half up) or 127
        tol = 1 / 255 + 1e-6 if make is issue_scene else 1e-6
        np.testing.assert_allclose(got, _rgba8(*want), atol=tol, err_msg=f"{make.__name__} [{row}, {col}]")


def test_the_issue_scene_is_half_red_half_blue(nb):
    np.testing.assert_allclose(nb.render(issue_scene()).color[8, 8], (0.5, 0.0, 0.5, 1.0), atol=1 / 255 + 1e-6)


# planted class -> the hand-computed scenes it must change
CROSS_STAGE = {
    planted.FogBeforeTexture: (issue_scene, fog_blend_scene, modulate_fog_scene, add_fog_scene),
    planted.CombineClampedLate: (add_fog_scene,),
    planted.AlphaTestBeforeTexture: (alpha_test_scene,),
}


@pytest.mark.parametrize("cls", list(CROSS_STAGE), ids=lambda c: c.__name__)
def test_cross_stage_planted_bugs_change_the_hand_computed_scenes(nb, cls):
    bad = cls(warm_up=False)
    for make in CROSS_STAGE[cls]:
        good = nb.render(make()).color
        wrong = bad.render(make()).color
        (row, col), want = next(iter(EXPECTED[make].items()))
        if make is alpha_test_scene:
            row, col = 8, 3                      # the half the texture's alpha discards
        assert not np.allclose(wrong[row, col], good[row, col], atol=1.5 / 255), (cls.__name__, make.__name__)
    # every other hand-computed scene and an untextured fogged, blended, alpha-tested one are untouched
    for make in set(EXPECTED) - set(CROSS_STAGE[cls]):
        np.testing.assert_array_equal(bad.render(make()).color, nb.render(make()).color, err_msg=make.__name__)
    plain = _scene([_backdrop((0, 0, 1, 1)),
                    Draw(mesh=Mesh(positions=QUAD, colors=[[0.9, 0.3, 0.1, 0.6]] * 6),
                         state=RenderState(depth_test=False, fog=FOG_HALF_BLUE, blend=OVER,
                                           alpha=AlphaTest(func="greater", ref=0.5)))], [])
    np.testing.assert_array_equal(bad.render(plain).color, nb.render(plain).color)


def test_one_switch_names_every_planted_bug(nb):
    """A planted class is NumbaBackend(bug=its BUG); every bug of bugs.BUGS has one class."""
    assert sorted(cls.BUG for cls in planted.PLANTED) == sorted(bugs.BUGS)
    sc = modulate_fog_scene()
    for cls in (planted.FogInverted, planted.FogBeforeTexture):
        np.testing.assert_array_equal(NumbaBackend(bug=cls.BUG, warm_up=False).render(sc).color,
                                      cls(warm_up=False).render(sc).color)
    with pytest.raises(ValueError, match="unknown planted bug"):
        NumbaBackend(bug="fog-sideways", warm_up=False)


def test_supersampled_textured_target(nb):
    """k = 2: every sample of a pixel inside the quad reads the texel; the modulated, fogged
    colour is the same as single-sample inside, and an edge pixel resolves the average."""
    one = nb.render(modulate_fog_scene())
    sc = modulate_fog_scene()
    two = nb.render(Scene(target=Target(width=16, height=16, supersample=2), passes=sc.passes, textures=sc.textures))
    np.testing.assert_array_equal(two.color[8, 8], one.color[8, 8])
    # half a texture's alpha: a quad over the left half of the window at k = 2
    half = [[-1, -1, 0.5], [0.0625, -1, 0.5], [0.0625, 1, 0.5], [-1, -1, 0.5], [0.0625, 1, 0.5], [-1, 1, 0.5]]
    draw = _textured("t", "replace")
    draw = Draw(mesh=Mesh(positions=half, uvs=QUAD_UV), state=draw.state, stages=draw.stages)
    f = nb.render(_scene([draw], [_texture("t", (255, 0, 0, 255))], supersample=2))
    np.testing.assert_allclose(f.color[8, 8], _rgba8(0.5, 0.0, 0.0, 1.0), atol=1 / 255 + 1e-6)   # 2 of 4 samples
    np.testing.assert_allclose(f.color[8, 4], (1.0, 0.0, 0.0, 1.0))


def test_cube_texture_in_a_stage_samples_the_face_of_the_direction(nb):
    """uvw coordinates are a direction: a cube texture gives the face of its major axis
    (faces +x −x +y −y +z −z, OpenGL's table)."""
    faces = [(255, 0, 0), (0, 255, 0), (0, 0, 255), (255, 255, 0), (0, 255, 255), (255, 0, 255)]
    cube = Texture(name="c", kind="cube", size=(2, 2), texels=[[[[*f, 255]] * 2] * 2 for f in faces])
    for direction, face in (((1.0, 0.1, -0.2), 0), ((-0.1, -1.0, 0.2), 3), ((0.2, 0.3, -1.0), 5)):
        stage = TextureStage(sampler=Sampler(texture="c", wrap=("clamp",) * 3), coords="uvw", combine="replace")
        draw = Draw(mesh=Mesh(positions=QUAD, uvw=[list(direction)] * 6), state=RenderState(depth_test=False),
                    stages=(stage,))
        got = nb.render(_scene([draw], [cube])).color[8, 8]
        np.testing.assert_allclose(got, np.array([*faces[face], 255]) / 255.0, err_msg=str(direction))
