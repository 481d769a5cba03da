"""One example, end to end: backend render (in its worker), reference render, judge.

Everything that can go wrong becomes a status here: a backend that raises or dies is a
`crash`, one that overruns is a `timeout`, a reference failure is the harness's `error`.
"""
from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field

from conformance import profiles
from conformance.contract.precision import Precision
from conformance.harness import expectation_store
from conformance.judge import drawn_pixels, score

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
    # {profile: {"status", "reason", "metrics"}} for every profile judged, the primary one (whose
    # verdict the fields above hold) first; empty when nothing was judged (crash, unsupported, …)
    profiles: dict = field(default_factory=dict)
    expectation: object = None
    frame: object = None
    verdict: object = None

    @property
    def failing(self) -> bool:
        return self.status in FAILING


class ReferenceCache:
    """Expectations by (scene hash, precision, tie rule): backends with equal precision share one.
    Behind the in-memory cache, the on-disk store (expectation_store) keeps them across runs."""

    def __init__(self, limit: int = 256, store="default"):
        self._items: dict = {}
        self.limit = limit
        self.store = expectation_store.default_store() if store == "default" else store

    def get(self, scene, precision: Precision, ties: str = "top-left"):
        from reference import render
        key = (scene.content_hash(), precision, ties)
        if key not in self._items:
            if len(self._items) >= self.limit:
                self._items.pop(next(iter(self._items)))
            found = self.store.load(scene, precision, ties) if self.store else None
            if found is None:
                found = render(scene, precision, ties=ties)
                if self.store:
                    self.store.save(scene, precision, found, ties)
            self._items[key] = found
        return self._items[key]


class Evaluator:
    """Judges scenes for one backend column under one feature's policy, per profile.

    judging: ((profile name, Policy), …), the primary profile first; every profile judges the same
    backend frame (one render), each against the reference's answer under that profile. The
    primary one's verdict is the example's status, metrics, score and pictures. Default: `exact`
    with `policy`. feature_id: the feature judged (its tie judging, profiles.for_feature).
    """

    def __init__(self, worker, policy, references: ReferenceCache, retries: int = 0, judging=None,
                 feature_id: str | None = None):
        self.worker = worker
        self.feature_id = feature_id
        self.judging = tuple((profiles.for_feature(profiles.get(name), feature_id), p)
                             for name, p in (judging or (("exact", policy),)))
        self.policy = self.judging[0][1]
        self.references = references
        self.retries = retries
        self.precision = Precision.from_dict(worker.hello.precision)
        self._spent = ("", 0.0)     # (scene hash, seconds spent on its reference so far)

    def expectation(self, scene, profile=None):
        """The reference's answer for `scene` under this column's declared precision (as the
        profile, default the primary one, widens it), from the shared cache; the seconds it took
        are reported with the scene's example."""
        profile = profile or self.judging[0][0]
        key = scene.content_hash()
        t0 = time.perf_counter()
        try:
            return self.references.get(scene, profile.precision(self.precision), profile.ties)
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
                for verdict in example.profiles.values():
                    verdict.update(status="flake", reason=example.reason)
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
        t0, spent = time.perf_counter(), self._spent[1]
        (profile, policy), others = self.judging[0], self.judging[1:]
        verdict = profiles.judge_as(profile, expectation, outcome.frame, policy, scene.meta, self.feature_id)
        verdicts = {profile.name: _entry(verdict, metrics=False)}
        for other, other_policy in others:
            try:
                other_expectation = self.expectation(scene, other)
            except Exception as exc:  # noqa: BLE001 - the harness's own failure is a status
                verdicts[other.name] = {"status": "error", "reason": f"reference failed: {type(exc).__name__}: {exc}"}
                continue
            v = profiles.judge_as(other, other_expectation, outcome.frame, other_policy, scene.meta, self.feature_id)
            verdicts[other.name] = _entry(v, metrics=True)
        timings["reference_s"] = round(self._spent[1], 6)
        # the other profiles' reference renders are the reference's time, not the judge's
        timings["judge_s"] = round(time.perf_counter() - t0 - (self._spent[1] - spent), 6)
        return Example(scene, verdict.status, reason=verdict.reason, metrics=dict(verdict.metrics),
                       score=float(score(verdict)), timings=timings, profiles=verdicts,
                       expectation=expectation, frame=outcome.frame, verdict=verdict)


def _entry(verdict, metrics: bool) -> dict:
    """One profile's verdict as the record keeps it: status, reason, the rule a gl failure breaks
    (profiles.judge_as), and the metrics of a profile other than the primary (whose are the row's)."""
    out = {"status": verdict.status, "reason": verdict.reason}
    if metrics:
        out["metrics"] = dict(verdict.metrics)
    if verdict.rule:
        out["rule"] = dict(verdict.rule)
    return out


def _traceback(detail: str) -> str:
    """The traceback part of a worker's error detail ('Type: message' then the traceback)."""
    _, _, rest = str(detail).partition("\n")
    return rest.strip()


def _one_line(text: str) -> str:
    lines = [line for line in str(text).strip().splitlines() if line.strip()]
    return lines[0][:300] if lines else ""
