"""`conformance merge`: shard folders from several machines joined into one results folder.

Shards of one run share its settings (seed, examples, size, features, backends); each
holds a disjoint set of feature × column cells. The merged folder is what one unsharded
run would have written: records, artefacts, run information, summary and reports.
"""
from __future__ import annotations

import shutil
from pathlib import Path

from conformance.results import schema
from conformance.results.schema import ARTEFACTS

SHARED_SETTINGS = ("backends", "drivers", "features", "examples", "seed", "size", "shrink", "retries", "profiles",
                   "cases")


class MergeError(ValueError):
    """Folders that cannot be merged; the message names the folder and why."""


def merge(dirs: list, out: Path, expectations=None, run_update: dict | None = None) -> dict:
    """run_update: fields that replace the merged run.json's (`--jobs` gives its wall time)."""
    from conformance.harness.runner import finish
    if out.exists() and any(out.iterdir()):
        raise MergeError(f"--out: {out} is not empty")
    runs, records, seen_cells = [], [], {}
    for folder in dirs:
        run = schema.read_run(folder)
        if not run.get("config"):
            raise MergeError(f"{folder}: not a results folder (no run.json with settings)")
        if runs:
            first = runs[0]["config"]
            for key in SHARED_SETTINGS:
                if run["config"].get(key) != first.get(key):
                    raise MergeError(f"{folder}: {key} is {run['config'].get(key)!r}, but "
                                     f"{dirs[0]} has {first.get(key)!r}: not shards of one run")
        for cell in schema.read_done_cells(folder):
            if cell in seen_cells:
                raise MergeError(f"{folder}: cell {'/'.join(cell)} also in {seen_cells[cell]}")
            seen_cells[cell] = folder
        runs.append(run)
        prefix = str(Path(folder).resolve())
        for record in schema.read_records(folder):
            if record.get("replay"):
                record["replay"] = record["replay"].replace(prefix, str(out.resolve()), 1)
            records.append(record)
    out.mkdir(parents=True, exist_ok=True)
    for folder in dirs:
        if (Path(folder) / ARTEFACTS).is_dir():
            shutil.copytree(Path(folder) / ARTEFACTS, out / ARTEFACTS, dirs_exist_ok=True)
    writer = schema.ResultsWriter(out)
    for record in records:
        writer.append(record)
    writer.close()
    for cell in seen_cells:
        schema.mark_cell_done(out, list(cell))
    schema.write_json_atomic(out / schema.RUN, dict(_merged_run(runs, dirs), **(run_update or {})))
    return finish(out, expectations)


def _merged_run(runs: list, dirs: list) -> dict:
    merged = dict(runs[0])
    columns = {}
    for run in runs:
        for column in run.get("columns", []):
            key = (column["spec"], column["requested_driver"])
            if key not in columns or (not columns[key].get("describe") and column.get("describe")):
                columns[key] = column
    merged["columns"] = list(columns.values())
    merged["config"] = dict(merged["config"], shard=[1, 1])
    merged["shard"] = [1, 1]
    merged["merged_from"] = [{"folder": str(d), "shard": r.get("shard"), "host": r.get("host"),
                              "duration_s": r.get("duration_s")} for d, r in zip(dirs, runs)]
    merged["duration_s"] = sum(r.get("duration_s") or 0 for r in runs)
    merged["started"] = min(r.get("started", "") for r in runs)
    merged["finished"] = max(r.get("finished", "") for r in runs)
    merged["reference"] = {"compilations": sum(r.get("reference", {}).get("compilations", 0) for r in runs)}
    return merged
