"""Detection power at the limits: planted bugs that only a scene reaching a limit can
see (backends/*/planted_limits.py; the GLSL variants in backends/moderngl_backend/planted.py). Each runs beside its unplanted renderer on the same cases at
`--examples 25 --seed 1`; it must turn cases the unplanted renderer passes to fail, leave an
unrelated feature passing, and a generated example must catch it and shrink to at most four
triangles in every pass (the stencil read-out pass is instrumentation and not counted).
"""
import pytest

from tests.conftest import PASSING, _passes_on, case_records, load_summary, run_cli, turned_to_fail
from tests.test_planted_fragment import _minimal_counts, _planted_name

MAX_TRIANGLES_PER_PASS = 4
NUMBA = "backends.numba_backend.planted_limits:"
GL = "backends.moderngl_backend.planted_limits:"

# planted -> (features that must catch it, whose generated examples must too, unrelated features)
CASES = {
    NUMBA + "AccumReturnAsOne": (("accum.motion_blur", "accum.depth_of_field"), ("blend.alpha",)),
    NUMBA + "StencilWriteMaskIgnored": (("stencil.ops",), ("blend.alpha",)),
    GL + "AccumReturnAsOneGL": (("accum.motion_blur",), ("blend.alpha",)),
    GL + "StencilWriteMaskIgnoredGL": (("stencil.ops",), ("blend.alpha",)),
}


def _require_llvmpipe():
    """Skip, saying why, where moderngl cannot start llvmpipe: a failure in CI, where
    CONFORMANCE_REQUIRE_GL=1 (tests/conftest.py) turns a GL skip into one."""
    from backends.base import BackendUnavailable
    from backends.moderngl_backend import ModernglBackend
    try:
        ModernglBackend(driver="llvmpipe").close()
    except BackendUnavailable as exc:
        pytest.skip(str(exc))


@pytest.mark.parametrize("planted", list(CASES), ids=lambda p: p.split(":")[1])
def test_limit_plant_is_caught_with_a_small_shrunk_scene(planted, tmp_path):
    catching, unrelated = CASES[planted]
    driver, unplanted = [], "numba"
    if planted.startswith(GL):
        _require_llvmpipe()
        driver, unplanted = ["--driver", "llvmpipe"], "moderngl"
    out = tmp_path / "run"
    assert run_cli("run", "--backend", f"{unplanted},{planted}", *driver, "--features", ",".join(catching + unrelated),
                   "--examples", 25, "--seed", 1, "--size", 32, "--out", out, "--quiet") == 1
    name = _planted_name(planted)
    rows = {(r["feature"], r["backend"]): r for r in load_summary(out)["rows"]}
    for feature in catching:
        assert rows[(feature, name)]["status"] == "fail", (feature, rows[(feature, name)]["reason"])
        assert rows[(feature, unplanted)]["status"] in PASSING, (feature, rows[(feature, unplanted)]["reason"])
        assert turned_to_fail(out, feature, name, unplanted), feature
        counts = _minimal_counts(out, feature, name)
        assert counts, f"{feature}: no generated example caught {planted}"
        assert all(max(c) <= MAX_TRIANGLES_PER_PASS for c in counts), (feature, counts)
    for other in unrelated:
        assert rows[(other, name)]["status"] in PASSING, (other, rows[(other, name)]["reason"])


