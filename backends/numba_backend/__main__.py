"""Time the numba backend: `python -m backends.numba_backend [--size 64] [--triangles 50]`.

Prints the constructor's time (the kernels' compile, or their load from numba's on-disk
cache) and the median render time of a perspective scene of lit, overlapping triangles.
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def _scene(size, triangles, seed=1):
    from conformance.scene import Draw, Light, Material, Mesh, Pass, Scene, Target
    rng = np.random.default_rng(seed)
    proj = np.zeros((4, 4))
    n, f = 0.5, 10.0
    proj[0, 0] = proj[1, 1] = 1.0
    proj[2, 2] = f / (n - f)
    proj[2, 3] = -1.0
    proj[3, 2] = n * f / (n - f)
    draws = []
    shadings = ("unlit", "flat", "gouraud", "phong")
    per = max(1, triangles // len(shadings))
    for k, shading in enumerate(shadings):
        count = per if k < len(shadings) - 1 else max(1, triangles - per * (len(shadings) - 1))
        centre = rng.uniform(-1.5, 1.5, (count, 1, 3))
        centre[..., 2] = rng.uniform(-4.0, -2.0, (count, 1))
        pos = (centre + rng.normal(scale=0.4, size=(count, 3, 3))).reshape(-1, 3)
        nrm = rng.normal(size=pos.shape)
        col = rng.uniform(0, 1, (pos.shape[0], 4))
        draws.append(Draw(mesh=Mesh(positions=pos, normals=nrm, colors=col), shading=shading,
                          material=Material(ks=0.5)))
    lights = (Light(direction=(0.3, -0.5, -1.0)), Light(type="point", position=(1, 1, 0)))
    return Scene(target=Target(size, size),
                 passes=(Pass(projection=proj, draws=tuple(draws), lights=lights),))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--triangles", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=200)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    from backends.numba_backend import NumbaBackend
    backend = NumbaBackend()
    t1 = time.perf_counter()
    sc = _scene(args.size, args.triangles)
    backend.render(sc)
    times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        frame = backend.render(sc)
        times.append(time.perf_counter() - t)
    print(f"import + construct (compile or cache load): {t1 - t0:.3f} s")
    print(f"{args.size}x{args.size}, {args.triangles} triangles "
          f"({frame.info['triangles_rasterized']} after clipping): "
          f"median {np.median(times) * 1e3:.3f} ms, min {min(times) * 1e3:.3f} ms "
          f"over {args.repeat} renders")


if __name__ == "__main__":
    main()
