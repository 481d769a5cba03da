"""Detection power for the fragment family: each planted bug (backends/numba_backend/planted.py)
is run beside the unplanted numba on the same cases; it must turn cases numba passes to fail in
the feature it breaks, leave the features it does not touch passing, and a generated example
must catch it and shrink to at most four triangles in every pass.

The stencil read-out pass (a fixed pass of full-window quads that shows the stencil buffer,
features/fragment/stencil.py) is instrumentation and not counted. Runs at 32×32 to keep the
family's multipass scenes quick.
"""
import pytest

from conformance.contract.scene import load_scene

from tests.conftest import PASSING, case_records, load_summary, run_cli, turned_to_fail

NUMBA = "backends.numba_backend.planted:"
MAX_TRIANGLES_PER_PASS = 4

# planted class -> (features that must catch it, features it must not disturb)
CASES = {
    "FogInverted": (("fog.linear", "fog.exp"), ("blend.alpha",)),
    "PremultipliedAsStraight": (("blend.premultiplied",), ("fog.linear", "stencil.ops")),
    "StencilIncrWraps": (("stencil.ops",), ("blend.alpha",)),
    "StencilDepthOffIsFail": (("shadow.planar",), ("blend.sorted",)),
    "SupersampleHalfSampleOff": (("aa.supersample",), ("accum.buffer", "blend.alpha")),
}


def _is_readout(p) -> bool:
    return len(p.draws) == 9 and all(d.state.stencil.test and d.state.stencil.func == "equal" for d in p.draws[1:])


def _planted_name(spec: str) -> str:
    from backends import registry
    return registry.resolve(spec).name


def _minimal_counts(out, feature, backend) -> list:
    """Triangles per pass (read-out pass aside) of each shrunk failing scene of the cell."""
    counts = []
    for r in case_records(out):
        if r["feature"] == feature and r["backend"] == backend and r["phase"] == "minimal" and r["status"] == "fail":
            scene = load_scene(out / r["artefacts"]["scene"])
            counts.append([sum(d.mesh.triangle_count for d in p.draws) for p in scene.passes if not _is_readout(p)])
    return counts


@pytest.mark.parametrize("planted", list(CASES))
def test_planted_fragment_bug_is_caught_by_its_feature(planted, tmp_path):
    """Run beside the unplanted numba on the same cases: the plant must turn cases that numba
    passes to fail, leave the unrelated features as numba has them, and a generated example must
    catch it and shrink to a small scene."""
    catching, unrelated = CASES[planted]
    out = tmp_path / "run"
    code = run_cli("run", "--backend", "numba," + NUMBA + planted, "--features", ",".join(catching + unrelated),
                   "--examples", 25, "--seed", 1, "--size", 32, "--out", out, "--quiet")
    assert code == 1
    name = _planted_name(NUMBA + planted)
    rows = {(r["feature"], r["backend"]): r for r in load_summary(out)["rows"]}
    for feature in catching:
        assert rows[(feature, name)]["status"] == "fail", (feature, rows[(feature, name)]["reason"])
        assert turned_to_fail(out, feature, name, "numba"), feature
        counts = _minimal_counts(out, feature, name)
        assert counts, f"{feature}: no generated example caught {planted}, so nothing was shrunk"
        assert all(max(c) <= MAX_TRIANGLES_PER_PASS for c in counts), (feature, counts)
    for other in unrelated:
        assert rows[(other, "numba")]["status"] in PASSING, (other, rows[(other, "numba")]["reason"])
        assert rows[(other, name)]["status"] in PASSING, (other, rows[(other, name)]["reason"])


def test_planted_gl_fog_inverted_is_caught_on_llvmpipe(tmp_path):
    """The same bug in the generated GLSL, on a real driver (backends/moderngl_backend/planted.py),
    beside the unplanted backend on the same driver and cases."""
    from backends.base import BackendUnavailable
    from backends.moderngl_backend import ModernglBackend
    try:
        ModernglBackend(driver="llvmpipe").close()
    except BackendUnavailable as exc:
        pytest.skip(str(exc))
    out = tmp_path / "run"
    spec = "backends.moderngl_backend.planted:FogInvertedGL"
    assert run_cli("run", "--backend", "moderngl," + spec, "--driver", "llvmpipe",
                   "--features", "fog.linear,blend.alpha", "--examples", 5, "--seed", 1, "--size", 32,
                   "--out", out, "--quiet") == 1
    name = _planted_name(spec)
    rows = {(r["feature"], r["backend"]): r for r in load_summary(out)["rows"]}
    assert rows[("fog.linear", name)]["status"] == "fail"
    assert turned_to_fail(out, "fog.linear", name, "moderngl")
    assert rows[("blend.alpha", name)]["status"] in PASSING
