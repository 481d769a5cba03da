"""Level-of-detail selection (docs/spec.md, "Level of detail"): the application's CPU work before
its draw calls, as a fixed-function program did it. Written from the spec for this backend."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np


def _metric_level(scene, p, d) -> int:
    lod = d.lod
    w = np.asarray(d.model, dtype=np.float64)
    for m in scene.node_matrices(d):
        w = w @ np.asarray(m, dtype=np.float64)
    c = np.append(np.asarray(lod.center, dtype=np.float64), 1.0) @ w @ np.asarray(p.view, dtype=np.float64)
    if lod.rule == "distance":
        dist = math.hypot(*(c[:3] / c[3])) if c[3] != 0 else math.inf
        return sum(dist > t for t in lod.thresholds)
    wc = float(c @ np.asarray(p.projection, dtype=np.float64)[:, 3])
    size = lod.radius * abs(float(p.projection[1][1])) * scene.target.height / (2.0 * wc) if wc > 0 else 0.0
    return sum(size < t for t in lod.thresholds)


def select(scene):
    """(the scene with each LoD draw's chosen mesh in place, [level per LoD draw in order])."""
    spots = [(i, j) for i, p in enumerate(scene.passes) for j, d in enumerate(p.draws) if d.lod is not None]
    if not spots:
        return scene, []
    budget = scene.lod_budget
    if budget is not None:
        budget -= sum(d.mesh.triangle_count for i, p in enumerate(scene.passes)
                      for j, d in enumerate(p.draws) if (i, j) not in spots)
    chosen, levels = {}, []
    for i, j in spots:
        p, d = scene.passes[i], scene.passes[i].draws[j]
        meshes = (d.mesh, *d.lod.levels)
        level = _metric_level(scene, p, d)
        if budget is not None:
            fits = [k for k in range(level, len(meshes)) if meshes[k].triangle_count <= budget]
            level = fits[0] if fits else len(meshes) - 1
            budget -= meshes[level].triangle_count
        levels.append(level)
        chosen[(i, j)] = replace(d, mesh=meshes[level], lod=None)
    passes = tuple(replace(p, draws=tuple(chosen.get((i, j), d) for j, d in enumerate(p.draws)))
                   for i, p in enumerate(scene.passes))
    return replace(scene, passes=passes, lod_budget=None), levels
