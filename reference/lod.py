"""Level-of-detail selection (docs/spec.md, "Level of detail"): the reference applies the rule
itself, in float64, and reports the level each LoD draw took (Expectation.info["lod_levels"]);
every backend applies it on its own, and the judge compares the levels as well as the image.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from conformance.contract.scene import Scene

from . import transform


def _metric_level(scene: Scene, pas, draw) -> int:
    """The level the rule alone picks: thresholds exceeded by the distance, or not reached by
    the projected radius."""
    lod = draw.lod
    world_view = transform.world_matrix(scene, draw) @ np.asarray(pas.view, dtype=np.float64)
    c = np.append(np.asarray(lod.center, dtype=np.float64), 1.0) @ world_view
    if lod.rule == "distance":
        d = float(np.linalg.norm(c[:3] / c[3])) if c[3] != 0 else float("inf")
        return sum(1 for t in lod.thresholds if d > t)
    w = float((c @ np.asarray(pas.projection, dtype=np.float64))[3])
    size = (lod.radius * abs(float(pas.projection[1][1])) * scene.target.height / (2.0 * w)
            if w > 0 else 0.0)
    return sum(1 for t in lod.thresholds if size < t)


def resolve(scene: Scene):
    """(the scene with every LoD draw's mesh replaced by its selected level, [levels in order]).

    With a budget, LoD draws are visited in submission order; each takes the finest level at
    or beyond its rule's that fits the triangles the budget has left after the non-LoD draws
    and the LoD draws before it, or its coarsest level when none fits.
    """
    draws = [(pi, di, d) for pi, p in enumerate(scene.passes) for di, d in enumerate(p.draws)]
    if not any(d.lod is not None for _, _, d in draws):
        return scene, []
    left = None
    if scene.lod_budget is not None:
        left = scene.lod_budget - sum(d.mesh.triangle_count for _, _, d in draws if d.lod is None)
    chosen, levels = {}, []
    for pi, di, d in draws:
        if d.lod is None:
            continue
        meshes = (d.mesh,) + tuple(d.lod.levels)
        level = _metric_level(scene, scene.passes[pi], d)
        if left is not None:
            fits = [k for k in range(level, len(meshes)) if meshes[k].triangle_count <= left]
            level = fits[0] if fits else len(meshes) - 1
            left -= meshes[level].triangle_count
        levels.append(level)
        chosen[(pi, di)] = replace(d, mesh=meshes[level], lod=None)
    passes = tuple(replace(p, draws=tuple(chosen.get((pi, di), d) for di, d in enumerate(p.draws)))
                   for pi, p in enumerate(scene.passes))
    return replace(scene, passes=passes, lod_budget=None), levels