# --- the kernels' limit plants: one run of every plant beside the unplanted renderer ---------------
# Each plant acts only at one limit, so each must be caught by the feature whose scenes reach it (by
# the directed cases named, which reach that limit, and by a generated example that shrinks to at
# most four triangles a pass) and leave the other plants' features passing: one run per renderer
# holds all of them (every plant is a column, every feature a row), so the unplanted renderer's
# cases and the reference's answers are computed once.
# planted -> (the feature that must catch it, directed cases of that feature that reach its limit)
AT_LIMITS = {
    NUMBA + "BumpDiffuseUnclamped": ("bump.map", {"plane_lit_from_behind", "plane_grazing_light"}),
    NUMBA + "TexcoordRange8": ("texture.wrap", {"far_repeat", "far_mirror"}),
    NUMBA + "BlendOverflowWraps": ("blend.alpha", {"add_then_subtract_rgba8", "equation_add"}),
    NUMBA + "LodThresholdInclusive": ("lod.select", {"distance_at_threshold_takes_finer_level"}),
    "backends.moderngl_backend.planted:BumpDiffuseUnclampedGL": ("bump.map", {"plane_lit_from_behind",
                                                                              "plane_grazing_light"}),
    "backends.moderngl_backend.planted:TexcoordRange8GL": ("texture.wrap", {"far_repeat", "far_mirror"}),
}


def _limits_run(tmp_path_factory, gl: bool):
    plants = [p for p in AT_LIMITS if p.startswith("backends.moderngl_backend") == gl]
    features = sorted({AT_LIMITS[p][0] for p in plants})
    driver, unplanted = (["--driver", "llvmpipe"], "moderngl") if gl else ([], "numba")
    if gl:
        _require_llvmpipe()
    out = tmp_path_factory.mktemp("limits-gl" if gl else "limits") / "run"
    assert run_cli("run", "--backend", ",".join([unplanted] + plants), *driver, "--features", ",".join(features),
                   "--examples", 25, "--seed", 1, "--size", 16, "--out", out, "--quiet") == 1
    return out, unplanted, plants, {(r["feature"], r["backend"]): r for r in load_summary(out)["rows"]}


@pytest.fixture(scope="module")
def numba_limits(tmp_path_factory):
    return _limits_run(tmp_path_factory, gl=False)


@pytest.fixture(scope="module")
def gl_limits(tmp_path_factory):
    return _limits_run(tmp_path_factory, gl=True)


def _cell(out, feature, backend) -> list:
    return [r for r in case_records(out) if r["feature"] == feature and r["backend"] == backend]


def _check_at_limit(run, planted):
    """The plant fails its feature, which the unplanted renderer passes; the directed cases that
    reach its limit are ones it turned to fail; the search's shrunk scene is small and one the
    unplanted renderer passes (replayed on it); the other plants' features still pass."""
    out, unplanted, plants, rows = run
    feature, reaching = AT_LIMITS[planted]
    name = _planted_name(planted)
    assert rows[(feature, name)]["status"] == "fail", rows[(feature, name)]["reason"]
    assert rows[(feature, unplanted)]["status"] in PASSING, rows[(feature, unplanted)]["reason"]
    plain = {r["case"]: r["status"] for r in _cell(out, feature, unplanted) if r["phase"] == "directed"}
    turned = {r["case"] for r in _cell(out, feature, name)
              if r["phase"] == "directed" and r["status"] == "fail" and plain.get(r["case"]) in PASSING}
    assert reaching <= turned, (planted, sorted(turned))
    counts = _minimal_counts(out, feature, name)
    assert counts, f"{feature}: no generated example caught {planted}"
    assert all(max(c) <= MAX_TRIANGLES_PER_PASS for c in counts), (feature, counts)
    for shrunk in (r for r in _cell(out, feature, name) if r["phase"] == "minimal"):
        assert _passes_on(out, shrunk, unplanted), (planted, shrunk["artefacts"]["scene"])
    for other in {AT_LIMITS[p][0] for p in plants} - {feature}:
        assert rows[(other, name)]["status"] in PASSING, (other, rows[(other, name)]["reason"])


@pytest.mark.parametrize("planted", [p for p in AT_LIMITS if p.startswith(NUMBA)], ids=lambda p: p.split(":")[1])
def test_each_limit_is_reached_by_its_feature(numba_limits, planted):
    _check_at_limit(numba_limits, planted)


@pytest.mark.parametrize("planted", [p for p in AT_LIMITS if not p.startswith(NUMBA)], ids=lambda p: p.split(":")[1])
def test_each_limit_is_reached_on_gl(gl_limits, planted):
    _check_at_limit(gl_limits, planted)
