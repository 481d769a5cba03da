"""Detection power: each planted bug is caught by the feature it breaks, with a small scene,
and the features it does not touch still pass.

A conformance suite that passes everything proves nothing; these backends differ from the
numba backend in exactly one respect each (backends/numba_backend/planted.py).
"""
import pytest

from conformance.scene import load_scene

from tests.conftest import load_summary, run_cli

PLANTED = "backends.numba_backend.planted:"
# planted class -> (the feature that must catch it, features it must not disturb)
CASES = {
    "BottomRightFill": ("raster.coverage", ("depth.test", "light.phong")),
    "AffineInterpolation": ("raster.interpolation", ("mesh.triangles", "depth.test")),
    "TransposedMatrices": ("transform.affine", ("mesh.triangles",)),
    "DepthFuncOffByOne": ("depth.test", ("mesh.strip", "shade.gouraud")),
    "NoPhongRenormalize": ("shade.phong", ("shade.gouraud", "raster.coverage")),
}
MAX_MINIMAL_TRIANGLES = 4


@pytest.mark.parametrize("planted", sorted(CASES))
def test_planted_bug_is_caught_by_its_feature_only(planted, tmp_path):
    feature, unrelated = CASES[planted]
    out = tmp_path / "run"
    code = run_cli("run", "--backend", PLANTED + planted, "--features", ",".join((feature,) + unrelated),
                   "--examples", 15, "--seed", 1, "--size", 32, "--out", out, "--quiet")
    assert code == 1
    rows = {r["feature"]: r for r in load_summary(out)["rows"]}
    assert rows[feature]["status"] == "fail", rows[feature]
    for other in unrelated:
        assert rows[other]["status"] in ("pass", "warn"), (other, rows[other])
    minimal = load_scene(out / rows[feature]["minimal_scene"])
    assert minimal.triangle_count() <= MAX_MINIMAL_TRIANGLES
    assert rows[feature]["replay"].startswith("conformance replay ")
