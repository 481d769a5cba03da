"""The coverage report (conformance/results/coverage.py): what each feature's strategy drew, in
summary.json and on the feature page; each parameter the feature's § section names takes more
than one value in a default-sized search, the clamp- and limit-reaching ones included."""
import pytest

from reports.html import feature_page_name
from tests.conftest import load_summary, run_cli

STATE = "passes.draws.state."

# feature -> {parameter path: (values it must reach, or None for 'more than one value')}
NAMED = {
    "stencil.ops": {STATE + "stencil.ref": {0, 255}, STATE + "stencil.write_mask": {0, 255},
                    STATE + "stencil.read_mask": {0, 255}, "target.clear_stencil": {0, 255},
                    STATE + "stencil.func": None, STATE + "stencil.dppass": {"incr", "decr", "incr_wrap", "decr_wrap"}},
    "fog.linear": {STATE + "fog.start": None, STATE + "fog.end": None},
    "fog.exp": {STATE + "fog.density": {0.0}, STATE + "fog.mode": {"exp", "exp2"}},
    "accum.motion_blur": {"passes.accum.value": {1.0}, "target.color_format": {"rgba8", "rgba32f"}},
    "accum.depth_of_field": {"passes.accum.value": {1.0}, "target.color_format": {"rgba8", "rgba32f"}},
}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("coverage") / "run"
    assert run_cli("run", "--backend", "numba", "--features", ",".join(NAMED), "--examples", 25, "--seed", 1,
                   "--size", 16, "--no-shrink", "--out", out, "--quiet") == 0
    return out, {r["feature"]: r for r in load_summary(out)["rows"]}


@pytest.mark.parametrize("feature", list(NAMED))
def test_each_named_parameter_takes_more_than_one_value(run, feature):
    coverage = run[1][feature]["coverage"]
    for path, must in NAMED[feature].items():
        assert coverage[path]["distinct"] > 1, (path, coverage[path])
        assert must is None or must <= set(coverage[path]["values"]), (path, must, coverage[path]["values"])


def test_limits_are_reached(run):
    rows = run[1]
    # a return gain above 1 (the weights are at most 1/2): RGBA8 clamps what the return writes
    for fid in ("accum.motion_blur", "accum.depth_of_field"):
        assert rows[fid]["coverage"]["passes.accum.value"]["max"] > 1.0
    # linear fog with the start beyond some end (the ramp reversed)
    fog = rows["fog.linear"]["coverage"]
    assert fog[STATE + "fog.start"]["max"] > fog[STATE + "fog.end"]["min"]


def test_the_feature_page_shows_the_coverage(run):
    out, rows = run
    page = (out / feature_page_name("stencil.ops", "numba", "numba")).read_text()
    assert 'id="coverage"' in page
    for path in NAMED["stencil.ops"]:
        assert f'data-param="{path}"' in page
