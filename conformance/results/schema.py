"""The results schema: the output folder's files, one JSON line per example, the statuses and
their order, and the summary computed from those lines (docs/results.md).

The summary is always derived from results.jsonl (never kept only in memory), so a
report, a resumed run and a merge of shards all agree with what was recorded. The harness
writes through this module and the reports read through it, so the reports never import the
harness.
"""
from __future__ import annotations

import json
import os
import statistics
from pathlib import Path

from conformance.judge import CHANNELS, bias_verdict
from conformance.results import coverage

RESULTS = "results.jsonl"
SUMMARY = "summary.json"
RUN = "run.json"
CELLS = "cells.jsonl"
ARTEFACTS = "artefacts"      # scene files and pictures, artefacts/FEATURE/BACKEND-DRIVER/HASH.*
SCHEMA = "conformance-results/1"

# Worst-of order for verdicts, best to worst (piglit's order, with a flake — a verdict that
# changed when the same scene was rendered again — between a warning and a failure).
RANKED = ("pass", "warn", "flake", "fail", "timeout", "crash")
# Statuses outside the ranking: they neither pass nor fail a feature.
NEUTRAL = ("unsupported", "skip")
# A result the harness cannot vouch for; always unexpected.
HARNESS = ("error",)
UNEXPECTED = ("fail", "timeout", "crash", "error", "unexpected-pass")
# Conforming for a column's percentage: renders correctly (a quality warning still conforms).
# An expected fail is known to be wrong and a flake failed at least once: neither conforms.
CONFORMING = ("pass", "warn", "unexpected-pass")

METRICS_REPORTED = ("ssim", "bad_pixels", "bad_fraction", "max_abs", "mean_abs", "psnr",
                    "depth_bad_pixels", "depth_max_abs", "ambiguous_fraction", "coverage_grid_error", "flip")
# An example whose reference marks more than this share of its pixels ambiguous tested little:
# an ambiguous pixel passes with any of its candidate values (either side of an edge, either
# face of a depth tie), so only the rest of the frame is held to one value. See docs/policy.md.
AMBIGUOUS_HIGH = 0.25
# For each metric, which direction is worse.
WORSE_IS_LOWER = {"ssim", "psnr"}


def rank(status: str) -> int:
    if status in RANKED:
        return RANKED.index(status)
    if status in HARNESS:
        return len(RANKED)
    return -1          # unsupported / skip: better than any verdict for worst-of


def worst(statuses) -> str:
    statuses = list(statuses)
    if not statuses:
        return "skip"
    ranked = [s for s in statuses if rank(s) >= 0]
    if not ranked:
        return "unsupported" if "unsupported" in statuses else "skip"
    return max(ranked, key=rank)


class ResultsWriter:
    """Appends example records; each line is flushed and synced before render goes on."""

    def __init__(self, out: Path):
        self.path = Path(out) / RESULTS
        self._fh = open(self.path, "a", encoding="utf-8")

    def append(self, record: dict):
        self._fh.write(json.dumps(record, sort_keys=True, allow_nan=False, default=_plain) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self):
        self._fh.close()


def _plain(value):
    if hasattr(value, "item"):
        return value.item()
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")


def read_records(out: Path) -> list:
    """Every complete record; a last line cut off by a kill is ignored."""
    path = Path(out) / RESULTS
    if not path.exists():
        return []
    records = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if not line.endswith("\n"):
                break
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                break
    return records


def mark_cell_done(out: Path, key: list):
    """Record that a feature × column cell finished, so --resume can skip it."""
    with open(Path(out) / CELLS, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(key) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def read_done_cells(out: Path) -> set:
    path = Path(out) / CELLS
    if not path.exists():
        return set()
    done = set()
    for line in path.read_text(encoding="utf-8").splitlines(keepends=True):
        if line.endswith("\n"):
            try:
                done.add(tuple(json.loads(line)))
            except (json.JSONDecodeError, TypeError):
                break
    return done


def drop_records(out: Path, predicate):
    """Rewrite results.jsonl without the records `predicate` selects (atomically)."""
    path = Path(out) / RESULTS
    kept = [r for r in read_records(out) if not predicate(r)]
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        for r in kept:
            fh.write(json.dumps(r, sort_keys=True, allow_nan=False) + "\n")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def read_run(out: Path) -> dict:
    path = Path(out) / RUN
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}


