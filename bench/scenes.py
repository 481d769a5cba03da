"""The benchmark scenes: overlapping lit triangles of every shading mode, perspective camera."""
from __future__ import annotations

import math

import numpy as np

from conformance.contract import geometry as g
from conformance.contract.scene import Draw, Light, Material, Mesh, Pass, Scene, Target

SPREAD = 0.4          # world-space size of a triangle in the scenes (128²/64 … 1024²/20,000)


def scene(size: int, triangles: int, seed: int = 1, spread: float = SPREAD) -> Scene:
    """`triangles` triangles (rounded down to a multiple of 4, at least 4) around z = 3.

    With the default spread a triangle covers about the same share of the target at any
    triangle count, so depth complexity grows with the count (the issue's scenes);
    `constant_depth` gives the spread that keeps it near that of 64 triangles.
    """
    rng = np.random.default_rng(seed)
    shadings = ("unlit", "flat", "gouraud", "phong")
    draws = []
    for shading in shadings:
        count = max(1, triangles // len(shadings))
        centre = rng.uniform(-1.5, 1.5, (count, 1, 3))
        centre[..., 2] = rng.uniform(2.0, 4.0, (count, 1))
        pos = (centre + rng.normal(scale=spread, size=(count, 3, 3))).reshape(-1, 3)
        nrm = rng.normal(size=pos.shape)
        col = rng.uniform(0.2, 1.0, (pos.shape[0], 4))
        col[:, 3] = 1.0
        draws.append(Draw(mesh=Mesh(positions=pos, normals=nrm, colors=col), shading=shading,
                          material=Material(ks=0.5)))
    lights = (Light(direction=(0.3, -0.5, 1.0)), Light(type="point", position=(1, 1, 0)))
    return Scene(target=Target(size, size),
                 passes=(Pass(projection=g.perspective(1.0, 1.0, 0.5, 10.0), draws=tuple(draws), lights=lights),))


def constant_depth(triangles: int) -> float:
    """The spread at which `triangles` triangles cover the view about as often as 64 do."""
    return SPREAD * min(1.0, math.sqrt(64.0 / max(triangles, 1)))


def covered_samples(sc: Scene) -> float:
    """Samples inside the scene's triangles after clipping (Σ snapped areas, before any depth
    test): the fragments a renderer without early depth rejection shades. One count per scene,
    so rates of different renderers on it compare as their times do. The numba backend reports it
    in Frame.info["covered_samples"] (its own setup's areas, as it rasterises them)."""
    from backends.numba_backend.backend import NumbaBackend
    info = NumbaBackend(warm_up=False).render(sc).info
    if "covered_samples" not in info:
        raise RuntimeError("the numba backend no longer reports Frame.info['covered_samples'], "
                           "the figure bench/ divides by")
    return float(info["covered_samples"])
