"""The baseline workflow (deqp-runner's): write a run's unexpected results as an expectations
file to review and commit, so that the next run with it exits 0 (docs/expectations.md).

`conformance baseline RUN_DIR -o FILE [--expectations OLD]` recomputes the run's summary from
results.jsonl (so it works on any folder, cut off or merged), then writes:

- the entries of OLD that still hold: every entry that maps no row or case of this run to
  `unexpected-pass` (a stale entry is dropped; entries for columns this run did not have stay);
- one case-level entry per case that still fails unexpectedly (`fail`, `timeout`, `crash`),
  naming its case, backend and driver exactly, `status = "fail"`, with the reason
  `baseline: <the case's verdict>` to replace by why.

Harness `error`s are never written: they are bugs of this suite, not known failures.
"""
from __future__ import annotations

from pathlib import Path

from conformance.results import expectations as ex
from conformance.results import schema
from conformance.results.cases import split

HEADER = ("Expectations baseline written by `conformance baseline` from {source}.\n"
          "Each entry is a failure known when it was written; replace 'baseline: ...' with why.\n"
          "Format: docs/expectations.md")


def case_entries(cases, start: int = 0) -> list:
    """One entry per case row that fails now and no entry expects (its reported status is still
    fail, timeout or crash), naming the case exactly."""
    entries = []
    for case in cases:
        if case["status"] not in ex.FAILING:
            continue
        feature, name = split(case["case"])
        reason = " ".join(str(case.get("reason") or case["status"]).split())
        entries.append(ex.Expectation(feature=f"{ex.literal_pattern(feature)}/{ex.literal_pattern(name)}",
                                      status="fail", backend=ex.literal_pattern(case["backend"]),
                                      driver=ex.literal_pattern(case["driver"]),
                                      reason=f"baseline: {reason}", index=start + len(entries)))
    return entries


def stale(rows, cases, old: ex.Expectations) -> set:
    """Indexes of the entries of `old` that turn some row or case of this run into unexpected-pass."""
    out = set()
    for row in rows:
        entry = old.match(row["feature"], row["backend"], row["driver"])
        if entry is not None and ex.map_status(ex.raw_status(row), entry.status) == "unexpected-pass":
            out.add(entry.index)
    for case in cases:
        entry = old.match_case(case["case"], case["backend"], case["driver"])
        if entry is not None and entry.case_level and \
                ex.map_status(ex.raw_status(case), entry.status) == "unexpected-pass":
            out.add(entry.index)
    return out


def entries_for(rows, cases, old: ex.Expectations | None = None) -> tuple:
    """(kept, new): what still holds of `old`, and entries for the run's unexpected failures."""
    kept = []
    if old is not None:
        dropped = stale(rows, cases, old)
        kept = [e for e in old.entries if e.index not in dropped]
        _, cases = ex.apply_with_cases(rows, cases, ex.Expectations(kept, old.path))
    return kept, case_entries(cases, len(kept))


def write(out_dir, path, old: ex.Expectations | None = None) -> tuple:
    """Write the baseline of the run in `out_dir` to `path`; returns (entries kept, entries new)."""
    summary = schema.summarize(schema.read_records(out_dir), schema.read_run(out_dir))
    kept, new = entries_for(summary["rows"], summary["cases"], old)
    write_entries(kept + new, path, source=str(out_dir))
    return len(kept), len(new)


def write_entries(entries, path, source: str) -> None:
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(ex.dumps(entries, HEADER.format(source=source)), encoding="utf-8")
    tmp.replace(path)
