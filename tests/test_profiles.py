"""Judging profiles (conformance/profiles.py, docs/spec.md "What OpenGL allows"): `exact` holds a
frame to this suite's pipeline, `gl` only to what OpenGL mandates, both on the same render.

What must hold: a departure OpenGL allows (another fill convention, truncating colour
conversion) fails `exact` and passes `gl`; a violation of OpenGL (cracks or double hits on shared
edges, the wrong provoking vertex, a wrong depth function) fails both; every row, summary,
junit.xml and report shows both verdicts.
"""
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conformance import profiles
from conformance.contract.expectation import Expectation
from conformance.contract.frame import Frame
from conformance.contract.precision import Precision
from conformance.features import get
from conformance.judge import Policy
from reference import render
from reports.html import feature_page_name

from tests.conftest import PASSING, case_records, load_summary, run_cli

NUMBA = "backends.numba_backend.planted:"


# ---------------------------------------------------------------- profiles and policies

def test_parse_keeps_order_and_rejects_unknown_names():
    assert profiles.parse(None) == ("exact",)
    assert profiles.parse("gl, exact,gl") == ("gl", "exact")
    with pytest.raises(profiles.UnknownProfile, match="unknown profile 'vk'"):
        profiles.parse("exact,vk")


def test_gl_widens_snapping_to_four_subpixel_bits_only():
    assert profiles.GL.precision(Precision(subpixel_bits=8)).subpixel_bits == profiles.GL_MIN_SUBPIXEL_BITS == 4
    assert profiles.GL.precision(Precision(subpixel_bits=3)).subpixel_bits == 3
    assert profiles.EXACT.precision(Precision(subpixel_bits=8)).subpixel_bits == 8


def test_features_derive_their_gl_policy_unless_they_name_one():
    feature = get("raster.coverage")
    assert feature.policy_for("exact") is feature.policy
    gl = feature.policy_for("gl")
    assert gl.color_extra_steps == profiles.GL_COLOR_CONVERSION_STEPS and not gl.check_bias
    custom = Policy(color_relaxed_extra=0.1)
    named = type(feature)(**{**feature.__dict__, "profile_policies": {"gl": custom}})
    assert named.policy_for("gl") is custom


def test_color_extra_steps_accepts_the_other_nearest_value_only():
    """GL's conversion to fixed point may store either nearest value: 0.5 step more, not more."""
    exact = np.full((1, 1, 4), 100.4 / 255)
    ideal = np.full((1, 1, 4), 100 / 255)
    e = Expectation(color=ideal, color_candidates=ideal[None], color_tolerance=np.full((1, 1, 4), 0.5 / 255),
                    ambiguous=np.zeros((1, 1), bool), color_exact=exact, color_step=1 / 255)
    up = Frame(color=np.full((1, 1, 4), 101 / 255, np.float32))
    two_up = Frame(color=np.full((1, 1, 4), 102 / 255, np.float32))
    plain, gl = Policy(check_bias=False), profiles.GL.derive(Policy())
    from conformance.judge import judge
    assert judge(e, up, plain).status == "warn"
    assert judge(e, up, gl).status == "pass"
    assert judge(e, two_up, gl).status != "pass"


