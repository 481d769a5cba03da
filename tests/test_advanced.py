"""The advanced family: the exact derivatives of the reference's bump mapping, the level-of-
detail rule, the contract's new fields (defaulted, left out of old files, hostile input
refused in one line) and the catalogue's scenes."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conformance.contract.scene import Scene
from conformance.features import get, select
from reference import bump, lod, render
from tests.conftest import run_cli

ADVANCED_IDS = ["bump.map", "envmap.sphere", "envmap.cube", "envmap.bump", "shader.seed_program", "lod.select"]
SIZE = 32


# ---------------------------------------------------------------- exact derivatives

def _analytic(kind, a, fu, fv, u, v):
    """∂b/∂u, ∂b/∂v of the two closed-form heights, differentiated by hand."""
    w = 2 * math.pi
    if kind == 0:   # a·sin(2π fu u)·sin(2π fv v)
        return (a * w * fu * math.cos(w * fu * u) * math.sin(w * fv * v),
                a * w * fv * math.sin(w * fu * u) * math.cos(w * fv * v))
    c = a * w * math.cos(w * (fu * u + fv * v))   # a·sin(2π (fu u + fv v))
    return c * fu, c * fv


@settings(max_examples=200, deadline=None, database=None, derandomize=True)
@given(kind=st.sampled_from((0, 1)), a=st.floats(0.0, 1.0), fu=st.floats(0.0, 16.0),
       fv=st.floats(0.0, 16.0), u=st.floats(-4.0, 4.0), v=st.floats(-4.0, 4.0))
def test_jax_grad_of_the_height_agrees_with_the_analytic_derivatives(kind, a, fu, fv, u, v):
    params = np.zeros(bump.N_PARAMS)
    params[0], params[2], params[3], params[4] = kind, a, fu, fv
    bu, bv = (float(x) for x in bump.gradient(params, u, v))
    au, av = _analytic(kind, a, fu, fv, u, v)
    assert abs(bu - au) <= 1e-9 and abs(bv - av) <= 1e-9, (bu, au, bv, av)


@pytest.mark.parametrize("kind, size, uv, su, sv", [
    (0, (1.5, 0.5), (0.3, 0.7), (3.0, 0, 0), (0, 1.0, 0)),
    # sphere of radius 2 at u = 0, v = 1/2 (the equator): S_u = 2π·2·(0, 1, 0), S_v = π·2·(0, 0, 1)
    (1, (2.0, 1.0), (0.0, 0.5), (0, 4 * math.pi, 0), (0, 0, 2 * math.pi)),
    # torus R = 1, r = 0.25 at u = 0, v = 0: S_u = 2π(R + r)(0, 1, 0), S_v = 2π r (0, 0, 1)
    (2, (1.0, 0.25), (0.0, 0.0), (0, 2 * math.pi * 1.25, 0), (0, 0, 2 * math.pi * 0.25)),
])
def test_jacfwd_tangent_frame_of_the_parametric_surfaces(kind, size, uv, su, sv):
    import jax
    import jax.numpy as jnp
    J = np.asarray(jax.jacfwd(lambda q: bump.surface(kind, size[0], size[1], q))(jnp.asarray(uv)))
    assert np.allclose(J[:, 0], su, atol=1e-12) and np.allclose(J[:, 1], sv, atol=1e-12)


@settings(max_examples=100, deadline=None, database=None, derandomize=True)
@given(kind=st.sampled_from((0, 1)), a=st.floats(1e-3, 0.1), fu=st.floats(0.0, 4.0),
       fv=st.floats(0.0, 4.0), u=st.floats(0.0, 1.0), v=st.floats(0.0, 1.0))
def test_the_central_difference_a_backend_takes_stays_within_the_error_bound(kind, a, fu, fv, u, v):
    """The bound the reference's tolerance is built from holds for float32 central differences."""
    h = np.float32(bump.FD_STEP)
    f32 = np.float32

    def b(uu, vv):
        w = f32(2 * math.pi)
        if kind == 0:
            return f32(a) * np.sin(w * f32(fu) * uu) * np.sin(w * f32(fv) * vv)
        return f32(a) * np.sin(w * (f32(fu) * uu + f32(fv) * vv))

    u32, v32 = f32(u), f32(v)
    du = (b(u32 + h, v32) - b(u32 - h, v32)) / (f32(2) * h)
    dv = (b(u32, v32 + h) - b(u32, v32 - h)) / (f32(2) * h)
    au, av = _analytic(kind, a, fu, fv, float(u32), float(v32))
    bound = bump.truncation_error(a, (fu, fv)) + bump.rounding_error(a, (fu, fv), 1.0, 2.0 ** -24)
    assert abs(du - au) <= bound and abs(dv - av) <= bound


