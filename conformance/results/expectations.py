"""Expectations: a baseline of known failures, flakes and skips (deqp-runner's idea).

A TOML file lists what is already known about a renderer, so that a run reports only what is
*new*: an expected failure becomes ``expected-fail`` (not a reason for exit code 1), a failure
of a known-flaky feature becomes ``flake``, and a feature that now passes although it is
expected to fail becomes ``unexpected-pass`` (which *is* a reason for exit code 1: the baseline
is stale). Format and rules: docs/expectations.md.

    [[expect]]
    feature = "depth.precision"      # id or shell pattern
    backend = "moderngl"             # pattern, default "*"
    driver  = "softpipe"             # pattern, default "*"
    status  = "fail"                 # fail | flake | skip
    reason  = "softpipe has 4 subpixel bits; ..."

The first entry that matches a (feature, backend, driver) wins, in file order.
"""
from __future__ import annotations

import fnmatch
import json
from dataclasses import dataclass, field
from pathlib import Path

try:  # Python >= 3.11
    import tomllib as _toml
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    try:
        import tomli as _toml
    except ModuleNotFoundError:
        _toml = None

EXPECTED_STATUSES = ("fail", "flake", "skip")
FIELDS = ("feature", "backend", "driver", "status", "reason")
REQUIRED = ("feature", "status")

# Row statuses that count as "it failed" for an expectation.
FAILING = ("fail", "timeout", "crash")
# Row statuses that count as "it passed".
PASSING = ("pass", "warn")
# Statuses that make a run's exit code 1.
UNEXPECTED = ("fail", "timeout", "crash", "error", "unexpected-pass")


class ExpectationsError(ValueError):
    """A bad expectations file; one line naming the file, the entry and the field."""


@dataclass(frozen=True)
class Expectation:
    feature: str
    status: str
    backend: str = "*"
    driver: str = "*"
    reason: str = ""
    index: int = 0           # position in the file (expect[index])

    @property
    def case_level(self) -> bool:
        """An entry whose `feature` names cases (`raster.coverage/search`, `depth.*/lecture_*`)."""
        return "/" in self.feature

    def matches(self, feature: str, backend: str, driver: str) -> bool:
        """Whether a feature-level entry matches a feature row (a case-level entry never does)."""
        return (not self.case_level and fnmatch.fnmatchcase(feature, self.feature)
                and fnmatch.fnmatchcase(backend, self.backend) and fnmatch.fnmatchcase(driver, self.driver))

    def matches_case(self, case: str, backend: str, driver: str) -> bool:
        """Whether the entry matches a case row: a case-level entry by the case id, a feature-level
        one by the case's feature."""
        name = case if self.case_level else case.partition("/")[0]
        return (fnmatch.fnmatchcase(name, self.feature) and fnmatch.fnmatchcase(backend, self.backend)
                and fnmatch.fnmatchcase(driver, self.driver))


@dataclass
class Expectations:
    entries: list = field(default_factory=list)
    path: str = ""

    def match(self, feature: str, backend: str, driver: str):
        """The first entry matching the row, or None."""
        for entry in self.entries:
            if entry.matches(feature, backend, driver):
                return entry
        return None

    def match_case(self, case: str, backend: str, driver: str):
        """The first entry matching a case row (`FEATURE/CASE`), case-level or feature-level, or None."""
        for entry in self.entries:
            if entry.matches_case(case, backend, driver):
                return entry
        return None

    def skips(self, feature: str, backend: str, driver: str) -> bool:
        """True when the row is expected to be skipped: a runner need not run it at all."""
        entry = self.match(feature, backend, driver)
        return entry is not None and entry.status == "skip"

    def __len__(self):
        return len(self.entries)


def is_unexpected(status: str) -> bool:
    """True for the statuses that should fail a run: fail, timeout, crash, error, unexpected-pass."""
    return status in UNEXPECTED


