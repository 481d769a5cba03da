"""Detection power: each planted bug is caught (fail, not warn) by the features it breaks, in a
default run (25 examples, 64×64), with a minimal scene of at most four triangles, and the features
it does not touch still pass.

A conformance suite that passes everything proves nothing; these backends differ from the
numba backend (backends/numba_backend/planted.py) or from the moderngl backend on llvmpipe
(backends/moderngl_backend/planted.py: one line of generated GLSL) in exactly one respect each.
"""

import pytest

from conformance.contract.scene import load_scene
from reports.html import feature_page_name

from tests.conftest import case_records, load_summary, run_cli, turned_to_fail

MAX_MINIMAL_TRIANGLES = 4
NUMBA = "backends.numba_backend.planted:"
GL = "backends.moderngl_backend.planted:"

# planted class -> (features that must catch it, features it must not disturb, whether a
# generated example must catch it and shrink: a directed case alone would not prove the
# strategies can see the bug)
CASES = {
    # a tie rule is charged to raster.coverage, never to a feature of another family that happens
    # to draw an edge through pixel centres (docs/spec.md, "Which feature a tie is charged to")
    NUMBA + "BottomRightFill": (("raster.coverage",), ("depth.test", "light.phong", "mesh.triangles",
                                                      "fog.linear", "fog.exp", "texture.bilinear"), False),
    NUMBA + "AffineInterpolation": (("raster.interpolation",), ("mesh.triangles", "projection.orthographic"), False),
    NUMBA + "TransposedMatrices": (("transform.affine", "transform.view"), ("mesh.triangles",), True),
    NUMBA + "DepthFuncOffByOne": (("depth.test",), ("mesh.strip", "shade.gouraud"), False),
    NUMBA + "NoPhongRenormalize": (("shade.phong",), ("shade.gouraud", "raster.coverage"), False),
    # the bias verdict: every pixel is within tolerance, the mean error is −0.5 step
    NUMBA + "TruncatedColor": (("mesh.triangles", "raster.interpolation"), (), False),
    NUMBA + "ModelViewNormals": (("light.phong", "shade.gouraud"), ("mesh.triangles", "depth.test"), True),
    NUMBA + "PerspectiveDepth": (("depth.test",), ("mesh.triangles", "raster.interpolation"), True),
    # a few pixels at silhouettes: lit features must fail, not forgive them as highlight peaks
    NUMBA + "CoverageEpsilon": (("raster.coverage", "light.phong", "shade.flat"), (), False),
    NUMBA + "UngatedSpecular": (("light.phong",), ("mesh.triangles", "raster.coverage"), False),
    NUMBA + "SpecularTimesMaterial": (("light.phong",), ("mesh.triangles",), False),
    GL + "TruncatedColorGL": (("mesh.triangles", "raster.interpolation"), (), False),
    GL + "ModelViewNormalsGL": (("light.phong",), ("mesh.triangles",), True),
    GL + "PerspectiveDepthGL": (("depth.test",), ("raster.interpolation",), True),
    GL + "UngatedSpecularGL": (("light.phong",), ("mesh.triangles",), False),
    GL + "SpecularTimesMaterialGL": (("light.phong",), ("mesh.triangles",), False),
    NUMBA + "BumpDvSignFlipped": (("bump.map",), ("lod.select", "shade.phong"), True),
    NUMBA + "LodThresholdReversed": (("lod.select",), ("bump.map", "mesh.triangles"), True),
    GL + "BumpDvSignGL": (("bump.map",), ("lod.select",), True),
    GL + "LodReversedGL": (("lod.select",), ("bump.map",), True),
    NUMBA + "CubeFacesSwapped": (("envmap.cube",), ("envmap.sphere", "envmap.bump"), True),
    NUMBA + "WorldSpaceReflection": (("envmap.sphere", "envmap.cube", "envmap.bump"), ("shade.phong",), True),
    NUMBA + "SeedExponent16": (("shader.seed_program",), ("light.phong", "envmap.sphere"), True),
    GL + "SeedExponent16GL": (("shader.seed_program",), ("shade.gouraud",), True),
    GL + "CubeFacesSwappedGL": (("envmap.cube",), ("envmap.sphere",), True),
}


def _egl_missing() -> str:
    from backends.base import BackendUnavailable
    from backends.moderngl_backend import ModernglBackend
    try:
        ModernglBackend(driver="llvmpipe").close()
    except BackendUnavailable as exc:
        return str(exc)
    return ""


# plants that every pixel forgives: only the cell's bias verdict sees them, no case turns to fail
BIAS_ONLY = {NUMBA + "TruncatedColor", GL + "TruncatedColorGL"}

