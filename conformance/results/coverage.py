"""What a feature's strategy drew: the scene parameters of its generated examples and their values.

A strategy that never varies a parameter (a light that is always in front, a stencil reference
that is never 0 or 255) tests nothing about it, and no pass/fail row shows that. Each example's
record carries `params` (parameters(scene): every scalar field of the scene by its path, list
indices collapsed, plus the triangles of each pass); a row's `coverage` (summarize) is what the
generated examples of its cell drew, shown on the feature page and in summary.json
(docs/results.md).
"""
from __future__ import annotations

import json

# geometry and bookkeeping, not parameters a feature's section names
SKIP = frozenset({"mesh", "model", "view", "projection", "meta", "format", "texels", "data", "levels"})
MAX_VALUES = 16          # distinct values kept per path (per record and per row)


def _walk(node, path, out):
    if isinstance(node, dict):
        for key, value in node.items():
            if key not in SKIP:
                _walk(value, f"{path}.{key}" if path else key, out)
    elif isinstance(node, list):
        if node and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in node):
            return                                    # a vector or matrix: geometry, not a parameter
        for value in node:
            _walk(value, path, out)
    elif node is not None:
        values = out.setdefault(path, [])
        if node not in values and len(values) < MAX_VALUES:
            values.append(node)


def parameters(scene) -> dict:
    """{path: [distinct values]} of the scene's scalar fields, e.g. passes.draws.state.fog.start."""
    out: dict = {}
    _walk(json.loads(scene.to_json()), "", out)
    out["triangles_per_pass"] = sorted({sum(d.mesh.triangle_count for d in p.draws) for p in scene.passes})
    return out


def _key(value):
    return (0, value, "") if isinstance(value, (int, float)) and not isinstance(value, bool) else (1, 0, str(value))


def summarize(records: list) -> dict:
    """{path: {"distinct": n, "values": [...], "min": x, "max": y}} over the generated examples
    (min and max where the values are numbers); {} where none was generated."""
    seen: dict = {}
    for r in records:
        if r.get("phase") == "generated":
            for path, values in (r.get("params") or {}).items():
                kept = seen.setdefault(path, [])
                kept.extend(v for v in values if v not in kept)
    coverage = {}
    for path in sorted(seen):
        values = sorted(seen[path], key=_key)
        shown = values if len(values) <= MAX_VALUES else values[:MAX_VALUES - 1] + values[-1:]   # the largest too
        entry = {"distinct": len(values), "values": shown}
        numbers = [v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if numbers:
            entry["min"], entry["max"] = min(numbers), max(numbers)
        coverage[path] = entry
    return coverage