def parse(text: str, name: str = "<expectations>") -> Expectations:
    """Expectations from TOML text; ``name`` is used in error messages."""
    if _toml is None:  # pragma: no cover
        raise ExpectationsError(f"{name}: reading TOML needs Python 3.11 or the 'tomli' package")
    try:
        data = _toml.loads(text)
    except _toml.TOMLDecodeError as exc:
        raise ExpectationsError(f"{name}: not valid TOML: {exc}") from None
    extra = sorted(set(data) - {"expect"})
    if extra:
        raise ExpectationsError(f"{name}: unknown top-level key {extra[0]!r} (expected only [[expect]] tables)")
    raw = data.get("expect", [])
    if not isinstance(raw, list):
        raise ExpectationsError(f"{name}: 'expect' must be an array of tables ([[expect]])")
    entries = []
    for i, item in enumerate(raw):
        where = f"{name}: expect[{i}]"
        if not isinstance(item, dict):
            raise ExpectationsError(f"{where}: expected a table, got {type(item).__name__}")
        unknown = sorted(set(item) - set(FIELDS))
        if unknown:
            raise ExpectationsError(f"{where}: unknown field {unknown[0]!r} (fields: {', '.join(FIELDS)})")
        for key in REQUIRED:
            if key not in item:
                raise ExpectationsError(f"{where}: {key!r} is missing")
        for key in FIELDS:
            if key in item and not isinstance(item[key], str):
                raise ExpectationsError(f"{where}.{key}: expected a string, got {type(item[key]).__name__}")
        for key in ("feature", "backend", "driver"):
            if key in item and not item[key].strip():
                raise ExpectationsError(f"{where}.{key}: must not be empty")
        if item["status"] not in EXPECTED_STATUSES:
            raise ExpectationsError(f"{where}.status: {item['status']!r} is not one of "
                                    f"{', '.join(EXPECTED_STATUSES)}")
        entries.append(Expectation(feature=item["feature"], status=item["status"],
                                   backend=item.get("backend", "*"), driver=item.get("driver", "*"),
                                   reason=item.get("reason", ""), index=i))
    return Expectations(entries, name)


def load(path) -> Expectations:
    """Read an expectations file; ExpectationsError (one line) when it is missing or bad."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ExpectationsError(f"{path}: no such expectations file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ExpectationsError(f"{path}: cannot read: {exc}") from None
    return parse(text, str(path))


def raw_status(row: dict) -> str:
    """A row's recorded status, whatever an expectations file reported it as."""
    return row.get("actual_status", row["status"])


def map_status(status: str, expected: str | None) -> str:
    """The reported status of a row whose raw status is ``status`` under an expectation."""
    if expected is None:
        return status
    if expected == "skip":
        return "skip"
    if expected == "fail":
        if status in FAILING:
            return "expected-fail"
        if status in PASSING:
            return "unexpected-pass"
        return status                  # unsupported, skip, error: nothing to expect
    if expected == "flake":
        return "flake" if status in FAILING else status
    raise ValueError(f"unknown expected status {expected!r}")


def apply(rows, expectations: Expectations) -> list:
    """New row dicts with statuses mapped by the expectations (the input is not modified).

    A matched row gets ``expected`` (fail/flake/skip) and ``expectation_reason``; a row whose
    status changes keeps the original in ``actual_status``. Applying twice is the same as once
    (the raw status is read from ``actual_status`` when present).
    """
    out = []
    for row in rows:
        new = dict(row)
        raw = raw_status(row)
        entry = expectations.match(row["feature"], row["backend"], row["driver"]) if expectations else None
        new.pop("actual_status", None)
        new.pop("expected", None)
        new.pop("expectation_reason", None)
        new["status"] = raw
        if entry is not None:
            new["expected"] = entry.status
            new["expectation_reason"] = entry.reason
            mapped = map_status(raw, entry.status)
            if mapped != raw:
                new["status"] = mapped
                new["actual_status"] = raw
        out.append(new)
    return out


# Reported statuses, best to worst, for a feature row derived from its mapped cases: what needs a
# person's attention first (the report's roll-up order, reports/statuses.py). A known failure is
# still a failure: it ranks above a quality warning, so a feature with a failing case never reads
# `warn` (nor counts as conforming) because an expectation matched that case.
SEVERITY = ("skip", "unsupported", "pass", "warn", "expected-fail", "flake", "unexpected-pass",
            "fail", "timeout", "crash", "error")


def _map_case(row: dict, entry) -> dict:
    """A case row mapped by its first matching entry. Under a feature-level entry only the case's
    failures are mapped: that entry expects the *feature* to fail, not every one of its cases, so a
    passing case stays a pass (unless no case of the feature fails: apply_with_cases)."""
    new = {k: v for k, v in row.items() if k not in ("actual_status", "expected", "expectation_reason")}
    raw = raw_status(row)
    new["status"] = raw
    if entry is None:
        return new
    new["expected"] = entry.status
    new["expectation_reason"] = entry.reason
    mapped = map_status(raw, entry.status)
    if not entry.case_level and mapped == "unexpected-pass":
        mapped = raw
    if mapped != raw:
        new["status"] = mapped
        new["actual_status"] = raw
    return new