def test_a_gl_failure_names_its_rule_bound_measured_value_and_pixel():
    """A gl failure is an accusation: it quotes the sentence it rests on (GL_RULES) and says how
    far beyond the bound the frame is, where; an exact failure cites nothing."""
    ideal = np.full((2, 3, 4), 100 / 255)
    e = Expectation(color=ideal, color_candidates=ideal[None], color_tolerance=np.full((2, 3, 4), 0.5 / 255),
                    ambiguous=np.zeros((2, 3), bool), color_exact=ideal, color_step=1 / 255)
    got = ideal.copy()
    got[1, 2, 1] = 110 / 255                                  # pixel (x=2, y=1), green, 10 steps off
    frame = Frame(color=got.astype(np.float32))
    policy = get("texture.anisotropic").policy_for("gl")
    v = profiles.judge_as(profiles.GL, e, frame, policy, {}, "texture.anisotropic")
    assert v.status == "fail"
    assert v.rule["cite"].startswith("ARB_texture_filter_anisotropic")
    assert "TEXTURE_BASE_LEVEL" in v.rule["quote"]
    assert v.rule["pixel"] == [2, 1] and v.rule["channel"] == "G"
    assert v.rule["measured"] == pytest.approx(10 / 255, abs=1e-6)
    assert v.rule["bound"] == pytest.approx(1 / 255, abs=1e-9)       # half a step + GL's other half
    assert "[gl rule: ARB_texture_filter_anisotropic" in v.reason and "at (2,1)" in v.reason
    assert v.to_dict()["rule"] == v.rule
    unruled = profiles.judge_as(profiles.GL, e, frame, policy, {}, "shader.seed_program")
    assert unruled.rule["cite"].startswith("none")
    plain = profiles.judge_as(profiles.EXACT, e, frame, get("texture.anisotropic").policy, {}, "texture.anisotropic")
    assert plain.status == "fail" and plain.rule is None and "gl rule" not in plain.reason


def test_ties_outside_raster_and_depth_take_the_candidates_under_both_profiles():
    assert profiles.for_feature(profiles.EXACT, "fog.linear").ties == "any"
    assert profiles.for_feature(profiles.EXACT, "texture.bilinear").ties == "any"
    assert profiles.for_feature(profiles.EXACT, "raster.coverage").ties == "top-left"
    assert profiles.for_feature(profiles.EXACT, "depth.test").ties == "top-left"
    assert profiles.for_feature(profiles.EXACT, "fog.linear").name == "exact"


# ---------------------------------------------------------------- the reference's tie candidates

def test_gl_reference_gives_both_owners_of_a_shared_edge_sample():
    _, scene = get("raster.coverage").directed(32)[0]      # two triangles sharing the diagonal
    top_left = render(scene, Precision())
    anyrule = render(scene, Precision(subpixel_bits=4), ties="any")
    on_edge = (10, 10)                                       # a pixel centre on the diagonal
    assert len(np.unique(top_left.color_candidates[:, on_edge[1], on_edge[0], :3], axis=0)) == 1
    owners = np.unique(anyrule.color_candidates[:, on_edge[1], on_edge[0], :3], axis=0)
    assert len(owners) == 2 and not np.any(np.all(owners == 0, axis=-1))   # both colours, never a crack
    assert anyrule.ambiguous[on_edge[1], on_edge[0]] and not top_left.ambiguous.any()


# ---------------------------------------------------------------- the exactly-once check

def _swap_scene():
    return dict(get("raster.coverage").directed(64))["shared_edges_in_both_orders"]


def test_order_swap_case_is_marked_and_its_halves_agree_in_the_reference():
    scene = _swap_scene()
    shift = scene.meta[profiles.ORDER_SWAP]
    assert shift == 32
    e = render(scene, Precision(subpixel_bits=4), ties="any")
    assert np.array_equal(e.color[:, :shift], e.color[:, shift:])
    assert not profiles.order_swap_mismatch(e, Frame(color=e.color.astype(np.float32)), shift).any()


def test_exactly_once_check_fails_a_frame_whose_orders_differ_only_under_gl():
    scene = _swap_scene()
    shift = scene.meta[profiles.ORDER_SWAP]
    e = render(scene, Precision(subpixel_bits=4), ties="any")
    color = e.color.astype(np.float32).copy()
    # pixel (2,2) is on the shared diagonal: the first order shows its other owner (a legitimate
    # candidate on its own), the second order keeps the first owner — a double hit's signature
    other = [c for c in e.color_candidates[:, 2, 2] if not np.allclose(c, e.color[2, 2])]
    assert other
    color[2, 2] = other[0]
    frame = Frame(color=color)
    gl = profiles.judge_as(profiles.GL, e, frame, get("raster.coverage").policy_for("gl"), scene.meta)
    assert gl.status == "fail" and gl.reason.startswith("exactly once: 1 sample(s) differ")
    assert gl.metrics["order_swap_pixels"] == 1 and gl.bad_mask[2, 2] and gl.bad_mask[2, 2 + shift]
    plain = profiles.judge_as(profiles.GL, e, frame, get("raster.coverage").policy_for("gl"), {})
    assert plain.status == "pass"        # without the mark the pixel alone is a legitimate owner