def row_key(record: dict) -> tuple:
    return record["feature"], record["backend"], record["driver"]


def _metric_stats(records, name):
    values = [r["metrics"][name] for r in records if isinstance(r.get("metrics", {}).get(name), (int, float))]
    if not values:
        return None, None
    worst_value = min(values) if name in WORSE_IS_LOWER else max(values)
    return worst_value, statistics.median(values)


# The smallest scene that shows a cell's bias must have at least this many decided pixels on the
# failing channel, so that its own mean says something (the evidence is the cell's total).
BIAS_SHOWN_MIN_PIXELS = 64


def cell_bias(records: list) -> dict | None:
    """The bias verdict of a cell (conformance.judge.bias_verdict) over its examples' recorded sums, each
    scene once (a minimal example repeats a generated one). None when no example has them."""
    seen = set()
    pixels, sums, range_sq = [0] * 4, [0.0] * 4, [0.0] * 4
    for r in records:
        m = r.get("metrics") or {}
        if "bias_pixels" not in m or r.get("scene_hash") in seen:
            continue
        seen.add(r.get("scene_hash"))
        for c in range(4):
            pixels[c] += int(m["bias_pixels"][c])
            sums[c] += float(m["bias_sum"][c])
            range_sq[c] += float(m["bias_range_sq"][c])
    if not seen:
        return None
    verdict = bias_verdict(pixels, sums, range_sq)
    verdict["examples"] = len(seen)
    return verdict


def _shows_bias(record: dict, bias: dict) -> bool:
    """Whether one example shows the cell's failing bias by itself: on a failing channel, at least
    BIAS_SHOWN_MIN_PIXELS decided pixels whose mean error has the cell's sign and exceeds its bound."""
    m = record.get("metrics") or {}
    if "bias_pixels" not in m:
        return False
    for name in bias["failing"]:
        c = CHANNELS.index(name)
        n = m["bias_pixels"][c]
        if n >= BIAS_SHOWN_MIN_PIXELS:
            mean = m["bias_sum"][c] / n
            if mean * bias["mean"][c] > 0 and abs(mean) > bias["bound"][c]:
                return True
    return False


def _triangles(record) -> int:
    return record.get("triangles", 1 << 30)


