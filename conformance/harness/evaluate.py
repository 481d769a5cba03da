"""One example, end to end: backend render (in its worker), reference render, judge.

Everything that can go wrong becomes a status here: a backend that raises or dies is a
`crash`, one that overruns is a `timeout`, a reference failure is the harness's `error`.
"""
from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field

from conformance.contract.precision import Precision
from conformance.harness import expectation_store
from conformance.judge import drawn_pixels, judge, score

FAILING = ("fail", "timeout", "crash", "error")


@dataclass
class Example:
    """A judged example; `expectation`, `frame` and `verdict` stay in memory for artefacts."""
    scene: object
    status: str
    reason: str = ""
    metrics: dict = field(default_factory=dict)
    score: float = 0.0
    timings: dict = field(default_factory=dict)
    traceback: str = ""           # where a backend (or the reference) raised, for the record
    expectation: object = None
    frame: object = None
    verdict: object = None

    @property
    def failing(self) -> bool:
        return self.status in FAILING


class ReferenceCache:
    """Expectations by (scene hash, declared precision): backends with equal precision share one.
    Behind the in-memory cache, the on-disk store (expectation_store) keeps them across runs."""

    def __init__(self, limit: int = 256, store="default"):
        self._items: dict = {}
        self.limit = limit
        self.store = expectation_store.default_store() if store == "default" else store

    def get(self, scene, precision: Precision):
        from reference import render
        key = (scene.content_hash(), precision)
        if key not in self._items:
            if len(self._items) >= self.limit:
                self._items.pop(next(iter(self._items)))
            found = self.store.load(scene, precision) if self.store else None
            if found is None:
                found = render(scene, precision)
                if self.store:
                    self.store.save(scene, precision, found)
            self._items[key] = found
        return self._items[key]


class Evaluator:
    """Judges scenes for one backend column under one feature's policy."""

    def __init__(self, worker, policy, references: ReferenceCache, retries: int = 0):
        self.worker = worker
        self.policy = policy
        self.references = references
        self.retries = retries
        self.precision = Precision.from_dict(worker.hello.precision)
        self._spent = ("", 0.0)     # (scene hash, seconds spent on its reference so far)

    def expectation(self, scene):
        """The reference's answer for `scene` under this column's declared precision, from the
        shared cache; the seconds it took are reported with the scene's example."""
        key = scene.content_hash()
        t0 = time.perf_counter()
        try:
            return self.references.get(scene, self.precision)
        finally:
            before = self._spent[1] if self._spent[0] == key else 0.0
            self._spent = (key, before + time.perf_counter() - t0)

    def drawn_pixels(self, scene) -> int | None:
        """How many pixels the reference's image of `scene` draws (judge.drawn_pixels), for the
        search's blank-scene guard; None when the reference fails on it, which the evaluation
        then records as the harness's error."""
        try:
            return drawn_pixels(self.expectation(scene), scene.target)
        except Exception:  # noqa: BLE001 - the evaluation reports it, with its traceback
            return None

    def __call__(self, scene) -> Example:
        """Judge a scene; a failure is rerun up to `retries` times and a changed verdict is a flake."""
        example = self.once(scene)
        for attempt in range(1, self.retries + 1):
            if not example.failing:
                break
            again = self.once(scene)
            if again.status != example.status:
                example.reason = (f"flake: {example.status} then {again.status} on retry {attempt}; "
                                  f"first: {example.reason}")
                example.status = "flake"
                break
        return example

    def once(self, scene) -> Example:
        outcome = self.worker.render(scene)
        timings = {"backend_s": round(outcome.seconds, 6)}
        if outcome.kind == "unsupported":
            return Example(scene, "unsupported", reason=_one_line(outcome.detail), timings=timings)
        if outcome.kind in ("crash", "timeout", "error"):
            # The backend fell over; the reference is still rendered, so the report shows what
            # the scene should have looked like.
            raised = outcome.kind == "error"
            example = Example(scene, "crash" if raised else outcome.kind, timings=timings, score=1e9,
                              reason=("backend raised " if raised else "") + _one_line(outcome.detail),
                              traceback=_traceback(outcome.detail) if raised else "")
            try:
                example.expectation = self.expectation(scene)
            except Exception:  # noqa: BLE001 - the backend's crash is the result; no picture then
                pass
            return example
        try:
            expectation = self.expectation(scene)
        except Exception as exc:  # noqa: BLE001 - the harness's own failure is a status, not a crash
            return Example(scene, "error", reason=f"reference failed: {type(exc).__name__}: {exc}",
                           timings=timings, traceback=traceback.format_exc(limit=-8))
        timings["reference_s"] = round(self._spent[1], 6)
        t0 = time.perf_counter()
        verdict = judge(expectation, outcome.frame, self.policy)
        timings["judge_s"] = round(time.perf_counter() - t0, 6)
        return Example(scene, verdict.status, reason=verdict.reason, metrics=dict(verdict.metrics),
                       score=float(score(verdict)), timings=timings, expectation=expectation,
                       frame=outcome.frame, verdict=verdict)


def _traceback(detail: str) -> str:
    """The traceback part of a worker's error detail ('Type: message' then the traceback)."""
    _, _, rest = str(detail).partition("\n")
    return rest.strip()


def _one_line(text: str) -> str:
    lines = [line for line in str(text).strip().splitlines() if line.strip()]
    return lines[0][:300] if lines else ""
