"""The glfixed backend (backends/glfixed_backend): Mesa's own fixed-function pipeline against the
reference — a short CI pass on llvmpipe, the lighting equation on generated scenes with the
specular term off (where fixed function and the spec are one model), planted bugs that fail
their own feature, and the reasons it gives for what it cannot stand for.

Every render happens in a worker process (BackendWorker): Mesa reads GALLIUM_DRIVER once per
process, and this process must stay free for the other GL tests.
"""
from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import reference
from conformance.features import get
from conformance.harness.worker import BackendWorker, WorkerUnavailable
from conformance.judge import judge
from conformance.precision import Precision
from tests.conftest import load_summary

SIZE = 32


@pytest.fixture(scope="module")
def glfixed():
    worker = BackendWorker("glfixed", {"driver": "llvmpipe"})
    try:
        hello = worker.start()
    except WorkerUnavailable as exc:
        pytest.skip(f"no compatibility-profile EGL context here ({exc})")
    yield worker, Precision.from_dict(hello.precision)
    worker.close()


def conformance(*argv, timeout=600):
    return subprocess.run([sys.executable, "-m", "conformance", *map(str, argv)], capture_output=True,
                          text=True, timeout=timeout)


def _verdict(worker, precision, scene, feature_id):
    outcome = worker.render(scene)
    assert outcome.kind == "ok", outcome.detail
    return judge(reference.render(scene, precision), outcome.frame, get(feature_id).policy)


def test_short_ci_pass_on_llvmpipe(glfixed, tmp_path):
    """A few features end to end through the CLI, the judge unchanged: each passes (or warns)."""
    features = "mesh.triangles,shade.gouraud,fog.exp,stencil.ops,texture.combine"
    done = conformance("run", "--backend", "glfixed", "--driver", "llvmpipe", "--features", features,
                       "--examples", 1, "--seed", 1, "--size", 16, "--out", tmp_path / "run", "--quiet")
    rows = load_summary(tmp_path / "run")["rows"]
    assert {r["feature"] for r in rows} == set(features.split(","))
    bad = [(r["feature"], r["status"]) for r in rows if r["status"] not in ("pass", "warn")]
    assert not bad, done.stdout[-3000:]
    assert done.returncode == 0, done.stdout[-3000:]


LIT = ("light.phong", "shade.flat", "shade.gouraud")


def _specular_free(scene) -> bool:
    """Whether glfixed can stand for a lit scene: lit per vertex (flat or Gouraud), k_s = 0."""
    draws = [d for p in scene.passes for d in p.draws]
    return all(d.shading in ("flat", "gouraud") and d.material.ks == 0 for d in draws)


def test_lit_features_are_judged_where_the_specular_term_is_off(glfixed, tmp_path):
    """light.phong (per vertex), shade.flat and shade.gouraud on llvmpipe: every specular-free
    directed case and some generated scenes are judged and pass; every specular or per-pixel
    one is refused as unsupported with its reason; the table says how many were judged."""
    done = conformance("run", "--backend", "glfixed", "--driver", "llvmpipe", "--features", ",".join(LIT),
                       "--examples", 6, "--seed", 1, "--size", 16, "--out", tmp_path / "run", "--quiet")
    assert done.returncode == 0, done.stdout[-3000:]
    records = [json.loads(line) for line in (tmp_path / "run" / "results.jsonl").read_text().splitlines()]
    for fid in LIT:
        free = {n for n, s in get(fid).directed(16) if _specular_free(s)}
        assert len(free) >= 5, fid
        mine = [r for r in records if r["feature"] == fid]
        judged = [r for r in mine if r["status"] != "unsupported"]
        assert {r["name"] for r in judged if r["phase"] == "directed"} == free, fid
        assert all(r["status"] == "pass" for r in judged), [(r["name"], r["reason"]) for r in judged]
        assert any(r["phase"] == "generated" for r in judged), fid
        refused = [r for r in mine if r["status"] == "unsupported"]
        assert refused and all("half vector" in r["reason"] or "per vertex" in r["reason"] for r in refused)
        line = next(l for l in done.stdout.splitlines() if l.startswith(f"{fid} ") and "glfixed/llvmpipe" in l)
        assert f"{len(mine)} ({len(judged)} judged)" in line, line


def test_a_declared_feature_with_no_scene_judged_says_unsupported_and_why(glfixed, tmp_path):
    cases = "shade.gouraud/sphere_gouraud,shade.gouraud/highlight_missed_between_vertices"   # k_s > 0
    done = conformance("run", "--backend", "glfixed", "--driver", "llvmpipe", "--cases", cases, "--examples", 0,
                       "--size", 16, "--out", tmp_path / "run", "--quiet")
    row = load_summary(tmp_path / "run")["rows"][0]
    assert (row["status"], row["counts"]) == ("unsupported", {"unsupported": 2})
    assert "half vector" in row["reason"]
    text = " ".join(done.stdout.split())
    assert "shade.gouraud on glfixed/llvmpipe: no example judged, unsupported: passes[0].draws[0]: specular" in text


