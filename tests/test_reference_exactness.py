"""Exactness kept (issue 20): the reference's Expectation of the committed sample of directed
cases (tests/exactness_sample.py: every texture case, the advanced family's textured scenes, a
few core and fragment ones) is what the committed file says — the arrays of the cases kept in
full to 1e-12, every field's sums for the others. A change must be shown to correct the old
answer and the file regenerated with it (`python -m tests.exactness_sample`). A plain run checks
a subset; CONFORMANCE_EXACTNESS=all checks every case (run it when the reference changes)."""
import os

import numpy as np
import pytest

from reference import render
from tests import exactness_sample as S

DATA = np.load(S.PATH) if S.PATH.exists() else None
CASES = dict(S.cases())


def _names():
    return [] if DATA is None else [str(n) for n in DATA["names"]]


def _checked():
    """The cases this run renders: all with CONFORMANCE_EXACTNESS=all (each new sampler state
    compiles a kernel, minutes in all), else the FULL list and the first case of each feature."""
    names = _names()
    if os.environ.get("CONFORMANCE_EXACTNESS") == "all":
        return names
    firsts = {n.split("/")[0]: n for n in reversed(names)}
    return [n for n in names if n in S.FULL or n in firsts.values()]


def test_the_sample_is_committed_and_covers_the_texture_family():
    assert DATA is not None, f"{S.PATH} is missing: run python -m tests.exactness_sample"
    names = _names()
    assert set(names) == set(CASES), "the sample's cases and exactness_sample.cases() differ: regenerate"
    assert sum(n.startswith("texture.") for n in names) >= 60
    assert set(S.FULL) <= set(names)


@pytest.mark.parametrize("case", _checked())
def test_expectation_unchanged(case):
    exp = render(CASES[case], S.PRECISION)
    i = _names().index(case)
    got, want = S.summary(exp), DATA["sums"][i]
    for field, g, w in zip(S.FIELDS, got, want):
        assert np.isnan(g).all() == np.isnan(w).all(), f"{case}: {field} present/absent changed"
        if not np.isnan(w).all() and not S.is_full(case):
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12, err_msg=f"{case}: {field} (sums)")
    if S.is_full(case):
        ties = _rounding_ties(exp)
        for key, value in S.arrays(case, exp).items():
            want = DATA[key]
            field = key.split("|")[1]
            if ties is not None and field in TIE_FIELDS:
                value, want = _outside(ties, field, value), _outside(ties, field, want)
            np.testing.assert_allclose(value, want, rtol=0, atol=1e-12, err_msg=key)


# A colour whose exact value lies within float64 noise of a rounding boundary (k + ½)/255 may
# round either way when the same formula is evaluated in another order (numpy then, XLA now):
# there the 8-bit colour, its candidates, the tolerance built from it and the ambiguity are not
# compared; everything else is.
TIE_FIELDS = ("color", "color_candidates", "color_tolerance", "ambiguous")


def _rounding_ties(exp):
    """(H, W, 4) True where the exact colour is within 1e-9 of an 8-bit rounding boundary."""
    if exp.color_exact is None or not exp.color_step:
        return None
    x = exp.color_exact * 255.0
    return np.abs(x - np.floor(x) - 0.5) < 1e-9


def _outside(ties, field, a):
    a = np.array(a, dtype=np.float64)
    if field == "ambiguous":
        a[ties.any(axis=-1)] = 0
    elif field == "color_candidates":
        a[:, ties] = 0
    else:
        a[ties] = 0
    return a
