"""Finding failures: a feature's directed cases, then hypothesis search and shrinking.

hypothesis.target() steers generation toward the worst error; a failure shrinks to a
minimal scene. Evaluations are cached by scene hash, so shrinking never renders the
same scene twice and hypothesis's final replay of the minimal example agrees with it.
A generated scene that the reference shows drawing fewer than the feature's
`min_drawn_pixels` is rejected (hypothesis.reject) before the backend sees it: the blank-scene
guard is the reference's own image, never a second clipper in the catalogue.
"""
from __future__ import annotations

import functools
import importlib
import pkgutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from hypothesis import HealthCheck, Phase, given, reject, settings, target
from hypothesis import seed as hypothesis_seed
from hypothesis.database import DirectoryBasedExampleDatabase
from hypothesis.errors import HypothesisException

SHRINK_BUDGET_CALLS = 150   # renders spent shrinking one failure; enough for scenes of tens of triangles
SHRINK_BUDGET_S = 90.0      # and wall time, so one stubborn feature cannot stall a CI run


PACKAGES = ("conformance", "reference", "backends", "reports")
ENTRY_POINTS = ("__main__", "cli", "pytest_plugin")


@functools.cache
def preload_modules():
    """Import every module of this project before generating anything.

    Hypothesis mixes constants found in the source of the *local* modules loaded at the time
    into what it generates, so a module imported lazily half-way through a run (say, the
    report writer after the first failure) would change the scenes later features get. With
    everything loaded up front, one seed gives one sequence of scenes, whether a run is
    whole, resumed or sharded. The entry points (ENTRY_POINTS) are left to how the suite
    was started: the command line loads its own, the pytest plugin its own.
    """
    for name in PACKAGES:
        package = importlib.import_module(name)
        for info in pkgutil.walk_packages(package.__path__, prefix=f"{name}."):
            if info.name.rsplit(".", 1)[-1] in ENTRY_POINTS:
                continue
            try:
                importlib.import_module(info.name)
            except ImportError:
                pass        # an optional dependency missing here: it cannot load later either


class _Failed(Exception):
    """Raised inside the hypothesis test to mark an example as failing."""


@dataclass
class SearchConfig:
    examples: int
    seed: int
    size: int
    database: Path | None = None
    shrink: bool = True


def run_directed(feature, size: int, evaluate: Callable, record: Callable, only=None):
    """Evaluate each directed case once (only: the names to run, None for all); returns the
    failing examples."""
    failures = []
    for name, scene in feature.directed(size):
        if only is not None and name not in only:
            continue
        example = evaluate(scene)
        record(example, phase="directed", name=name)
        if example.failing:
            failures.append(example)
    return failures


def run_search(feature, config: SearchConfig, evaluate, record: Callable):
    """Generated examples, then (on failure) shrinking; records generated and minimal examples.

    evaluate: the column's Evaluator (judges a scene; `drawn_pixels` answers the blank-scene
    guard from the same cached reference render the judge then uses).
    Returns the minimal failing Example, or None.
    """
    preload_modules()
    cache: dict = {}
    blanks: set = set()         # hashes of scenes the guard rejected
    state = {"failing": None, "shrink_calls": 0, "shrink_started": None, "index": 0}

    def judged(scene):
        key = scene.content_hash()
        if key in cache:
            return cache[key], True
        example = evaluate(scene)
        cache[key] = example
        return example, False

    def blank(scene, key) -> bool:
        """Whether the reference's image of a new scene draws too little to be an example."""
        if key not in blanks and feature.min_drawn_pixels:
            drawn = evaluate.drawn_pixels(scene)
            if drawn is not None and drawn < feature.min_drawn_pixels:
                blanks.add(key)
        return key in blanks

    def prop(scene):
        key = scene.content_hash()
        shrinking = state["failing"] is not None
        unexplored = shrinking and key not in cache
        if unexplored and (state["shrink_calls"] >= SHRINK_BUDGET_CALLS
                           or time.monotonic() - state["shrink_started"] > SHRINK_BUDGET_S):
            return          # budget spent: treat unexplored candidates as passing, keep the best so far
        if key not in cache and blank(scene, key):
            reject()        # not an example: recorded nowhere, never rendered by the backend
        if unexplored:
            state["shrink_calls"] += 1
        example, seen = judged(scene)
        if not shrinking and not seen:
            record(example, phase="generated", name=f"example-{state['index']}")
            state["index"] += 1
            target(float(example.score), label="error")
        if example.failing:
            if state["failing"] is None:
                state["shrink_started"] = time.monotonic()
            state["failing"] = example
            raise _Failed(example.reason)

    phases = [Phase.explicit, Phase.reuse, Phase.generate, Phase.target]
    if config.shrink:
        phases.append(Phase.shrink)
    test = settings(
        max_examples=max(1, config.examples),
        database=DirectoryBasedExampleDatabase(str(config.database)) if config.database else None,
        deadline=None,
        derandomize=False,
        report_multiple_bugs=False,
        print_blob=False,
        phases=phases,
        suppress_health_check=list(HealthCheck),
    )(hypothesis_seed(config.seed)(given(feature.strategy(config.size))(prop)))
    try:
        test()
    except _Failed:
        pass
    except HypothesisException:
        pass    # e.g. a flaky backend: the failing example we hold is still the evidence
    minimal = state["failing"]
    if minimal is not None:
        record(minimal, phase="minimal", name="minimal")
    return minimal