def _without_specular(scene):
    """The same scene with k_s = 0 on every draw: fixed function and the spec are then one model."""
    passes = tuple(replace(p, draws=tuple(replace(d, material=replace(d.material, ks=0.0)) for d in p.draws))
                   for p in scene.passes)
    return replace(scene, passes=passes)


@pytest.mark.parametrize("feature_id", ["shade.gouraud", "shade.flat"])
def test_lighting_equation_matches_with_specular_off(glfixed, feature_id):
    """Generated lit scenes (1–4 directional and point lights, deformed models, two-node
    hierarchies) with the specular term off: Mesa's per-vertex lighting agrees with the spec's."""
    worker, precision = glfixed
    statuses = []

    @settings(max_examples=6, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(get(feature_id).strategy(SIZE))
    def check(scene):
        verdict = _verdict(worker, precision, _without_specular(scene), feature_id)
        statuses.append(verdict.status)
        assert verdict.status in ("pass", "warn"), verdict.reason

    check()
    assert len(statuses) == 6


def test_provoking_vertex_cases_with_specular_off(glfixed):
    """shade.flat's directed provoking-vertex cases (distinct normals and colours per vertex) with
    k_s = 0: GL_LAST_VERTEX_CONVENTION is the spec's last vertex; the planted first-vertex
    convention fails them (the first two checked)."""
    worker, precision = glfixed
    cases = {n: _without_specular(s) for n, s in get("shade.flat").directed(SIZE) if n.startswith("provoking_vertex")}
    assert len(cases) >= 3
    for name, scene in cases.items():
        assert _verdict(worker, precision, scene, "shade.flat").status == "pass", name
    with BackendWorker("backends.glfixed_backend.planted:FirstProvokingVertex", {"driver": "llvmpipe"}) as planted:
        planted.start()
        for name, scene in list(cases.items())[:2]:
            assert _verdict(planted, precision, scene, "shade.flat").status == "fail", name


@pytest.mark.parametrize("variant, feature_id, case, untouched", [
    ("DirectionalLightAsPoint", "shade.gouraud", "clamp_before_interpolation", ("fog.linear", "ramp_start_0.2_end_0.8")),
    ("LinearFogAsExp", "fog.linear", "ramp_start_0.2_end_0.8", ("fog.exp", None)),
    ("DecalAsModulate", "texture.combine", "decal_over_vertex_colours", ("texture.combine", "modulate_over_vertex_colours")),
    # the catalogue's own specular-free cases, as a run judges them: a directional light's w
    # fails light.phong's directional case and not its point-lit one; the first provoking vertex
    # fails a flat strip and not a Gouraud sphere
    ("DirectionalLightAsPoint", "light.phong", "per_vertex_diffuse_directional_from_viewer",
     ("light.phong", "per_vertex_diffuse_point_light_close")),
    ("FirstProvokingVertex", "shade.flat", "provoking_vertex_strip_diffuse", ("shade.gouraud", "sphere_gouraud_diffuse")),
])
def test_planted_bug_fails_its_feature(variant, feature_id, case, untouched, glfixed):
    """Each planted bug (one fixed-function call changed) fails the feature it breaks, and a case
    it does not touch still passes: the suite catches wrong GL state, not only wrong shaders."""
    _, precision = glfixed
    spec = f"backends.glfixed_backend.planted:{variant}"
    with BackendWorker(spec, {"driver": "llvmpipe"}) as worker:
        worker.start()
        scene = dict(get(feature_id).directed(SIZE))[case]
        assert _verdict(worker, precision, scene, feature_id).status == "fail"
        other_id, other_case = untouched
        directed = dict(get(other_id).directed(SIZE))
        other = directed[other_case] if other_case else next(iter(directed.values()))
        assert _verdict(worker, precision, other, other_id).status in ("pass", "warn")


def test_what_fixed_function_cannot_stand_for_says_why(glfixed):
    worker, _ = glfixed
    scenes = dict(get("shade.gouraud").directed(SIZE))
    outcome = worker.render(scenes["sphere_gouraud"])          # k_s = 0.6
    assert outcome.kind == "unsupported" and "half vector" in outcome.detail
    outcome = worker.render(next(iter(dict(get("shade.phong").directed(SIZE)).values())))
    assert outcome.kind == "unsupported" and "per vertex" in outcome.detail
    outcome = worker.render(_without_specular(scenes["sphere_gouraud"]))
    assert outcome.kind == "ok"
    outcome = worker.render(dict(get("light.phong").directed(SIZE))["ambient_only"])     # lit per pixel
    assert outcome.kind == "unsupported" and "per vertex" in outcome.detail
    hello = worker.hello
    assert "shade.phong" not in hello.capabilities and "accum.buffer" in hello.unsupported
    assert {"light.phong", "shade.flat", "fog.linear", "texture.combine", "envmap.cube"} <= hello.capabilities


def test_every_feature_is_declared_or_says_why_not():
    """A run over every family shows each undeclared feature with its reason, not a bare
    "does not declare" (the composition family included)."""
    from backends.glfixed_backend.backend import CAPABILITIES, UNSUPPORTED
    from conformance.features import all_features
    ids = {f.id for f in all_features()}
    assert not CAPABILITIES & set(UNSUPPORTED)
    assert ids - CAPABILITIES == set(UNSUPPORTED), sorted(ids - CAPABILITIES ^ set(UNSUPPORTED))
    assert all(len(why) > 20 for why in UNSUPPORTED.values())


def test_precision_is_what_the_driver_reports(glfixed):
    worker, precision = glfixed
    assert precision.subpixel_bits == 8                    # llvmpipe's GL_SUBPIXEL_BITS
    assert worker.hello.describe["depth_bits"] == {"d16": 16, "d24": 24, "d32f": 32}
    assert "Compatibility Profile" in worker.hello.describe["version"]


def _homogeneous(scene, w=2.0):
    """The same points given as (w·x, w·y, w·z, w): the spec's P (and GL's lighting and fog) are
    the Cartesian points, so the picture must not change."""
    def lift(d):
        pos = np.asarray(d.mesh.positions, dtype=np.float64)
        return replace(d, mesh=replace(d.mesh, positions=np.hstack([pos * w, np.full((len(pos), 1), w)])))
    passes = tuple(replace(p, draws=tuple(lift(d) for d in p.draws)) for p in scene.passes)
    return type(scene).from_json(replace(scene, passes=passes).to_json())


@pytest.mark.xfail(strict=True, reason="Mesa finding (ffvertex_prog.c): the fixed-function vertex program "
                   "takes VP_pli = P_pli - V and fog's |z_e| from the homogeneous eye position without "
                   "dividing by its w; GL and the spec use the Cartesian point (docs/backends.md, glfixed)")
@pytest.mark.parametrize("feature_id, case", [("fog.linear", "perspective_floor"),
                                              ("shade.gouraud", "clamp_before_interpolation")])
def test_homogeneous_positions_light_and_fog_as_their_cartesian_points(glfixed, feature_id, case):
    from conformance.contract.scene import Light
    worker, precision = glfixed
    scene = dict(get(feature_id).directed(SIZE))[case]
    if feature_id == "shade.gouraud":           # a point light: its direction depends on P
        scene = replace(scene, passes=(replace(scene.passes[0], lights=(Light(type="point", position=(0.5, 0.3, -1.5)),)),))
    assert _verdict(worker, precision, scene, feature_id).status == "pass"
    assert _verdict(worker, precision, _homogeneous(scene), feature_id).status == "pass"


def test_debug_shows_the_state_the_driver_drew_with(glfixed):
    """Frame.debug holds the fixed-function state queried from the driver at the draw: a wrong
    GL call shows there as plainly as in the picture."""
    worker, _ = glfixed
    scene = dict(get("fog.linear").directed(SIZE))["ramp_start_0.2_end_0.8"]
    debug = worker.render(scene).frame.debug
    assert "Compatibility Profile" in debug["driver"] and "no program is bound" in debug["driver"]
    assert "GL_FOG on mode 0x2601" in debug["pass 0 draw 0"]          # GL_LINEAR
    lit = _without_specular(dict(get("shade.gouraud").directed(SIZE))["sphere_gouraud"])
    text = worker.render(lit).frame.debug["pass 0 draw 0"]
    assert "GL_LIGHTING on" in text and "GL_NORMALIZE on" in text and "lights on: [0]" in text


@pytest.mark.parametrize("mip", [False, True])
def test_a_cube_texture_in_a_stage_matches_the_reference(glfixed, mip):
    """docs/spec.md, "A cube texture in a stage": the stage's direction picks the face, which is
    read clamped to its edges — as GL_TEXTURE_CUBE_MAP on a fixed-function unit reads it, the
    face chain uploaded face by face when the sampler reads mipmaps."""
    from dataclasses import replace
    worker, precision = glfixed
    scene = dict(get("compose.shading_tricks").directed(SIZE))["cube_texture_in_a_stage_on_a_lit_cube"]
    if mip:
        (pas,) = scene.passes
        draw = pas.draws[0]
        (stage,) = draw.stages
        stage = replace(stage, sampler=replace(stage.sampler, mip_filter="linear"))
        textures = tuple(replace(t, mipmaps="auto") if t.name == stage.sampler.texture else t for t in scene.textures)
        scene = replace(scene, textures=textures,
                        passes=(replace(pas, draws=(replace(draw, stages=(stage,)),) + pas.draws[1:]),))
    verdict = _verdict(worker, precision, scene, "compose.shading_tricks")
    assert verdict.status == "pass", verdict.reason
