"""Which cases a run runs: `--cases PATTERN[,PATTERN]` over the case ids `FEATURE/CASE` of the
selected features (docs/results.md, "Cases"), and `conformance list --cases`.

A feature's runnable cases are its directed cases, by the names the catalogue gives them, and
`search` (its generated examples and their shrinking). The bias verdict (`FEATURE/bias`) is not
run by itself: it is derived from whatever cases of the cell ran, so a pattern selects it only
through them.
"""
from __future__ import annotations

import fnmatch

from conformance.results.cases import SEARCH, case_id

LIST_SIZE = 64      # case names do not depend on the target size; this one builds the scenes fast


class UnknownCase(LookupError):
    """A --cases pattern that matches no case of the selected features; the message says which."""


def feature_cases(feature, size: int = LIST_SIZE) -> list:
    """The feature's runnable case names in the order a run runs them."""
    return [name for name, _ in feature.directed(size)] + [SEARCH]


def parse(text: str) -> list:
    patterns = [p.strip() for p in text.split(",") if p.strip()]
    if not patterns:
        raise UnknownCase("--cases: empty pattern list")
    return patterns


def select(features: list, patterns: list, size: int = LIST_SIZE, strict: bool = True) -> dict:
    """{feature id: set of case names} for the features with a selected case, in catalogue order.

    patterns: shell patterns (fnmatch, case-sensitive) over `FEATURE/CASE`; with strict, each must
    match some case, or UnknownCase names it (the runner, which asks one feature at a time, is not).
    """
    chosen: dict = {}
    every = [(f.id, name) for f in features for name in feature_cases(f, size)]
    for pattern in patterns:
        hits = [(fid, name) for fid, name in every if fnmatch.fnmatchcase(case_id(fid, name), pattern)]
        if not hits and strict:
            hint = " (a case id is FEATURE/CASE, e.g. raster.coverage/search)" if "/" not in pattern else ""
            raise UnknownCase(f"--cases: {pattern!r} matches no case of the selected features{hint}; "
                              f"see `conformance list --cases`")
        for fid, name in hits:
            chosen.setdefault(fid, set()).add(name)
    return {f.id: chosen[f.id] for f in features if f.id in chosen}


def wanted(feature, selection: dict | None):
    """The case names of `feature` to run: None for all of them."""
    return None if selection is None else selection.get(feature.id, set())