# ---------------------------------------------------------------- level of detail

def test_lod_rule_and_budget_in_the_reference():
    cases = dict(get("lod.select").directed(64))
    levels = lambda name: lod.resolve(cases[name])[1]
    assert levels("distance_three_levels") == [0, 1, 2]
    assert levels("projected_size_two_levels") == [0, 1, 2]
    assert levels("triangle_budget_coarsens_later_draws") == [0, 0, 1, 2]
    assert levels("budget_too_small_takes_coarsest") == [2, 2]
    assert render(cases["distance_three_levels"]).info["lod_levels"] == [0, 1, 2]


# ---------------------------------------------------------------- the contract

def test_old_scenes_keep_their_json_and_hash():
    from conformance.features import get as feature
    _, scene = feature("mesh.triangles").directed(16)[0]
    text = scene.to_json()
    assert '"bump"' not in text and '"lod"' not in text and '"lod_budget"' not in text
    assert Scene.from_json(text).content_hash() == scene.content_hash()


def _bump_scene(**bump_fields):
    return {"passes": [{"draws": [{
        "mesh": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1]] * 3,
                 "uvs": [[0, 0], [1, 0], [0, 1]]},
        "shading": "phong", "bump": {"height": "sines", **bump_fields}}]}]}


def _lod_scene(**lod_fields):
    tri = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}
    return {"passes": [{"draws": [{"mesh": tri, "lod": {"levels": [tri], "thresholds": [2.0], **lod_fields}}]}]}


def _textured(draw, textures):
    return {"textures": textures, "passes": [{"lights": [{"type": "directional"}], "draws": [draw]}]}


_TRI = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "normals": [[0, 0, 1]] * 3, "uvs": [[0, 0], [1, 0], [0, 1]]}
_TEX = {"name": "t", "size": [1, 1], "texels": [[[255, 255, 255, 255]]]}
_CUBE = {"name": "c", "kind": "cube", "size": [1, 1], "texels": [[[[255, 255, 255, 255]]]] * 6}

HOSTILE_TEXTURED = {
    "envmap_unknown_texture": (_textured({"mesh": _TRI, "shading": "phong", "envmap": {"texture": "sky"}}, [_TEX]),
                               "passes[0].draws[0].envmap.texture: unknown texture 'sky' (textures: t)"),
    "envmap_cube_needs_cube_texture": (
        _textured({"mesh": _TRI, "shading": "phong", "envmap": {"texture": "t", "mapping": "cube"}}, [_TEX]),
        "envmap.texture: texture 't' is not a cube texture"),
    "envmap_bump_on_a_cube": (
        _textured({"mesh": _TRI, "shading": "phong",
                   "envmap": {"texture": "c", "mapping": "cube", "bump_texture": "t"}}, [_TEX, _CUBE]),
        "envmap.bump_texture: environment-map bump mapping offsets sphere-map coordinates"),
    "envmap_nan_matrix": (
        _textured({"mesh": _TRI, "shading": "phong",
                   "envmap": {"texture": "t", "bump_texture": "t", "bump_matrix": [[float("nan"), 0], [0, 1]]}}, [_TEX]),
        "envmap.bump_matrix: value nan"),
    "envmap_unlit": (_textured({"mesh": _TRI, "envmap": {"texture": "t"}}, [_TEX]),
                     "passes[0].draws[0].envmap: needs 'phong' shading"),
    "program_unknown": (_textured({"mesh": _TRI, "shading": "gouraud", "program": {"name": "toon", "texture": "t"}},
                                  [_TEX]), "program.name: 'toon' is not one of seed"),
    "program_without_texture": (_textured({"mesh": _TRI, "shading": "gouraud", "program": {"texture": "x"}}, [_TEX]),
                                "program.texture: 'x' is not a 2d texture"),
    "program_point_light": ({"textures": [_TEX], "passes": [{"lights": [{"type": "point"}], "draws": [
        {"mesh": _TRI, "shading": "gouraud", "program": {"texture": "t"}}]}]},
        "program: the lecture's program lights by the pass's first light"),
}

