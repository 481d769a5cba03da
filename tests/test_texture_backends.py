"""Both backends against the reference on the texture family's directed cases, and detection
power: each planted texture bug fails the feature it breaks while the correct backend passes,
and a one-step colour bias in texturing is caught by the bias verdict.

Directed cases only (fast, fixed); the CLI runs with generated examples are in the report
(docs/backends.md, "Texturing"). Expectations are computed once per scene and precision.
"""
import functools

import pytest

from conformance import features as F
from conformance.judge import bias_sums, bias_verdict, judge
from reference import render

SIZE = 24

# feature -> directed cases used here (a few per feature keep the test short)
CASES = {
    "texture.nearest": ("quarter_texel_shift", "checker_floor", "tilted_quad_gradient"),
    "texture.bilinear": ("quarter_texel_shift", "checker_floor", "tilted_quad_gradient"),
    "texture.wrap": ("repeat_repeat_linear", "clamp_mirror_nearest", "mirror_clamp_linear", "floor_repeat"),
    "texture.mipmap": ("checker_floor_linear_mip_linear", "level_colours_floor_mip_linear",
                       "level_colours_floor_mip_nearest", "partial_given_chain"),
    "texture.anisotropic": ("checker_floor_x4", "stripes_along_x8", "level_colours_x4"),
    "texture.ripmap": ("checker_floor_mip_linear", "gradient_non_square"),
    "texture.sat": ("checker_floor_repeat", "checker_floor_clamp", "checker_floor_mirror", "squeezed_quad"),
    "texture.volume": ("oblique_slice_linear", "solid_cube_nearest"),
    "texture.procedural": ("checker_facing", "rings_facing", "wood_rings_solid_cube", "sine_eye_space"),
    "texture.combine": ("base_times_detail", "light_map", "decal_over_vertex_colours", "modulate_gouraud_lit"),
}


@functools.lru_cache(maxsize=None)
def _scene(fid, case):
    return dict(F.get(fid).directed(SIZE))[case]


_EXPECTED = {}


def _expected(fid, case, precision):
    key = (fid, case, tuple(sorted(precision.to_dict().items())))
    if key not in _EXPECTED:
        _EXPECTED[key] = render(_scene(fid, case), precision)
    return _EXPECTED[key]


def _verdicts(backend, fid):
    out = []
    for case in CASES[fid]:
        exp = _expected(fid, case, backend.precision())
        out.append((case, exp, judge(exp, backend.render(_scene(fid, case)), F.get(fid).policy)))
    return out


@pytest.fixture(scope="module")
def numba():
    from backends.numba_backend.backend import NumbaBackend
    return NumbaBackend()


@pytest.mark.parametrize("fid", list(CASES))
def test_numba_matches_the_reference(numba, fid):
    for case, _, verdict in _verdicts(numba, fid):
        assert verdict.status == "pass", (case, verdict.reason)


# planted class -> the feature that must catch it, the feature it must leave alone
PLANTED = {
    "AffineTextureCoords": ("texture.bilinear", "texture.combine"),      # combine: facing quads
    "MipLevelOffByOne": ("texture.mipmap", "texture.bilinear"),
    "NearestBetweenLevels": ("texture.mipmap", "texture.nearest"),
    "ClampForRepeat": ("texture.wrap", "texture.procedural"),
    "AnisotropyIgnored": ("texture.anisotropic", "texture.mipmap"),
}


@pytest.mark.parametrize("name", list(PLANTED))
def test_planted_numba_texture_bug_is_caught_by_its_feature(name):
    from backends.numba_backend import planted
    backend = getattr(planted, name)(warm_up=False)
    catching, other = PLANTED[name]
    statuses = [v.status for _, _, v in _verdicts(backend, catching)]
    assert "fail" in statuses, (name, catching, statuses)
    assert all(v.status == "pass" for _, _, v in _verdicts(backend, other)), (name, other)


def _cell_bias(backend, fids):
    pixels, sums, ranges = [0] * 4, [0.0] * 4, [0.0] * 4
    for fid in fids:
        for _, exp, verdict in _verdicts(backend, fid):
            m = verdict.metrics
            if "bias_pixels" not in m:
                continue
            for c in range(4):
                pixels[c] += m["bias_pixels"][c]
                sums[c] += m["bias_sum"][c]
                ranges[c] += m["bias_range_sq"][c]
    return bias_verdict(pixels, sums, ranges)


def test_one_step_texture_bias_is_caught_by_the_bias_verdict(numba):
    from backends.numba_backend.planted import TextureColorBias
    fids = ("texture.bilinear", "texture.combine", "texture.mipmap")
    assert _cell_bias(numba, fids)["status"] == "pass"
    biased = TextureColorBias(warm_up=False)
    verdict = _cell_bias(biased, fids)
    assert verdict["status"] == "fail", verdict["reason"]
    # every pixel of it is within the per-pixel tolerance somewhere: the bias verdict is what sees it
    assert any(v.status != "fail" for fid in fids for _, _, v in _verdicts(biased, fid))


def test_bias_sums_are_recorded_for_textured_scenes(numba):
    exp = _expected("texture.bilinear", "checker_floor", numba.precision())
    frame = numba.render(_scene("texture.bilinear", "checker_floor"))
    import numpy as np
    sums = bias_sums(exp, frame.color, np.ones(exp.color.shape[:2], bool))
    assert sum(sums["bias_pixels"]) > 0