def apply_with_cases(rows, cases, expectations: Expectations) -> tuple:
    """(feature rows, case rows) mapped by the expectations (the inputs are not modified).

    Case rows: the first entry matching the case, case-level (`FEATURE/CASE` patterns) or
    feature-level. Feature rows: a feature-level entry maps the row as `apply` does; a row that no
    feature-level entry matches takes the worst (SEVERITY) of its cases' mapped statuses once any
    of its cases was matched, keeping the recorded status in `actual_status`.
    """
    mapped_cases = [_map_case(c, expectations.match_case(c["case"], c["backend"], c["driver"]))
                    for c in cases]
    per_cell: dict = {}
    for c in mapped_cases:
        per_cell.setdefault((c["feature"], c["backend"], c["driver"]), []).append(c)
    out = []
    for row in apply(rows, expectations):
        mine = per_cell.get((row["feature"], row["backend"], row["driver"]), [])
        if row["status"] == "unexpected-pass":
            # a feature-level entry expects a failure and no case fails: each case says so
            for c in mine:
                if c["status"] in PASSING:
                    c["status"], c["actual_status"] = "unexpected-pass", c["status"]
        if "expected" in row or not any("expected" in c for c in mine):
            out.append(row)
            continue
        worst_case = max(mine, key=lambda c: SEVERITY.index(c["status"]) if c["status"] in SEVERITY else -1)
        new = dict(row)
        if worst_case["status"] != row["status"]:
            new["status"], new["actual_status"] = worst_case["status"], row["status"]
        matched = [c for c in mine if "expected" in c]
        shown = worst_case if "expected" in worst_case else matched[0]
        new["expected"] = shown["expected"]
        new["expectation_reason"] = f"{shown['name']}: {shown['expectation_reason']}" + (
            f" (and {len(matched) - 1} more case(s))" if len(matched) > 1 else "")
        out.append(new)
    return out, mapped_cases


def count_unexpected(rows) -> int:
    return sum(1 for r in rows if is_unexpected(r["status"]))


def apply_to_summary(summary: dict, expectations: Expectations) -> dict:
    """A copy of a summary.json dict with its rows mapped and ``unexpected`` recounted."""
    new = dict(summary)
    new["rows"], new["cases"] = apply_with_cases(summary.get("rows", []), summary.get("cases", []), expectations)
    new["unexpected"] = count_unexpected(new["rows"])
    new["expectations"] = {"path": expectations.path, "entries": len(expectations)}
    return new


def _toml_string(text: str) -> str:
    """A TOML basic string (JSON's escapes are all valid TOML escapes; TOML also forbids DEL)."""
    return json.dumps(str(text), ensure_ascii=False).replace("\x7f", "\\u007f")


def literal_pattern(text: str) -> str:
    """A shell pattern matching exactly ``text`` ([, * and ? made literal)."""
    return "".join(f"[{c}]" if c in "[*?" else c for c in text)


def baseline_entries(rows) -> list:
    """Expectation entries for the rows that fail now (fail, timeout, crash), in row order.

    ``error`` rows are left out: an error is a bug of the suite, not of the renderer, and must
    not be baselined away.
    """
    entries = []
    for row in rows:
        raw = raw_status(row)
        if raw not in FAILING:
            continue
        reason = " ".join(str(row.get("reason") or raw).split())
        entries.append(Expectation(feature=literal_pattern(row["feature"]), status="fail",
                                   backend=literal_pattern(row["backend"]),
                                   driver=literal_pattern(row["driver"]),
                                   reason=f"baseline: {reason}", index=len(entries)))
    return entries


def dumps(entries, header: str = "") -> str:
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    for e in entries:
        lines += ["", "[[expect]]",
                  f"feature = {_toml_string(e.feature)}",
                  f"backend = {_toml_string(e.backend)}",
                  f"driver  = {_toml_string(e.driver)}",
                  f"status  = {_toml_string(e.status)}",
                  f"reason  = {_toml_string(e.reason)}"]
    return "\n".join(lines).lstrip("\n") + "\n"


def write_baseline(rows, path) -> int:
    """Write the currently failing rows as a starting expectations file; returns the entry count.

    Each entry names its row exactly and carries the reason ``baseline: <the row's reason>``;
    edit the reasons to say *why* before committing the file.
    """
    entries = baseline_entries(rows)
    header = ("Expectations baseline written by `conformance run --write-expectations`.\n"
              "Each entry is a failure known when it was written; replace 'baseline: ...' with why.\n"
              "Format: docs/expectations.md")
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(dumps(entries, header), encoding="utf-8")
    tmp.replace(path)
    return len(entries)
