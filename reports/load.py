"""Reading a results folder (docs/results.md) for the reports, with one-line errors.

``load_results(DIR)`` returns a ``Results``: run.json, the summary rows keyed by
(feature, backend, driver), the example records grouped the same way, and the columns.
summary.json is what the runner wrote; when it is missing (an interrupted run) the summary is
derived from results.jsonl with conformance.results.schema.summarize, and a note says so. A folder
that is not a results folder, or a file that is not what the schema says, raises
``ResultsError`` naming the file and the problem in one line, so a CLI can exit 2.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from conformance.results import schema as cres
from conformance.results.cases import CASE_KEYS, by_cell, summarize_cases

ROW_KEYS = ("feature", "backend", "driver", "status")


class ResultsError(ValueError):
    """A results folder that is missing or malformed; the message is one line naming the file."""


@dataclass
class Results:
    path: Path
    run: dict
    summary: dict
    rows: dict                       # (feature, backend, driver) -> summary row
    records: dict                    # (feature, backend, driver) -> [record, ...] in file order
    columns: list                    # [(backend, driver), ...] in run order
    notes: list = field(default_factory=list)
    cases: dict = field(default_factory=dict)   # (feature, backend, driver) -> [case row, ...]

    def column_info(self, backend: str, driver: str) -> dict:
        """run.json's entry for a column (describe, precision, spec, unavailable), or {}."""
        for c in self.run.get("columns", []) or []:
            if isinstance(c, dict) and c.get("backend") == backend and c.get("driver") == driver:
                return c
        return {}

    @property
    def feature_ids(self) -> list:
        ids = [f for f in self.run.get("features", []) or [] if isinstance(f, str)]
        ids += [k[0] for k in self.rows] + [k[0] for k in self.records]
        return list(dict.fromkeys(ids))


def _read_json(path: Path, what: str):
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ResultsError(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ResultsError(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None


def _check_row(path: Path, where: str, row) -> dict:
    if not isinstance(row, dict):
        raise ResultsError(f"{path}: {where}: expected an object, got {type(row).__name__}")
    for key in ROW_KEYS:
        if not isinstance(row.get(key), str) or not row.get(key):
            problem = "missing" if key not in row else f"not a non-empty string ({row[key]!r})"
            raise ResultsError(f"{path}: {where}: {key!r} {problem}")
    return row


def _check_case(path: Path, where: str, row) -> dict:
    if not isinstance(row, dict) or not all(isinstance(row.get(k), str) and row.get(k) for k in CASE_KEYS):
        raise ResultsError(f"{path}: {where}: a case row needs non-empty strings {', '.join(CASE_KEYS)}")
    return row


def _read_records(folder: Path) -> list:
    path = folder / cres.RESULTS
    records = cres.read_records(folder)
    for i, rec in enumerate(records):
        _check_row(path, f"line {i + 1}", rec)
        if not isinstance(rec.get("metrics", {}), dict) or not isinstance(rec.get("artefacts", {}), dict):
            raise ResultsError(f"{path}: line {i + 1}: 'metrics' and 'artefacts' must be objects")
    return records


def load_results(folder, expectations=None) -> Results:
    """Read a results folder; ``expectations`` (conformance.results.expectations.Expectations) maps the
    summary rows' statuses as `conformance run --expectations` would."""
    folder = Path(folder)
    if not folder.exists():
        raise ResultsError(f"{folder}: no such results folder")
    if not folder.is_dir():
        raise ResultsError(f"{folder}: not a folder (expected a results folder with summary.json)")
    summary_path, results_path, run_path = (folder / cres.SUMMARY, folder / cres.RESULTS, folder / cres.RUN)
    if not summary_path.exists() and not results_path.exists():
        raise ResultsError(f"{folder}: not a results folder (no {cres.SUMMARY} and no {cres.RESULTS})")
    notes = []
    records = _read_records(folder) if results_path.exists() else []
    run = _read_json(run_path, "run information") if run_path.exists() else None
    if run is not None and not isinstance(run, dict):
        raise ResultsError(f"{run_path}: expected a JSON object, got {type(run).__name__}")
    if summary_path.exists():
        summary = _read_json(summary_path, "the summary")
        if not isinstance(summary, dict):
            raise ResultsError(f"{summary_path}: expected a JSON object, got {type(summary).__name__}")
        schema = summary.get("schema")
        if schema != cres.SCHEMA:
            raise ResultsError(f"{summary_path}: schema is {schema!r}, expected {cres.SCHEMA!r}")
        if not isinstance(summary.get("rows"), list):
            raise ResultsError(f"{summary_path}: 'rows' missing or not a list")
    else:
        notes.append(f"{cres.SUMMARY} is missing (interrupted run?): summary derived from {cres.RESULTS}")
        summary = cres.summarize(records, run or {})
    if run is None:
        run = summary.get("run") if isinstance(summary.get("run"), dict) else {}
        notes.append(f"{cres.RUN} is missing: run information taken from {cres.SUMMARY}"
                     if run else f"{cres.RUN} is missing: no run information")
    rows_list = [_check_row(summary_path, f"rows[{i}]", r) for i, r in enumerate(summary["rows"])]
    # case rows: the summary's (docs/results.md, "Cases"), or derived from the records for a
    # folder written before cases existed
    case_list = summary.get("cases")
    if not isinstance(case_list, list):
        case_list = summarize_cases(records)
    case_list = [_check_case(summary_path, f"cases[{i}]", c) for i, c in enumerate(case_list)]
    if expectations is not None:
        from conformance.results.expectations import apply_with_cases
        rows_list, case_list = apply_with_cases(rows_list, case_list, expectations)
    rows = {cres.row_key(r): r for r in rows_list}
    grouped: dict = {}
    for rec in records:
        grouped.setdefault(cres.row_key(rec), []).append(rec)
    columns = []
    for c in summary.get("columns", []) or []:
        if isinstance(c, (list, tuple)) and len(c) == 2 and all(isinstance(x, str) for x in c):
            columns.append((c[0], c[1]))
        else:
            raise ResultsError(f"{summary_path}: 'columns' entries must be [backend, driver], got {c!r}")
    for c in run.get("columns", []) or []:
        if isinstance(c, dict) and isinstance(c.get("backend"), str) and isinstance(c.get("driver"), str):
            columns.append((c["backend"], c["driver"]))
    columns += [(k[1], k[2]) for k in rows] + [(k[1], k[2]) for k in grouped]
    return Results(path=folder, run=run, summary=summary, rows=rows, records=grouped,
                   columns=list(dict.fromkeys(columns)), notes=notes, cases=by_cell(case_list))