@pytest.mark.parametrize("profile", list(profiles.PROFILES.values()), ids=list(profiles.PROFILES))
def test_every_profile_fails_a_frame_that_drew_other_levels_of_detail(profile):
    """The LoD check is the profiles' (judge_as): the image may match, the levels drawn must too."""
    name, scene = get("lod.select").directed(32)[0]
    e = render(scene, profile.precision(Precision()), ties=profile.ties)
    assert e.info["lod_levels"] == [0, 1, 2], name
    policy = get("lod.select").policy_for(profile.name)
    frame = lambda levels: Frame(color=e.color.astype(np.float32), info={"lod_levels": levels})
    assert profiles.judge_as(profile, e, frame([0, 1, 2]), policy, scene.meta).status == "pass"
    assert profiles.judge_as(profile, e, Frame(color=e.color.astype(np.float32)), policy, scene.meta).status == "pass"
    wrong = profiles.judge_as(profile, e, frame([2, 1, 0]), policy, scene.meta)
    assert wrong.status == "fail"
    assert wrong.reason.startswith("LoD: drew levels [2, 1, 0], the rule selects [0, 1, 2]; image: "), wrong.reason


# ---------------------------------------------------------------- planted bugs, end to end

@pytest.mark.parametrize("planted, feature", [
    ("EdgeCracks", "raster.coverage"),              # a shared edge's samples drawn by neither
    ("EdgeDoubleHits", "raster.coverage"),          # drawn by both
    ("FirstProvokingVertex", "shade.flat"),         # GL's default provoking vertex is the last
    ("DepthFuncOffByOne", "depth.test"),            # less acts as lequal
])
def test_gl_violations_fail_under_both_profiles(planted, feature, tmp_path):
    """Beside the unplanted numba on the same directed cases: the plant turns cases numba passes
    under both profiles to fail under both."""
    from backends import registry
    name = registry.resolve(NUMBA + planted).name
    out = tmp_path / "run"
    assert run_cli("run", "--backend", f"numba,{NUMBA}{planted}", "--features", feature, "--examples", 0,
                   "--profile", "exact,gl", "--out", out, "--quiet") == 1
    rows = {r["backend"]: r for r in load_summary(out)["rows"]}
    assert rows[name]["status"] == "fail"
    assert {p: v["status"] for p, v in rows[name]["profiles"].items()} == {"exact": "fail", "gl": "fail"}
    honest = {(r["scene_hash"]): r for r in case_records(out) if r["backend"] == "numba"}
    broken = [r["case"] for r in case_records(out) if r["backend"] == name
              and all(v["status"] == "fail" for v in r["profiles"].values())
              and all(v["status"] in PASSING for v in honest[r["scene_hash"]]["profiles"].values())]
    assert broken, "no case that unplanted numba passes under both profiles fails under both"


@pytest.fixture(scope="module")
def departures(tmp_path_factory):
    """A run with departures OpenGL allows: another fill convention, truncated colour."""
    out = tmp_path_factory.mktemp("profiles") / "run"
    code = run_cli("run", "--backend", f"numba,{NUMBA}BottomRightFill,{NUMBA}TruncatedColor,{NUMBA}EdgeDoubleHits",
                   "--features", "raster.coverage,mesh.triangles", "--examples", 10, "--seed", 1,
                   "--profile", "exact,gl", "--out", out, "--quiet")
    return code, out


