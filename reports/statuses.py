"""Statuses as the reports show them: colour class, label, roll-up order.

The verdict order is the results schema's (conformance.results.schema: piglit's
``pass < warn < fail < timeout < crash``, ``error`` beyond, ``unsupported``/``skip`` below any
verdict). Expectations add three
statuses (docs/expectations.md); for a family roll-up they are placed so that the row shows
what needs a person's attention first:

    skip, unsupported  <  pass  <  warn  <  expected-fail  <  flake  <  unexpected-pass
                       <  fail  <  timeout  <  crash  <  error

For the statuses the schema knows, ``rollup`` is exactly ``schema.worst``.
"""
from __future__ import annotations

from conformance.results import expectations, schema

NOT_RUN = "not-run"

# Display severity, best to worst (see the module docstring).
SEVERITY = expectations.SEVERITY    # one order, shared with the rows mapped from their cases

CONFORMING = schema.CONFORMING     # one definition, shared with the terminal table
# Judged: a verdict exists (neither unsupported nor skipped, nor a cell that was not run).
NOT_JUDGED = ("unsupported", "skip", NOT_RUN)

LABELS = {
    "pass": "pass", "warn": "warn", "fail": "fail", "timeout": "timeout", "crash": "crash",
    "error": "error", "unsupported": "unsupported", "skip": "skip", "expected-fail": "expected fail",
    "unexpected-pass": "unexpected pass", "flake": "flake", NOT_RUN: "not run",
}

MEANING = {
    "pass": "matches the reference within the declared precision (strict tier)",
    "warn": "within the relaxed tier only: a quality warning, not a broken feature",
    "fail": "bad pixels beyond the relaxed tier (or SSIM below the feature's gate)",
    "timeout": "the backend did not answer within the per-example timeout",
    "crash": "the backend's process died or raised",
    "error": "the harness itself failed: a bug of this suite, not of the backend",
    "unsupported": "the backend does not declare this feature",
    "skip": "not run here (backend unavailable, or skipped by the expectations file)",
    "expected-fail": "fails, as the expectations file says it does",
    "unexpected-pass": "passes although the expectations file says it fails: update the baseline",
    "flake": "failed, and the expectations file lists it as flaky",
    NOT_RUN: "no result for this cell (partial or interrupted run)",
}


def css_class(status: str) -> str:
    """The CSS class of a status cell: ``st-pass``, ``st-expected-fail``, ``st-not-run``."""
    status = status if status in LABELS else "error"
    return "st-" + status


def severity(status: str) -> int:
    return SEVERITY.index(status) if status in SEVERITY else len(SEVERITY)


def rollup(statuses) -> str:
    """A group's status: its worst child (piglit's rule); cells not run are ignored.

    For statuses the schema knows this is schema.worst; the expectation statuses are
    placed by SEVERITY. No children at all, or none run, gives ``not-run``.
    """
    statuses = [s for s in statuses if s != NOT_RUN]
    if not statuses:
        return NOT_RUN
    known = set(schema.RANKED) | set(schema.NEUTRAL) | set(schema.HARNESS)
    base = [s for s in statuses if s in known]
    extra = [s for s in statuses if s not in known]
    candidates = ([schema.worst(base)] if base else []) + extra
    return max(candidates, key=severity)


def conformance(statuses) -> tuple:
    """(conforming, judged, fraction or None) for one column's row statuses."""
    judged = [s for s in statuses if s not in NOT_JUDGED]
    ok = [s for s in judged if s in CONFORMING]
    return len(ok), len(judged), (len(ok) / len(judged) if judged else None)


def profile_verdicts(row: dict) -> list:
    """[(profile, status), …] of a summary row judged under several profiles (summary rows'
    `profiles`, conformance.results.schema.profile_verdicts), in the run's order, the primary first;
    [] for a row judged under one profile only, where the status says it all."""
    verdicts = [(name, v.get("status", "error")) for name, v in (row.get("profiles") or {}).items()]
    return verdicts if len(verdicts) > 1 else []


def verdict_line(row: dict) -> str:
    """'exact fail · gl pass': a row's verdict under each profile, or '' under one profile."""
    return " · ".join(f"{name} {LABELS.get(status, status)}" for name, status in profile_verdicts(row))