HOSTILE = {
    "bump_unknown_height": (_bump_scene(height="noise"), "passes[0].draws[0].bump.height: 'noise' is not one of"),
    "bump_nan_amplitude": (_bump_scene(amplitude=float("nan")), "passes[0].draws[0].bump.amplitude: value nan"),
    "bump_negative_frequency": (_bump_scene(frequency=[-1, 2]), "bump.frequency: components must be >= 0"),
    "bump_unknown_surface": (_bump_scene(surface="klein"), "bump.surface: 'klein' is not one of"),
    "bump_without_uvs": ({"passes": [{"draws": [{"mesh": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                                                          "normals": [[0, 0, 1]] * 3},
                                                 "shading": "phong", "bump": {}}]}]},
                         "passes[0].draws[0].mesh.uvs: required for a bump map"),
    "bump_unlit": ({"passes": [{"draws": [{"mesh": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                                                    "uvs": [[0, 0], [1, 0], [0, 1]]}, "bump": {}}]}]},
                   "passes[0].draws[0].bump: needs 'phong' shading"),
    "lod_nan_threshold": (_lod_scene(thresholds=[float("nan")]), "lod.thresholds[0]: value nan is not finite"),
    "lod_thresholds_mismatch": (_lod_scene(thresholds=[1.0, 2.0]), "lod.thresholds: 2 thresholds for 1 coarser levels"),
    "lod_unknown_rule": (_lod_scene(rule="random"), "lod.rule: 'random' is not one of"),
    "lod_no_levels": (_lod_scene(levels=[], thresholds=[]), "lod.levels: 0 levels is outside"),
    "lod_negative_budget": ({**_lod_scene(), "lod_budget": -1}, "lod_budget: -1 is outside"),
}


@pytest.mark.parametrize("name", sorted(HOSTILE) + sorted(HOSTILE_TEXTURED))
def test_hostile_advanced_fields_are_one_line_exit_2(name, capsys, tmp_path):
    data, message = {**HOSTILE, **HOSTILE_TEXTURED}[name]
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data))   # json writes nan as NaN, which the loader reads
    out = tmp_path / "replay"
    assert run_cli("replay", path, "--backend", "numba", "--out", out) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()


# ---------------------------------------------------------------- environment maps

def test_cube_face_selection_follows_the_gl_table():
    """OpenGL §8.13: the major axis picks the face, sc/tc as the table gives."""
    import jax.numpy as jnp
    from reference import envmap
    cases = {(1, 0.2, -0.4): (0, 0.5 * (0.4 + 1), 0.5 * (-0.2 + 1)), (-1, 0.2, -0.4): (1, 0.5 * (-0.4 + 1), 0.4),
             (0.2, 1, 0.4): (2, 0.6, 0.7), (0.2, -1, 0.4): (3, 0.6, 0.3),
             (0.2, -0.4, 1): (4, 0.6, 0.7), (0.2, -0.4, -1): (5, 0.4, 0.7)}
    for r, (face, s, t) in cases.items():
        f, ss, tt = envmap.cube_coords(jnp.asarray(r, dtype=jnp.float64)[:, None])
        assert int(f[0]) == face and abs(float(ss[0]) - s) < 1e-12 and abs(float(tt[0]) - t) < 1e-12, r


def test_sphere_map_centre_is_the_reflection_back_at_the_viewer():
    import jax.numpy as jnp
    from reference import envmap
    # a mirror facing the viewer (who looks along +z in view space) reflects straight back
    r = envmap.reflect_gl(jnp.asarray([[0.0], [0.0], [-1.0]]), jnp.asarray([[0.0], [0.0], [3.0]]))
    s, t = envmap.sphere_coords(r)
    assert np.allclose(np.asarray(r)[:, 0], (0, 0, 1)) and abs(float(s[0]) - 0.5) < 1e-12 and abs(float(t[0]) - 0.5) < 1e-12


# ---------------------------------------------------------------- the catalogue

def test_advanced_family_is_registered():
    assert [f.id for f in select("advanced")] == ADVANCED_IDS
    assert all(f.family == "advanced" for f in select("bump.*,lod.*"))


def _examples(fid, n):
    scenes = []

    @settings(max_examples=n, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(get(fid).strategy(SIZE))
    def collect(scene):
        scenes.append(scene)

    collect()
    return scenes


@pytest.mark.parametrize("fid", ADVANCED_IDS)
def test_directed_and_generated_scenes_round_trip_and_shrink_small(fid):
    for _, scene in get(fid).directed(SIZE):
        assert Scene.from_json(scene.to_json()) == scene
    generated = _examples(fid, 40)
    for scene in generated[:10]:
        assert Scene.from_json(scene.to_json()) == scene
    drawn = [min(d.mesh.triangle_count for p in s.passes for d in p.draws) for s in generated]
    assert min(drawn) in (1, 2), sorted(drawn)