# The moderngl half runs from tests/test_planted_gl.py: a file of its own, so `pytest -n 2 --dist
# loadfile` gives the two halves (the suite's longest file together) to both workers.
NUMBA_CASES = [p for p in CASES if p.startswith(NUMBA)]
GL_CASES = [p for p in CASES if p.startswith(GL)]


@pytest.mark.parametrize("planted", NUMBA_CASES, ids=lambda p: p.split(":")[1])
def test_planted_bug_is_caught_by_its_features_only(planted, tmp_path):
    check_planted(planted, tmp_path)


def check_planted(planted, tmp_path):
    """Run one planted backend beside its unplanted renderer on the same cases, so that what fails
    is what the plant broke: it must turn cases the unplanted renderer passes to fail."""
    from backends import registry
    catching, unrelated, generated = CASES[planted]
    driver, unplanted = [], "numba"
    if planted.startswith(GL):
        if why := _egl_missing():
            pytest.skip(why)
        driver, unplanted = ["--driver", "llvmpipe"], "moderngl"
    name = registry.resolve(planted).name
    out = tmp_path / "run"
    code = run_cli("run", "--backend", f"{unplanted},{planted}", *driver, "--features", ",".join(catching + unrelated),
                   "--examples", 25, "--seed", 1, "--out", out, "--quiet")
    assert code == 1
    summary = load_summary(out)
    rows = {r["feature"]: r for r in summary["rows"] if r["backend"] == name}
    for feature in catching:
        row = rows[feature]
        assert row["status"] == "fail", (feature, row["status"], row["reason"])
        minimal = load_scene(out / row["minimal_scene"])
        assert minimal.triangle_count() == row["minimal_triangles"] <= MAX_MINIMAL_TRIANGLES, feature
        assert row["replay"].startswith("conformance replay ")
        if planted not in BIAS_ONLY:
            assert turned_to_fail(out, feature, name, unplanted), (feature, "no case the unplanted renderer passes")
    for other in unrelated:
        assert rows[other]["status"] in ("pass", "warn"), (other, rows[other]["reason"])
    if generated:
        records = [r for r in case_records(out) if r["backend"] == name]
        shrunk = [r for r in records if r["phase"] == "minimal" and r["feature"] == catching[0]]
        assert shrunk and shrunk[0]["status"] == "fail"
        assert shrunk[0]["triangles"] <= MAX_MINIMAL_TRIANGLES, shrunk[0]["triangles"]


def test_truncation_passes_every_pixel_and_fails_only_the_bias_verdict(tmp_path):
    """The class no per-pixel tolerance can see: the rows fail on the cell's mean signed error,
    −0.5 step in each colour channel, far beyond a bound a correct renderer stays within."""
    out = tmp_path / "run"
    assert run_cli("run", "--backend", f"numba,{NUMBA}TruncatedColor", "--features", "mesh.triangles",
                   "--examples", 25, "--seed", 1, "--out", out, "--quiet") == 1
    rows = {r["backend"]: r for r in load_summary(out)["rows"]}
    planted, honest = rows["planted-truncated-color"], rows["numba"]
    assert planted["counts"] == {"pass": planted["examples"]}
    assert planted["bias"]["status"] == "fail" and planted["bias"]["failing"] == ["R", "G", "B"]
    for c in range(3):
        assert planted["bias"]["mean"][c] == pytest.approx(-0.5, abs=0.05)
        assert abs(planted["bias"]["mean"][c]) > planted["bias"]["bound"][c]
        assert abs(planted["bias"]["mean"][c]) > 2 * honest["bias"]["bound"][c]   # the bound a correct renderer keeps
        assert honest["bias"]["mean"][c] == pytest.approx(0.0, abs=1e-3)
    assert planted["reason"].startswith("bias: mean signed error")
    assert honest["status"] == "pass" and honest["bias"]["status"] == "pass"
    # the feature page shows the verdict and the smallest scene that shows it
    page = (out / feature_page_name("mesh.triangles", "planted-truncated-color", "numba")).read_text()
    assert 'id="bias"' in page and "Smallest scene that shows the bias" in page
    assert f'id="minimal-triangles">{planted["minimal_triangles"]} triangle' in page
    # and `conformance report` recomputes it from results.jsonl alone
    (out / "summary.json").unlink()
    assert run_cli("report", out) == 1
    again = {r["backend"]: r for r in load_summary(out)["rows"]}["planted-truncated-color"]
    assert again["bias"] == planted["bias"] and again["minimal_scene"] == planted["minimal_scene"]
