"""Level-of-detail selection for the moderngl backend (docs/spec.md, "Level of detail"): the
CPU work an OpenGL application does before it issues its draw calls, in float64. Written from
the spec, not shared with any other renderer.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np


def _level(scene, pas, draw, wrong_way: bool) -> int:
    lod = draw.lod
    m = np.asarray(draw.model, dtype=np.float64)
    for node in scene.node_matrices(draw):
        m = m @ np.asarray(node, dtype=np.float64)
    eye = np.array([*lod.center, 1.0]) @ (m @ np.asarray(pas.view, dtype=np.float64))
    if lod.rule == "distance":
        value = math.dist(eye[:3] / eye[3], (0.0, 0.0, 0.0)) if eye[3] else math.inf
        passed = [value > t for t in lod.thresholds]
    else:
        w = float(eye @ np.asarray(pas.projection, dtype=np.float64)[:, 3])
        value = lod.radius * abs(pas.projection[1][1]) * scene.target.height / (2.0 * w) if w > 0 else 0.0
        passed = [value < t for t in lod.thresholds]
    return int(sum(p != wrong_way for p in passed))


def resolve(scene, wrong_way: bool = False):
    """(scene drawing each LoD draw's selected mesh, [selected level per LoD draw])."""
    order = [(i, j) for i, p in enumerate(scene.passes) for j, _ in enumerate(p.draws)]
    lod_draws = [(i, j) for i, j in order if scene.passes[i].draws[j].lod is not None]
    if not lod_draws:
        return scene, []
    left = None if scene.lod_budget is None else scene.lod_budget - sum(
        scene.passes[i].draws[j].mesh.triangle_count for i, j in order if (i, j) not in lod_draws)
    picked = {}
    for i, j in lod_draws:
        d = scene.passes[i].draws[j]
        options = (d.mesh,) + d.lod.levels
        k = _level(scene, scene.passes[i], d, wrong_way)
        if left is not None:
            k = next((n for n in range(k, len(options)) if options[n].triangle_count <= left),
                     len(options) - 1)
            left -= options[k].triangle_count
        picked[(i, j)] = k, replace(d, mesh=options[k], lod=None)
    passes = tuple(replace(p, draws=tuple(picked[(i, j)][1] if (i, j) in picked else d
                                          for j, d in enumerate(p.draws)))
                   for i, p in enumerate(scene.passes))
    return replace(scene, passes=passes, lod_budget=None), [picked[x][0] for x in lod_draws]