def _verdicts(summary):
    return {(r["feature"], r["backend"]): {p: v["status"] for p, v in r["profiles"].items()}
            for r in summary["rows"]}


def test_departures_gl_allows_pass_gl_and_fail_exact(departures):
    code, out = departures
    assert code == 1
    summary = load_summary(out)
    v = _verdicts(summary)
    assert v[("raster.coverage", "planted-bottom-right")] == {"exact": "fail", "gl": "pass"}
    assert v[("mesh.triangles", "planted-truncated-color")] == {"exact": "fail", "gl": "pass"}
    assert v[("raster.coverage", "planted-edge-double-hits")] == {"exact": "fail", "gl": "fail"}
    for feature in ("raster.coverage", "mesh.triangles"):
        assert v[(feature, "numba")] == {"exact": "pass", "gl": "pass"}
    rows = {(r["feature"], r["backend"]): r for r in summary["rows"]}
    truncated = rows[("mesh.triangles", "planted-truncated-color")]
    assert truncated["status"] == "fail" and truncated["profiles"]["exact"]["bias"] == "fail"
    assert truncated["profiles"]["gl"]["bias"] is None          # gl has no bias verdict
    # one render per example: every record carries both verdicts, judged on it
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    swapped = next(r for r in records if r["backend"] == "planted-edge-double-hits"
                   and r["name"] == "shared_edges_in_both_orders")
    assert swapped["profiles"]["gl"]["status"] == "fail"
    assert swapped["profiles"]["gl"]["reason"].startswith("exactly once:")
    assert all(set(r["profiles"]) == {"exact", "gl"} for r in records)
    assert json.loads((out / "run.json").read_text())["profiles"] == ["exact", "gl"]
    from conformance.harness.runner import format_table
    table = format_table(summary)
    assert "numba/numba: 2/2 features conform (100%); per profile exact 2/2, gl 2/2" in table
    assert "exact fail · gl pass" in table


def test_reports_show_both_verdicts(departures):
    _, out = departures
    index = (out / "index.html").read_text()
    assert 'data-profiles="exact=fail,gl=pass"' in index and 'data-profiles="exact=fail,gl=fail"' in index
    page = (out / feature_page_name("raster.coverage", "planted-bottom-right", "numba")).read_text()
    assert 'id="profiles"' in page and 'data-profile="gl"' in page and 'data-profile="exact"' in page
    suites = ET.parse(out / "junit.xml").getroot()
    case = next(c for c in suites.iter("testcase")       # one testcase per case, each with both verdicts
                if c.get("name") == "shared_diagonal_through_pixel_centres"
                and c.get("classname").endswith("raster.coverage") and "bottom" in c.get("classname"))
    props = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert props == {"profile.exact": "fail", "profile.gl": "pass"}
    assert "[exact fail · gl pass]" in case.find("failure").get("message")


def test_first_profile_is_the_primary_verdict(tmp_path):
    out = tmp_path / "run"
    assert run_cli("run", "--backend", NUMBA + "BottomRightFill", "--features", "raster.coverage",
                   "--examples", 0, "--profile", "gl,exact", "--out", out, "--quiet") == 0
    row = load_summary(out)["rows"][0]
    assert row["status"] == "pass" and list(row["profiles"]) == ["gl", "exact"]
    assert row["profiles"]["exact"]["status"] == "fail"


def test_replay_judges_under_every_profile(departures, capsys):
    _, out = departures
    row = next(r for r in load_summary(out)["rows"]
               if r["feature"] == "raster.coverage" and r["backend"] == "planted-bottom-right")
    capsys.readouterr()
    assert run_cli("replay", out / row["minimal_scene"], "--profile", "exact,gl") == 1
    printed = capsys.readouterr().out
    assert ": fail" in printed and "profile gl: pass" in printed
    assert run_cli("replay", out / row["minimal_scene"], "--profile", "gl") == 0
    assert run_cli("replay", out / row["minimal_scene"], "--profile", "opengl") == 2
