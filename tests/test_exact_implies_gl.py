"""`gl` is never stricter than `exact`: a frame that passes the exact pipeline passes what OpenGL
mandates (docs/spec.md, "What OpenGL allows"), on every family's generated scenes.

The gl profile widens the reference's answer (coarser subpixel snapping, every fill convention,
either nearest colour value, the texture latitude); a frame inside the exact answer must stay
inside the widened one. A few examples per feature (seeded), numba on every family and llvmpipe
on the texture family (where the gl latitude is widest), keep it short.
"""
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conformance import features as F
from conformance import profiles
from conformance.judge import drawn_pixels
from reference import render

SIZE = 16
EXAMPLES = 1          # per feature (hypothesis draws, derandomised); the property, not a search


def _judged(backend, feature, scene):
    """{profile: status} of one frame under exact and gl, each profile as the feature judges."""
    frame = backend.render(scene)
    out = {}
    for name in ("exact", "gl"):
        profile = profiles.for_feature(profiles.get(name), feature.id)
        expectation = render(scene, profile.precision(backend.precision()), ties=profile.ties)
        if name == "exact" and drawn_pixels(expectation, scene.target) < feature.min_drawn_pixels:
            return None                                   # the harness would not judge it either
        verdict = profiles.judge_as(profile, expectation, frame, feature.policy_for(name), scene.meta, feature.id)
        out[name] = verdict
    return out


def _check(backend, feature, data):
    scene = data.draw(feature.strategy(SIZE), label=feature.id)
    judged = _judged(backend, feature, scene)
    if judged is None or judged["exact"].status != "pass":
        return
    assert judged["gl"].status == "pass", (feature.id, judged["gl"].reason)


def _features(families, backend):
    caps = backend.capabilities()
    return [f for f in F.all_features() if f.family in families and f.id in caps]


@pytest.fixture(scope="module")
def numba():
    from backends.numba_backend.backend import NumbaBackend
    return NumbaBackend()


@pytest.mark.parametrize("family", F.FAMILIES)
def test_a_frame_passing_exact_passes_gl_on_numba(numba, family):
    for feature in _features((family,), numba):
        @settings(max_examples=EXAMPLES, derandomize=True, deadline=None, database=None,
                  suppress_health_check=list(HealthCheck))
        @given(st.data())
        def prop(data):
            _check(numba, feature, data)
        prop()


def test_a_frame_passing_exact_passes_gl_on_llvmpipe():
    from backends.base import BackendUnavailable
    from backends.moderngl_backend import ModernglBackend
    try:
        gl = ModernglBackend(driver="llvmpipe")
    except BackendUnavailable as exc:
        pytest.skip(str(exc))
    try:
        for feature in _features(("texture",), gl):
            @settings(max_examples=EXAMPLES, derandomize=True, deadline=None, database=None,
                      suppress_health_check=list(HealthCheck))
            @given(st.data())
            def prop(data):
                _check(gl, feature, data)
            prop()
    finally:
        gl.close()


def test_the_property_can_fail(numba, monkeypatch):
    """A gl profile stricter than exact (its policy demands an SSIM of 1, a frame identical to
    the ideal) is caught on a frame that passes exact."""
    from dataclasses import replace
    stricter = replace(profiles.GL, derive=lambda p: replace(p, ssim_min=1.0))
    monkeypatch.setitem(profiles.PROFILES, "gl", stricter)
    feature = F.get("texture.bilinear")

    @settings(max_examples=3, derandomize=True, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.data())
    def prop(data):
        _check(numba, feature, data)
    with pytest.raises(AssertionError):
        prop()
