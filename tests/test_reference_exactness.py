"""Exactness kept (issue 20): the reference's Expectation of the committed sample of directed
cases (tests/exactness_sample.py: every texture case, the advanced family's textured scenes, a
few core and fragment ones) is what the committed file says — the arrays of the cases kept in
full to 1e-12, every field's sums for the others. A change must be shown to correct the old
answer and the file regenerated with it (`python -m tests.exactness_sample`)."""
import numpy as np
import pytest

from reference import render
from tests import exactness_sample as S

DATA = np.load(S.PATH) if S.PATH.exists() else None
CASES = dict(S.cases())


def _names():
    return [] if DATA is None else [str(n) for n in DATA["names"]]


def test_the_sample_is_committed_and_covers_the_texture_family():
    assert DATA is not None, f"{S.PATH} is missing: run python -m tests.exactness_sample"
    names = _names()
    assert set(names) == set(CASES), "the sample's cases and exactness_sample.cases() differ: regenerate"
    assert sum(n.startswith("texture.") for n in names) >= 60
    assert set(S.FULL) <= set(names)


@pytest.mark.parametrize("case", _names())
def test_expectation_unchanged(case):
    exp = render(CASES[case], S.PRECISION)
    i = _names().index(case)
    got, want = S.summary(exp), DATA["sums"][i]
    for field, g, w in zip(S.FIELDS, got, want):
        assert np.isnan(g).all() == np.isnan(w).all(), f"{case}: {field} present/absent changed"
        if not np.isnan(w).all():
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12, err_msg=f"{case}: {field} (sums)")
    if S.is_full(case):
        for key, value in S.arrays(case, exp).items():
            np.testing.assert_allclose(value, DATA[key], rtol=0, atol=1e-12, err_msg=key)
