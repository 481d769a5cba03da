"""The texture family's catalogue: registration, directed cases and strategies that are valid,
drawable, round-trip through JSON and shrink to one textured triangle with a small texture."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from conformance.contract.scene import Scene
from conformance.features import get, select
from conformance.judge import drawn_pixels
from reference import render

TEXTURE_IDS = ["texture.nearest", "texture.bilinear", "texture.wrap", "texture.mipmap", "texture.anisotropic",
               "texture.ripmap", "texture.sat", "texture.volume", "texture.procedural", "texture.combine"]
SIZE = 16


def test_the_family_is_registered_in_catalogue_order():
    assert [f.id for f in select("texture")] == TEXTURE_IDS
    assert all(get(fid).policy.flip for fid in TEXTURE_IDS)


def _textured(scene):
    return any(d.stages for p in scene.passes for d in p.draws)


@pytest.mark.parametrize("fid", TEXTURE_IDS)
def test_directed_scenes_are_valid_textured_and_round_trip(fid):
    cases = get(fid).directed(SIZE)
    names = [n for n, _ in cases]
    assert len(cases) >= 3 and len(set(names)) == len(names)
    for name, scene in cases:
        assert scene.meta == {"feature": fid, "case": name}
        assert _textured(scene), name
        again = Scene.from_json(scene.to_json())
        assert again == scene and again.textures[0].name == scene.textures[0].name


def _examples(fid, n):
    scenes = []

    @settings(max_examples=n, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(get(fid).strategy(SIZE))
    def collect(scene):
        scenes.append(scene)

    collect()
    return scenes


@pytest.mark.parametrize("fid", TEXTURE_IDS)
def test_strategies_vary_shrink_small_and_draw(fid):
    """The simplest scenes the strategy makes (where shrinking goes) are one or two textured
    triangles with a texture of at most 4×4 texels, and some draw enough to be examples."""
    scenes = _examples(fid, 12)
    assert len({s.content_hash() for s in scenes}) > 1
    for s in scenes:
        assert _textured(s) and Scene.from_json(s.to_json()) == s
        assert 1 <= s.triangle_count() <= 64
    small = [s for s in scenes if s.triangle_count() <= 2]
    assert small, [s.triangle_count() for s in scenes]
    assert min(int(np.prod(t.size)) for s in scenes for t in s.textures) <= 16
    drawn = [drawn_pixels(render(s), s.target) for s in scenes[:3]]
    assert max(drawn) >= get(fid).min_drawn_pixels, drawn
