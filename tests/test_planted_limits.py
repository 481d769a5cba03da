"""Detection power at the limits: planted bugs that only a scene reaching a limit can
see (backends/*/planted_limits.py). Each runs beside its unplanted renderer on the same cases at
`--examples 25 --seed 1`; it must turn cases the unplanted renderer passes to fail, leave an
unrelated feature passing, and a generated example must catch it and shrink to at most four
triangles in every pass (the stencil read-out pass is instrumentation and not counted).
"""
import pytest

from tests.conftest import PASSING, load_summary, run_cli, turned_to_fail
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


@pytest.mark.parametrize("planted", list(CASES), ids=lambda p: p.split(":")[1])
def test_limit_plant_is_caught_with_a_small_shrunk_scene(planted, tmp_path):
    catching, unrelated = CASES[planted]
    driver, unplanted = [], "numba"
    if planted.startswith(GL):
        from backends.base import BackendUnavailable
        from backends.moderngl_backend import ModernglBackend
        try:
            ModernglBackend(driver="llvmpipe").close()
        except BackendUnavailable as exc:
            pytest.skip(str(exc))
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