def summarize_row(records: list, with_bias: bool = True) -> dict:
    """One feature × backend × driver row from its example records (with_bias=False: without
    the cell's bias verdict, for one case of the cell, conformance.results.cases)."""
    first = records[0]
    statuses = [r["status"] for r in records]
    counts = {}
    for s in statuses:
        counts[s] = counts.get(s, 0) + 1
    bias = cell_bias(records) if with_bias else None
    status = worst(statuses + (["fail"] if bias and bias["status"] == "fail" else []))
    worst_metrics, median_metrics = {}, {}
    for name in METRICS_REPORTED:
        w, m = _metric_stats(records, name)
        if w is not None:
            worst_metrics[name], median_metrics[name] = w, m
    # The minimal failing scene: the smallest of hypothesis's shrunk one and the failing directed
    # cases (a hand-made case is sometimes smaller than what shrinking reaches).
    failing = [r for r in records if r.get("phase") in ("minimal", "directed") and r["status"] in UNEXPECTED]
    minimal = sorted(failing, key=lambda r: (_triangles(r), r.get("phase") != "minimal"))[:1]
    judged = [r for r in records if r["status"] in RANKED or r["status"] in HARNESS]
    worst_record = max(judged, key=lambda r: (rank(r["status"]), r.get("score", 0.0)), default=None)
    chosen = minimal[0] if minimal else worst_record
    lowest_ssim, most_ambiguous = lowest_ssim_record(records), most_ambiguous_record(records)
    reason = (chosen or first).get("reason", "")
    if bias and bias["status"] == "fail":
        # no example fails by itself: the smallest one that shows the bias stands for the cell
        if not minimal:
            shown = [r for r in records if _shows_bias(r, bias)]
            minimal = sorted(shown, key=lambda r: (_triangles(r), -max(r["metrics"]["bias_pixels"])))[:1]
        reason = (bias["reason"] + f" over {bias['examples']} examples"
                  + (f"; {reason}" if chosen and chosen["status"] in UNEXPECTED else ""))
    return {
        "feature": first["feature"],
        "backend": first["backend"],
        "driver": first["driver"],
        "status": status,
        "examples": len(records),
        "counts": counts,
        "worst": worst_metrics,
        "median": median_metrics,
        "reason": reason,
        "minimal_scene": minimal[0]["artefacts"].get("scene") if minimal else None,
        "minimal_triangles": minimal[0].get("triangles") if minimal else None,
        "replay": minimal[0].get("replay") if minimal else None,
        "bias": bias,
        "worst_example": {"scene_hash": worst_record["scene_hash"], "status": worst_record["status"],
                          "artefacts": worst_record.get("artefacts", {})} if worst_record else None,
        "worst_ssim_example": _example_ref(lowest_ssim, "ssim"),
        "most_ambiguous_example": _example_ref(most_ambiguous, "ambiguous_fraction"),
        "high_ambiguity_examples": sum(1 for r in records if high_ambiguity(r)),
        "profiles": profile_verdicts(records) if any("profiles" in r for r in records) else {},
        "coverage": coverage.summarize(records),
    }


PROFILE_FIELDS = ("status", "counts", "reason", "minimal_scene", "minimal_triangles", "replay")


def profile_verdicts(records: list) -> dict:
    """{profile: the row's verdict under it} from each record's `profiles` (every profile judged
    the same examples): status, counts, reason, minimal scene and the bias verdict's status, as
    summarize_row gives them for the records seen through that profile. Raw verdicts: an
    expectations file maps only the row's primary `status`. {} for records without profiles."""
    names = list(dict.fromkeys(n for r in records for n in (r.get("profiles") or {})))
    out = {}
    for name in names:
        seen = []
        for r in records:
            entry = (r.get("profiles") or {}).get(name)
            if entry is None:
                break                   # a record without this profile: no verdict under it
            view = {k: v for k, v in r.items() if k != "profiles"}
            view.update(status=entry["status"], reason=entry.get("reason", ""))
            if "metrics" in entry:
                view["metrics"] = entry["metrics"]
            seen.append(view)
        else:
            row = summarize_row(seen)
            out[name] = {k: row[k] for k in PROFILE_FIELDS}
            out[name]["bias"] = (row["bias"] or {}).get("status")
    return out


def _number(record: dict, name: str):
    value = (record.get("metrics") or {}).get(name)
    return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None


# The first record with the lowest SSIM and the first with the largest ambiguous fraction (file
# order): the runner's Recorder writes pictures for exactly these, and the reports show them.

def lowest_ssim_record(records: list):
    return min((r for r in records if _number(r, "ssim") is not None), key=lambda r: _number(r, "ssim"),
               default=None)


def most_ambiguous_record(records: list):
    return max((r for r in records if _number(r, "ambiguous_fraction") is not None),
               key=lambda r: _number(r, "ambiguous_fraction"), default=None)


def high_ambiguity(record: dict) -> bool:
    """Whether an example tested little: more than AMBIGUOUS_HIGH of its pixels ambiguous."""
    value = _number(record, "ambiguous_fraction")
    return value is not None and value > AMBIGUOUS_HIGH


def _example_ref(record, metric: str):
    """A summary row's pointer to one example: which scene, its status, the metric, its pictures."""
    if record is None:
        return None
    return {"scene_hash": record["scene_hash"], "status": record["status"], "name": record.get("name", ""),
            "phase": record.get("phase", ""), metric: _number(record, metric),
            "artefacts": record.get("artefacts", {})}


