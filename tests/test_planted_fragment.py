"""Detection power for the fragment family: each planted bug (backends/numba_backend/planted.py)
is caught (fail) by the feature it breaks, the features it does not touch still pass, and where
a generated example caught it, the shrunk scene is small in every pass: at most six triangles
(a planar shadow's two-triangle receiver and a caster of up to four; a blend's one-band backdrop
and a layer).

The stencil read-out pass (a fixed pass of full-window quads that shows the stencil buffer,
features/fragment/stencil.py) is instrumentation and not counted. Runs at 32×32 to keep the
family's multipass scenes quick.
"""
import json

import pytest

from conformance.contract.scene import load_scene

from tests.conftest import load_summary, run_cli

NUMBA = "backends.numba_backend.planted:"
MAX_TRIANGLES_PER_PASS = 6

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


@pytest.mark.parametrize("planted", list(CASES))
def test_planted_fragment_bug_is_caught_by_its_feature(planted, tmp_path):
    catching, unrelated = CASES[planted]
    out = tmp_path / "run"
    code = run_cli("run", "--backend", NUMBA + planted, "--features", ",".join(catching + unrelated),
                   "--examples", 25, "--seed", 1, "--size", 32, "--out", out, "--quiet")
    assert code == 1
    rows = {r["feature"]: r for r in load_summary(out)["rows"]}
    for feature in catching:
        assert rows[feature]["status"] == "fail", (feature, rows[feature]["reason"])
    for other in unrelated:
        assert rows[other]["status"] in ("pass", "warn"), (other, rows[other]["reason"])
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    for r in records:
        if r["phase"] == "minimal" and r["status"] == "fail":
            scene = load_scene(out / r["artefacts"]["scene"])
            counts = [sum(d.mesh.triangle_count for d in p.draws) for p in scene.passes if not _is_readout(p)]
            assert max(counts) <= MAX_TRIANGLES_PER_PASS, (r["feature"], counts)


def test_planted_gl_fog_inverted_is_caught_on_llvmpipe(tmp_path):
    """The same bug in the generated GLSL, on a real driver (backends/moderngl_backend/planted.py)."""
    from backends.base import BackendUnavailable
    from backends.moderngl_backend import ModernglBackend
    try:
        ModernglBackend(driver="llvmpipe").close()
    except BackendUnavailable as exc:
        pytest.skip(str(exc))
    out = tmp_path / "run"
    assert run_cli("run", "--backend", "backends.moderngl_backend.planted:FogInvertedGL", "--driver", "llvmpipe",
                   "--features", "fog.linear,blend.alpha", "--examples", 5, "--seed", 1, "--size", 32,
                   "--out", out, "--quiet") == 1
    rows = {r["feature"]: r for r in load_summary(out)["rows"]}
    assert rows["fog.linear"]["status"] == "fail" and rows["blend.alpha"]["status"] in ("pass", "warn")
