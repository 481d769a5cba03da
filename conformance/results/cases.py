"""Case-level results: every directed case, the generated search and the bias verdict of a cell
is its own result row, with a stable id `FEATURE/CASE` (docs/results.md, "Cases").

A feature × column cell runs its directed cases (each one scene, named in the catalogue), then the
hypothesis search (its generated examples and the shrunk one), and over all of them the cell's
bias verdict. Each of these is a case: `raster.coverage/shared_diagonal_through_pixel_centres`,
`raster.coverage/search`, `raster.coverage/bias`. The feature row's status is the worst of its
cases' (schema.summarize_row computes it from the same records, so the two always agree).

A record names its case in `case`; a record written before cases existed is placed by its phase
(a directed record by its name, a generated or minimal one in the search), so older folders read
the same way.
"""
from __future__ import annotations

from conformance.results import schema

SEARCH = "search"       # the generated examples of a cell and their shrunk minimal one
BIAS = "bias"           # the cell's bias verdict over all its examples (docs/policy.md, "Bias")
CASE_KEYS = ("case", "feature", "name", "backend", "driver", "status")


def case_id(feature: str, name: str) -> str:
    return f"{feature}/{name}"


def split(case: str) -> tuple:
    """'raster.coverage/search' -> ('raster.coverage', 'search')."""
    feature, _, name = case.partition("/")
    return feature, name


def record_case(record: dict) -> str:
    """The case name of one example record."""
    name = record.get("case")
    if isinstance(name, str) and name:
        return name
    return record.get("name", "") if record.get("phase") == "directed" else SEARCH


def case_key(row: dict) -> tuple:
    """(feature, backend, driver): the feature row a case row belongs to."""
    return row["feature"], row["backend"], row["driver"]


def summarize_case(records: list) -> dict:
    """One case row from the records of one case of one cell (the same fields a feature row
    uses for its status, reason and minimal scene, computed the same way)."""
    row = schema.summarize_row(records, with_bias=False)   # the bias verdict is a case of its own
    name = record_case(records[0])
    return {"case": case_id(row["feature"], name), "feature": row["feature"], "name": name,
            "backend": row["backend"], "driver": row["driver"], "status": row["status"],
            "examples": row["examples"], "counts": row["counts"], "reason": row["reason"],
            "minimal_scene": row["minimal_scene"], "replay": row["replay"], "profiles": row["profiles"]}


def bias_case(records: list) -> dict | None:
    """The cell's bias verdict as a case row, or None where no example recorded the sums."""
    bias = schema.cell_bias(records)
    if not bias or bias.get("status") is None:
        return None
    row = schema.summarize_row(records) if bias["status"] == "fail" else None
    first = records[0]
    return {"case": case_id(first["feature"], BIAS), "feature": first["feature"], "name": BIAS,
            "backend": first["backend"], "driver": first["driver"], "status": bias["status"],
            "examples": bias["examples"], "counts": {bias["status"]: 1},
            "reason": (f"{bias['reason']} over {bias['examples']} examples" if bias["status"] == "fail"
                       else f"mean signed error within its bound over {bias['examples']} examples"),
            "minimal_scene": row["minimal_scene"] if row else None, "replay": row["replay"] if row else None}


def summarize_cases(records: list) -> list:
    """Every case row of a folder's records: per cell, its cases in the order they ran, then bias."""
    cells: dict = {}
    for r in records:
        cells.setdefault(schema.row_key(r), {}).setdefault(record_case(r), []).append(r)
    rows = []
    for by_case in cells.values():
        rows += [summarize_case(rs) for rs in by_case.values()]
        everything = [r for rs in by_case.values() for r in rs]
        bias = bias_case(everything)
        if bias is not None:
            rows.append(bias)
    return rows


def by_cell(case_rows: list) -> dict:
    """{(feature, backend, driver): [case row, ...]} in order."""
    out: dict = {}
    for row in case_rows:
        out.setdefault(case_key(row), []).append(row)
    return out