def _row_order(run_info: dict):
    """Rows in catalogue order, then column order, however the records were interleaved."""
    features = {f: i for i, f in enumerate(run_info.get("features", []))}
    columns = {(c.get("backend"), c.get("driver")): i for i, c in enumerate(run_info.get("columns", []))}
    return lambda row: (features.get(row["feature"], len(features)), row["feature"],
                        columns.get((row["backend"], row["driver"]), len(columns)), row["backend"], row["driver"])


def summarize(records: list, run_info: dict, expectations=None) -> dict:
    """The summary of a folder's records; expectations (if any) map statuses first."""
    groups: dict = {}
    for r in records:
        groups.setdefault(row_key(r), []).append(r)
    rows = sorted((summarize_row(rs) for rs in groups.values()), key=_row_order(run_info))
    order = {name: i for i, name in enumerate(run_info.get("profiles") or ())}
    for row in rows:        # records store profiles with sorted keys: the run's order, primary first
        row["profiles"] = dict(sorted(row["profiles"].items(), key=lambda kv: order.get(kv[0], len(order))))
    from conformance.results.cases import summarize_cases
    case_rows = summarize_cases(records)
    for row in case_rows:
        if row.get("profiles"):
            row["profiles"] = dict(sorted(row["profiles"].items(), key=lambda kv: order.get(kv[0], len(order))))
    if expectations is not None:
        from conformance.results.expectations import apply_with_cases
        rows, case_rows = apply_with_cases(rows, case_rows, expectations)
    columns = list(dict.fromkeys((r["backend"], r["driver"]) for r in rows))
    totals = {}
    for backend, driver in columns:
        mine = [r for r in rows if (r["backend"], r["driver"]) == (backend, driver)]
        judged = [r for r in mine if r["status"] not in NEUTRAL]
        passed = [r for r in judged if r["status"] in CONFORMING]
        totals[f"{backend}/{driver}"] = {
            "features": len(mine), "judged": len(judged), "passed": len(passed),
            "conformance": (len(passed) / len(judged)) if judged else None,
        }
    unexpected = [r for r in rows if r["status"] in UNEXPECTED]
    unavailable = [{"column": f"{c.get('backend')}/{c.get('driver')}", "reason": c["unavailable"]}
                   for c in run_info.get("columns", []) if isinstance(c, dict) and c.get("unavailable")]
    summary = {"schema": SCHEMA, "run": run_info, "rows": rows, "cases": case_rows,
               "columns": [list(c) for c in columns],
               "totals": totals, "unexpected": len(unexpected), "unavailable": unavailable,
               "skip_unavailable": bool((run_info.get("config") or {}).get("skip_unavailable")),
               "ambiguous_high": AMBIGUOUS_HIGH}
    if expectations is not None:
        summary["expectations"] = {"path": expectations.path, "entries": len(expectations)}
    return summary


# A row whose worst example gave no picture: it crashed, timed out or the harness failed.
UNMEASURED = ("crash", "timeout", "error")


def shown_worst(row: dict) -> dict:
    """A row's worst metrics as the table and the matrix show them: none for an unmeasured row
    (its passing examples' SSIM 1.0000 and 0 bad pixels would say the opposite of its status)."""
    return {} if row.get("actual_status", row["status"]) in UNMEASURED else (row.get("worst") or {})


def exits_unexpected(summary: dict) -> bool:
    """Exit code 1: an unexpected row, or a column that could not start (unless the run was
    told --skip-unavailable: a backend or driver the user asked for and did not get is not green)."""
    unavailable = summary.get("unavailable") or []
    return bool(summary.get("unexpected")) or bool(unavailable and not summary.get("skip_unavailable"))


def write_json_atomic(path: Path, data):
    """Write via a temporary file and rename, so a reader never sees half a file."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=False, allow_nan=False, default=_plain) + "\n",
                   encoding="utf-8")
    os.replace(tmp, path)