def test_flip_is_reported_beside_ssim_for_texture_features(numba):
    """FLIP is a metric of the texture policy (0 for a matching frame, more for a planted
    level error); the verdict stays the pixel check."""
    from backends.numba_backend.planted import MipLevelOffByOne
    exp = _expected("texture.mipmap", "checker_floor_linear_mip_linear", numba.precision())
    policy = F.get("texture.mipmap").policy
    good = judge(exp, numba.render(_scene("texture.mipmap", "checker_floor_linear_mip_linear")), policy)
    bad = judge(exp, MipLevelOffByOne(warm_up=False).render(_scene("texture.mipmap", "checker_floor_linear_mip_linear")),
                policy)
    assert "flip" in good.metrics and "ssim" in good.metrics
    assert good.metrics["flip"] < 0.02 < bad.metrics["flip"]
    assert "flip" not in judge(exp, numba.render(_scene("texture.mipmap", "checker_floor_linear_mip_linear"))).metrics


# ---------------------------------------------------------------- moderngl (llvmpipe)

def _gl(cls_name=None):
    from backends.base import BackendUnavailable
    try:
        if cls_name is None:
            from backends.moderngl_backend import ModernglBackend
            return ModernglBackend(driver="llvmpipe")
        from backends.moderngl_backend import planted
        return getattr(planted, cls_name)(driver="llvmpipe")
    except BackendUnavailable as exc:
        pytest.skip(str(exc))


# llvmpipe departs from the lecture's anisotropic method (its own footprint approximation), so
# texture.anisotropic is not asserted here; docs/backends.md records what it does.
GL_CASES = ("texture.nearest", "texture.bilinear", "texture.wrap", "texture.mipmap", "texture.sat",
            "texture.ripmap", "texture.volume", "texture.procedural", "texture.combine")

GL_PLANTED = {
    "AffineUvGL": "texture.bilinear",
    "LodPlusOneGL": "texture.mipmap",
    "NearestMipGL": "texture.mipmap",
    "ClampForRepeatGL": "texture.wrap",
    "NoAnisotropyGL": "texture.anisotropic",
}


@pytest.fixture
def gl():
    """One EGL context at a time: a process may hold only one current context of one driver."""
    backend = _gl()
    yield backend
    backend.close()


# Measured departures of llvmpipe from the exact profile (docs/backends.md, "Texturing"): its
# LOD is OpenGL 4.5 §8.14's approximation, not the exact Jacobian length, which the flat-colour
# levels show as a level boundary moved by a pixel or more where the blend is steep.
GL_DEPARTS = {"texture.mipmap": ("level_colours_floor_mip_linear", "partial_given_chain")}


@pytest.mark.parametrize("fid", GL_CASES)
def test_moderngl_llvmpipe_on_texture_features(gl, fid):
    for case, _, verdict in _verdicts(gl, fid):
        if case in GL_DEPARTS.get(fid, ()):
            assert verdict.status == "fail", (case, "the recorded llvmpipe departure is gone: update docs")
        else:
            assert verdict.status in ("pass", "warn"), (case, verdict.reason)


def _gl_case_results(name, fid):
    """{case: verdict} of the planted (or, name None, the unmodified) backend on llvmpipe."""
    backend = _gl(name)
    try:
        return {case: verdict for case, _, verdict in _verdicts(backend, fid)}
    finally:
        backend.close()


# Plants whose cases the unmodified llvmpipe already fails under `exact` (texture.anisotropic: its
# own footprint method), so no case status can change: judged by a metric of one case instead.
# Ignoring anisotropy filters isotropically at the longer axis's LOD, a coarser level: on
# level_colours_x4, whose levels are flat colours, that is a different colour, and the mean error
# against the exact reference grows (measured 0.066 → 0.183). On the checker and stripe cases it
# does not (the isotropic blur lies nearer the lecture's average than llvmpipe's own method: 0.033
# → 0.015), so no claim is made there. (Under `gl` the plant is no violation: the extension only
# says an implementation "should" account for anisotropy, docs/spec.md.)
GL_PLANTED_BY_METRIC = {"NoAnisotropyGL": ("level_colours_x4", "mean_abs", 2.0)}


@pytest.mark.parametrize("name", list(GL_PLANTED))
def test_planted_gl_texture_bug_is_caught(name):
    """Judged against the unmodified driver's case results: the plant turns at least one case
    that llvmpipe itself passes into a fail (or, where llvmpipe fails every case, multiplies a
    case's metric, GL_PLANTED_BY_METRIC)."""
    fid = GL_PLANTED[name]
    unplanted, planted = _gl_case_results(None, fid), _gl_case_results(name, fid)
    if name in GL_PLANTED_BY_METRIC:
        case, metric, factor = GL_PLANTED_BY_METRIC[name]
        before, after = unplanted[case].metrics[metric], planted[case].metrics[metric]
        assert after > factor * before, (name, case, metric, before, after)
        return
    turned = [c for c in planted if unplanted[c].status in ("pass", "warn") and planted[c].status == "fail"]
    assert turned, (name, {c: (unplanted[c].status, planted[c].status) for c in planted})
