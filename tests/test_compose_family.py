"""The composition family (conformance/features/compose/): its table, its strategies (scenes that
combine families in one draw, shrinking to two triangles and 2×2 textures) and its directed cases'
pixels, worked out by hand below and held to a real OpenGL driver (moderngl on Mesa llvmpipe),
never to the reference renderer.

The driver runs in a child process (GALLIUM_DRIVER must be set before an EGL context exists):
this file is also the child script, ``python tests/test_compose_family.py llvmpipe`` reading the
cases to render from stdin and printing their pixels as JSON.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SIZE = 32
STEP = 1 / 255
OPAQUE = 0.6 * STEP        # half a step of rounding plus float32 arithmetic
BLENDED = 1.6 * STEP       # one more step for a blended 8-bit write (docs/spec.md, "Blending")


# ================================================================== the child: render and read pixels

def _child(driver: str) -> None:
    from backends.base import BackendUnavailable, Unsupported
    from backends.moderngl_backend.backend import ModernglBackend
    from conformance import features
    try:
        backend = ModernglBackend(driver)
    except BackendUnavailable as exc:
        print(json.dumps({"unavailable": str(exc)}))
        return
    out = {}
    for fid, case, size, probes in json.load(sys.stdin):
        scene = dict(features.get(fid).directed(size))[case]
        try:
            color = np.asarray(backend.render(scene).color, np.float64)
            out[f"{fid}/{case}/{size}"] = {"pixels": [color[y, x].tolist() for x, y in probes]}
        except Unsupported as exc:
            out[f"{fid}/{case}/{size}"] = {"unsupported": str(exc)}
    print(json.dumps(out))


if __name__ == "__main__":
    _child(sys.argv[1])
    sys.exit(0)


# ================================================================== the tests

import pytest  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402

from conformance.contract.scene import Scene  # noqa: E402
from conformance.features import all_features, get, select  # noqa: E402
from conformance.features.compose import multipass, scenes as S, tricks  # noqa: E402
from conformance.features.policies import COMPOSE_POLICY  # noqa: E402

IDS = ["compose.textured_fog", "compose.lit_texture", "compose.alpha_cutout", "compose.textured_blend",
       "compose.shadow_on_texture", "compose.multipass_textured", "compose.shading_tricks", "compose.pipeline"]
SECTIONS = {
    "compose.textured_fog": "Pipeline, Fog", "compose.lit_texture": "Shading, Textures",
    "compose.alpha_cutout": "Programmable pipeline figure, Textures", "compose.textured_blend": "Transparency, Textures",
    "compose.shadow_on_texture": "Cast shadows, Textures",
    "compose.multipass_textured": "Accumulation buffer, Anti-aliasing, Textures",
    "compose.shading_tricks": "Bump mapping, Environment mapping, Example program, Level of detail, Fog",
    "compose.pipeline": "Pipeline",
}
EXAMPLES = 30


def families_of(scene, draw, pas) -> set:
    """Which families' state one draw uses: core (lighting), texture (stages), fragment (fog, the
    alpha test, blending, the stencil; its pass's accumulation, its target's supersampling),
    advanced (bump, environment map, program, levels of detail)."""
    found = set()
    if draw.shading != "unlit":
        found.add("core")
    if draw.stages:
        found.add("texture")
    s = draw.state
    if (s.fog.mode != "none" or s.alpha.func != "always" or s.blend.enabled or s.stencil.test or pas.accum
            or scene.target.supersample > 1):
        found.add("fragment")
    if any(x is not None for x in (draw.bump, draw.envmap, draw.program, draw.lod)):
        found.add("advanced")
    return found


def widest_draw(scene) -> set:
    return max((families_of(scene, d, p) for p in scene.passes for d in p.draws), key=len)


# ------------------------------------------------------------------ the table

def test_the_family_table_is_complete_and_in_catalogue_order():
    assert [f.id for f in all_features() if f.family == "compose"] == IDS
    assert [f.id for f in select("compose")] == IDS == [f.id for f in select("compose.*")]
    for fid in IDS:
        f = get(fid)
        assert f.section == SECTIONS[fid] and f.description and f.policy is COMPOSE_POLICY
        assert callable(f.directed) and callable(f.strategy) and f.min_drawn_pixels >= 1
    assert all_features()[-len(IDS):] == [get(fid) for fid in IDS]          # the last family


@pytest.mark.parametrize("fid", IDS)
def test_directed_cases_are_valid_named_and_round_trip(fid):
    cases = get(fid).directed(SIZE)
    names = [n for n, _ in cases]
    assert len(names) >= 2 and len(set(names)) == len(names)
    for name, scene in cases:
        assert scene.meta == {"feature": fid, "case": name}
        assert Scene.from_json(scene.to_json()).content_hash() == scene.content_hash()
        assert len(widest_draw(scene)) >= 2, (fid, name, widest_draw(scene))


def test_the_issue_scene_is_a_directed_case_as_its_reporter_wrote_it():
    scene = dict(get("compose.textured_fog").directed(16))["issue_red_triangle_replace_under_linear_fog"]
    d = scene.passes[0].draws[0]
    assert (scene.target.width, scene.target.height) == (16, 16)
    assert d.stages[0].combine == "replace" and d.state.fog.mode == "linear"
    assert scene.texture("red").texels.tolist() == [[[255, 0, 0, 255]] * 2] * 2


# ------------------------------------------------------------------ strategies

def _examples(fid, n=EXAMPLES):
    out = []

    @settings(max_examples=n, deadline=None, database=None, derandomize=True, suppress_health_check=list(HealthCheck))
    @given(get(fid).strategy(SIZE))
    def collect(scene):
        out.append(scene)

    collect()
    return out


@pytest.mark.parametrize("fid", IDS)
def test_every_drawn_scene_combines_two_families_in_one_draw(fid):
    scenes = _examples(fid)
    assert len({s.content_hash() for s in scenes}) > EXAMPLES // 2, "the strategy should vary"
    for scene in scenes:
        assert scene.meta == {"feature": fid}
        assert len(widest_draw(scene)) >= 2, (fid, [families_of(scene, d, p) for p in scene.passes for d in p.draws])
    assert Scene.from_json(scenes[-1].to_json()) == scenes[-1]


def test_the_family_draws_every_family_and_more_than_two_at_once():
    met, wide = set(), 0
    for fid in IDS:
        for scene in _examples(fid, 20):
            met |= {f for p in scene.passes for d in p.draws for f in families_of(scene, d, p)}
            wide += len(widest_draw(scene)) >= 3
    assert met == {"core", "texture", "fragment", "advanced"} and wide >= 20


def _per_pass_triangles(scene) -> int:
    return max(sum(d.mesh.triangle_count for d in p.draws) for p in scene.passes)


def _largest_texture(scene) -> tuple:
    return max((t.size for t in scene.textures), default=(0, 0))


MULTIPASS = {"compose.shadow_on_texture", "compose.multipass_textured"}


def _smallest(scene, fid) -> bool:
    """A scene a person can read: one pass (two-pass features: passes) of at most two triangles,
    its textures 2×2."""
    passes_ok = fid in MULTIPASS or len(scene.passes) == 1
    return passes_ok and _per_pass_triangles(scene) <= 2 and _largest_texture(scene) <= (2, 2)


@pytest.mark.parametrize("fid", IDS)
def test_strategies_shrink_to_two_triangles_and_a_two_by_two_texture(fid):
    """A failure must shrink to a scene a person can read: the strategy's space holds such scenes
    and its simplest choices (where shrinking goes) lead there, so hypothesis generates some
    among its first examples (as tests/test_features.py asks of the core family) — and they
    still combine two families in one draw."""
    small = [s for s in _examples(fid, 60) if _smallest(s, fid)]
    assert small, fid
    assert any(len(widest_draw(s)) >= 2 for s in small), fid


def test_pipeline_strategy_reaches_two_passes_accumulation_and_supersampling():
    scenes = _examples("compose.pipeline", 60)
    assert any(len(s.passes) == 2 and s.passes[1].clear != ("color", "depth", "stencil") for s in scenes)
    assert any(s.target.accum_buffer for s in scenes) and any(s.target.supersample > 1 for s in scenes)
    assert any(d.bump is not None for s in scenes for p in s.passes for d in p.draws)


# ------------------------------------------------------------------ hand-computed pixels

def _u(x, size=SIZE):
    return (x + 0.5) / size


def _v(y, size=SIZE):
    return 1.0 - (y + 0.5) / size


def _tex(texels, u, v, repeat=1.0):
    """Nearest texel of a 2×2 texels2 array at (u, v) (wrap repeat), as floats."""
    h, w = texels.shape[:2]
    i, j = math.floor(u * repeat * w) % w, math.floor(v * repeat * h) % h
    return np.asarray(texels[j][i], np.float64) / 255


def _mix(f, c, fog):
    return f * np.asarray(c[:3]) + (1 - f) * np.asarray(fog)


def _rgba(rgb, a=1.0):
    return tuple(np.clip(rgb, 0, 1)) + (a,)


def _quadrants(size=SIZE):
    """(x, y) at the centres of the four quadrants: bottom left, bottom right, top left, top right."""
    lo, hi = size // 4, 3 * size // 4
    return (lo, hi), (hi, hi), (lo, lo), (hi, lo)


def _issue(size):
    c = size // 2
    return [(c, c, (0.5, 0.0, 0.5, 1.0))]          # the issue's [8, 8] at 16: f = 1/2 of red and blue


def _exp_modulate(size):
    tex = S.texels2((128, 255, 64, 255), (255, 128, 64, 255), (64, 128, 255, 255), (255, 255, 255, 255))
    return [(x, y, _rgba(_mix(0.5, np.array([0.8, 0.6, 1.0]) * _tex(tex, _u(x), _v(y))[:3], (1, 1, 1))))
            for x, y in _quadrants()]


def _cells():
    return [(x, y) for x in (4, 12, 20, 28) for y in (4, 12, 20, 28)]


def _light_map_floor(size):
    out = []
    for x, y in _cells():
        z = 0.2 + 0.6 * _v(y)                         # the floor's z, linear from bottom to top
        texel = _tex(S.BASE, _u(x), _v(y), 2)[:3] * _tex(S.LIGHT_MAP, _u(x), _v(y))[:3]
        out.append((x, y, _rgba(_mix(1 - z, texel, (0.5, 0.5, 0.6)))))
    return out


def _lit_fog(size):
    lit = 0.8 * np.array([0.9, 0.8, 0.7])           # C·(k_a + k_d·N·L), N·L = 1
    return [(x, y, _rgba(_mix(0.5, lit * _tex(S.BASE, _u(x), _v(y))[:3], (0.2, 0.3, 0.9)))) for x, y in _quadrants()]


LIT_SURFACE = 0.8 * np.array([0.9, 0.5, 0.3])       # (0.72, 0.4, 0.24)


def _decal(size):
    from conformance.features.compose.shading import DECAL
    out = []
    for x, y in _quadrants():
        t = _tex(DECAL, _u(x), _v(y))
        out.append((x, y, _rgba(LIT_SURFACE * (1 - t[3]) + t[:3] * t[3])))
    return out


def _lit_light_map(size):
    return [(x, y, _rgba(0.8 * _tex(S.BASE, _u(x), _v(y), 2)[:3] * _tex(S.LIGHT_MAP, _u(x), _v(y))[:3]))
            for x, y in _cells()]


def _add_clamps(size):
    glow = S.texels2((128, 128, 128, 255), (255, 64, 0, 255), (0, 0, 0, 255), (64, 255, 255, 255))
    return [(x, y, _rgba(np.minimum(LIT_SURFACE + _tex(glow, _u(x), _v(y))[:3], 1.0) * 128 / 255))
            for x, y in _quadrants()]


def _foliage(size):
    haze = (0.6, 0.6, 0.7)
    leaf = _rgba(_mix(0.7, np.array([40, 160, 40]) / 255, haze))
    backdrop = _rgba(_mix(0.2, (0.8, 0.4, 0.2), haze))
    # the quad spans pixels 4..28, its texels 12 pixels each: leaves bottom left and top right
    return [(10, 22, leaf), (22, 10, leaf), (10, 10, backdrop), (22, 22, backdrop), (1, 1, backdrop)]


def _window(size):
    from conformance.features.compose.transparency import WINDOW
    dst = np.round(255 * _mix(0.2, (0.2, 0.8, 0.2), (0.5, 0.5, 0.5))) / 255      # the scenery as stored
    out = [(2, 2, _rgba(dst))]
    for x, y in ((12, 20), (20, 20), (12, 12), (20, 12)):          # the window's four texels
        t = _tex(WINDOW, (x + 0.5 - 8) / 16, 1 - (y + 0.5 - 8) / 16)
        src = _mix(0.7, t[:3], (0.5, 0.5, 0.5))
        out.append((x, y, _rgba(src * t[3] + dst * (1 - t[3]))))
    return out


def _texel_alpha_blends(size):
    from conformance.features.compose.transparency import WINDOW
    dst = np.array([204, 102, 51]) / 255
    out = []
    for x, y in ((12, 20), (20, 20), (12, 12), (20, 12)):
        t = _tex(WINDOW, (x + 0.5 - 8) / 16, 1 - (y + 0.5 - 8) / 16)
        out.append((x, y, _rgba(t[:3] * t[3] + dst * (1 - t[3]))))
    return out


def _shadow(semi):
    def probes(size):
        floor = lambda x, y: np.round(255 * 0.8 * _tex(S.BASE, _u(x), _v(y))[:3]) / 255     # as stored
        shadow = floor(11, 16) * 0.5 if semi else np.zeros(3)
        caster = np.array([0.85, 0.3, 0.9])
        # the caster spans x ∈ [−0.2, 0.4], its shadow 0.2 to the left: x ∈ [−0.4, 0.2]
        return [(11, 16, _rgba(shadow)), (14, 16, _rgba(caster)), (19, 16, _rgba(caster)),
                (4, 28, _rgba(floor(4, 28))), (28, 4, _rgba(floor(28, 4))), (28, 28, _rgba(floor(28, 28)))]
    return probes


def _motion_blur(size):
    red, blue = np.array([100, 0, 20]) / 255, np.array([0, 20, 100]) / 255        # texels, fogged by ½
    out = []
    for x in range(size):
        cx = (x + 0.5) * 2 / size - 1
        edges = [dx + k * multipass.SQUARE for dx in multipass.SHIFTS for k in (-1, 0, 1)]
        if min(abs(cx - e) for e in edges) < 0.02:
            continue
        total = sum(red if dx - multipass.SQUARE <= cx < dx else blue if dx <= cx < dx + multipass.SQUARE
                    else np.zeros(3) for dx in multipass.SHIFTS)
        out.append((x, size // 2, _rgba(total / 4)))
    return out


def _supersampled(size):
    edge = 5 * size // 8                         # the right edge runs through this column's centre
    return [(size // 4, size // 2, (200 / 255, 0.0, 40 / 255, 1.0)),
            (edge, size // 2, (0.0, 20 / 255, 100 / 255, 1.0))]    # half of the samples: blue / 2


def _program_minifies(size):
    # every level from 1 on is the checker's box average (100, 50, 40); the quad minifies by
    # ≥ 2 texels a pixel, so the trilinear lookup reads only those; Diff = k_a + k_d = 0.8
    avg = np.array([100, 50, 40]) / 255
    c = size // 2
    return [(x, y, _rgba(0.8 * avg)) for x, y in ((c, c), (c - 3, c - 3), (c + 3, c + 2))]


def _stencil_mask(size):
    out = []
    blue = (0.0, 0.0, 1.0)
    for x, y in ((10, 22), (22, 10)):            # the foliage's leaves marked the stencil
        out.append((x, y, _rgba(_mix(0.7, _tex(S.BASE, _u(x), _v(y), 2)[:3], blue))))
    return out + [(10, 10, (0.0, 0.0, 0.0, 1.0)), (22, 22, (0.0, 0.0, 0.0, 1.0))]


# (feature, case) -> (target size, probes(size) -> [(x, y, rgba)], tolerance)
HAND = {
    ("compose.textured_fog", "issue_red_triangle_replace_under_linear_fog"): (16, _issue, OPAQUE),
    ("compose.textured_fog", "modulate_vertex_colour_under_exp_fog"): (SIZE, _exp_modulate, OPAQUE),
    ("compose.textured_fog", "light_map_times_base_on_fogged_floor"): (SIZE, _light_map_floor, OPAQUE),
    ("compose.textured_fog", "lit_textured_quad_under_fog"): (SIZE, _lit_fog, OPAQUE),
    ("compose.lit_texture", "decal_over_a_lit_surface"): (SIZE, _decal, OPAQUE),
    ("compose.lit_texture", "lit_base_times_light_map"): (SIZE, _lit_light_map, OPAQUE),
    ("compose.lit_texture", "add_saturates_before_the_next_stage"): (SIZE, _add_clamps, OPAQUE),
    ("compose.alpha_cutout", "alpha_tested_foliage_under_fog"): (SIZE, _foliage, OPAQUE),
    ("compose.textured_blend", "textured_window_in_front_of_a_fogged_scene"): (SIZE, _window, BLENDED),
    ("compose.textured_blend", "texel_alpha_blends_not_the_vertex_alpha"): (SIZE, _texel_alpha_blends, BLENDED),
    ("compose.shadow_on_texture", "planar_shadow_on_a_textured_lit_floor_opaque"): (SIZE, _shadow(False), OPAQUE),
    ("compose.shadow_on_texture", "planar_shadow_on_a_textured_lit_floor_semi"): (SIZE, _shadow(True), BLENDED),
    ("compose.multipass_textured", "textured_square_in_motion_blur"): (SIZE, _motion_blur, OPAQUE),
    ("compose.shading_tricks", "program_minifying_its_texture"): (SIZE, _program_minifies, OPAQUE),
    ("compose.pipeline", "alpha_tested_stencil_mask_across_passes"): (SIZE, _stencil_mask, OPAQUE),
}
# cases the moderngl backend answers `unsupported` today (issue 19's renderer work): held to the
# same hand-computed pixels, expected to fail until it draws them
NOT_YET_ON_MODERNGL = {
    ("compose.multipass_textured", "supersampled_textured_quad"): (SIZE, _supersampled, OPAQUE),
}


def _render_on(driver, cases):
    spec = [[fid, case, size, [(x, y) for x, y, _ in probes(size)]] for (fid, case), (size, probes, _) in cases.items()]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, str(Path(__file__)), driver], input=json.dumps(spec), text=True,
                          capture_output=True, timeout=300, cwd=ROOT, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    got = json.loads(done.stdout.strip().splitlines()[-1])
    if "unavailable" in got:
        pytest.skip(f"no EGL OpenGL driver here: {got['unavailable']}")
    return got


def _check(got, cases):
    wrong = []
    for (fid, case), (size, probes, tol) in cases.items():
        answer = got[f"{fid}/{case}/{size}"]
        if "unsupported" in answer:
            wrong.append(f"{case}: unsupported ({answer['unsupported']})")
            continue
        for (x, y, want), have in zip(probes(size), answer["pixels"]):
            if np.abs(np.asarray(have) - np.asarray(want)).max() > tol:
                wrong.append(f"{case} [{x},{y}]: got {np.round(np.asarray(have) * 255, 1).tolist()}, "
                             f"hand {np.round(np.asarray(want) * 255, 1).tolist()}")
    return wrong


@pytest.fixture(scope="module")
def llvmpipe():
    return _render_on("llvmpipe", {**HAND, **NOT_YET_ON_MODERNGL})


def test_every_hand_computed_case_exists_and_is_directed():
    for fid, case in {**HAND, **NOT_YET_ON_MODERNGL}:
        assert case in dict(get(fid).directed(SIZE)), (fid, case)
    assert {fid for fid, _ in HAND} == set(IDS)          # every feature has a case worked out by hand


def test_hand_computed_pixels_hold_on_moderngl_llvmpipe(llvmpipe):
    assert _check(llvmpipe, HAND) == []


def test_supersampled_textured_pixels_on_moderngl_llvmpipe(llvmpipe):
    assert _check(llvmpipe, NOT_YET_ON_MODERNGL) == []


def test_program_texture_is_minified_at_every_target_size():
    """The programmed quad spans PROGRAM_EXTENT·size pixels; its checker must be at least twice as
    many texels, so the trilinear lookup never reaches level 0 (where a checker is not uniform)."""
    for size in (16, 32, 64, 128, 256):
        pixels = tricks.PROGRAM_EXTENT * size
        assert tricks.program_texture_side(size) / pixels >= 2.0, size


def _far(a, b, steps=10) -> bool:
    return np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64)).max() > steps * STEP


def test_the_hand_computed_cases_tell_the_wrong_orders_apart():
    """Each bug the issue names, worked out by hand on a directed case, moves a probe by more than
    ten steps: fog before texturing, a combine left unclamped for the next stage, the alpha test
    reading the colour before texturing, fog before the alpha test's blend reads it."""
    # fog before the texture stage: `replace` then overwrites the fogged colour with red
    (_, _, right), = _issue(16)
    assert _far(right, (1.0, 0.0, 0.0, 1.0))
    # the add stage left unclamped (0.72 + 0.5 = 1.22) before the modulating stage
    x, y, clamped = _add_clamps(SIZE)[0]
    glow = S.texels2((128, 128, 128, 255), (255, 64, 0, 255), (0, 0, 0, 255), (64, 255, 255, 255))
    assert _far(clamped[:3], (LIT_SURFACE + _tex(glow, _u(x), _v(y))[:3]) * 128 / 255)
    # the alpha test reading the vertex alpha (1 on the foliage's quad): holes drawn as texels (0, 0, 0)
    holes = [want for px, py, want in _foliage(SIZE) if (px, py) == (10, 10)]
    assert _far(holes[0], _rgba(_mix(0.7, np.zeros(3), (0.6, 0.6, 0.7))))
    # the light map applied after fog instead of before: the fog colour darkened too
    x, y, want = _light_map_floor(SIZE)[1]
    z = 0.2 + 0.6 * _v(y)
    late = _mix(1 - z, _tex(S.BASE, _u(x), _v(y), 2)[:3], (0.5, 0.5, 0.6)) * _tex(S.LIGHT_MAP, _u(x), _v(y))[:3]
    assert _far(want[:3], late)


def test_a_textured_level_of_detail_needs_the_coordinates_its_stages_read():
    """A level is drawn in place of the mesh with the draw's stages: a level without the uvs a
    stage reads is refused by the contract (one line naming it), not left to a renderer."""
    from dataclasses import replace

    from conformance.contract.scene import Mesh, SceneError
    scene = dict(get("compose.shading_tricks").directed(SIZE))["textured_levels_of_detail_in_fog"]
    d = scene.passes[0].draws[0]
    bare = Mesh(positions=d.lod.levels[0].positions)
    broken = replace(d, lod=replace(d.lod, levels=(bare,)))
    with pytest.raises(SceneError, match=r"^passes\[0\]\.draws\[0\]\.lod\.levels\[0\]\.uvs: required by stages\[0\]"):
        Scene(target=scene.target, passes=(replace(scene.passes[0], draws=(broken,)),), textures=scene.textures)
