"""The committed sample the reference's exactness test compares against (issue 20: "the
Expectation of every directed scene is unchanged").

Every directed case of the texture family, the advanced family's scenes that sample textures
(environment maps, height-texture bump maps, the lecture's program) and a handful of core and
fragment cases, rendered at 32² under numba's declared precision (the `exact` profile). For
each case the file keeps a summary of every Expectation field (sums, which catch any change),
and for the cases in FULL the arrays themselves: colour and candidates as 8-bit codes,
tolerance, exact colour, sensitivity and depth in float64.

    PYTHONPATH=$PWD python -m tests.exactness_sample      # rewrite tests/data/exactness_sample.npz
    PYTHONPATH=$PWD python -m tests.exactness_sample --update CASE ...   # re-render these only

(The committed file was written by main's reference before issue 19 moved texturing into the
kernel: `git archive <commit> reference | tar -x -C DIR`, then PYTHONPATH=DIR:$PWD.)

Regenerate only where a change of the Expectation is shown to correct the old one (say so in
the commit).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from conformance import features
from conformance.contract.precision import Precision

SIZE = 32
PATH = Path(__file__).parent / "data" / "exactness_sample.npz"
FAMILY_FEATURES = ("texture.", "envmap.", "shader.")
TEXTURED_CASES = {"bump.map": ("plane_height_texture", "torus_height_texture")}
PLAIN_CASES = {"mesh.triangles": 2, "raster.interpolation": 2, "shade.phong": 2, "fog.linear": 2,
               "alpha.test": 2, "blend.alpha": 2, "stencil.ops": 1, "aa.supersample": 1,
               "accum.motion_blur": 1, "bump.map": 1}
# cases whose arrays are kept in full (the others by their sums): every texture case and these
FULL_PREFIX = "texture."
FULL = ("texture.anisotropic/checker_floor_x16", "texture.sat/checker_floor_repeat",
        "texture.volume/oblique_slice_linear", "texture.ripmap/checker_floor_mip_linear",
        "texture.mipmap/checker_floor_linear_mip_linear", "texture.combine/light_map",
        "texture.wrap/mirror_clamp_linear", "texture.procedural/sine_eye_space",
        "envmap.cube/mirror_ball", "shader.seed_program/lecture_program_flat_quad",
        "bump.map/plane_height_texture", "fog.linear/ramp_start_0.2_end_0.8")
FIELDS = ("color", "color_candidates", "color_tolerance", "ambiguous", "color_exact",
          "color_sensitivity", "depth", "depth_candidates", "depth_tolerance", "stencil")

# numba's declared precision (backends/numba_backend: texture lookups float32 end to end)
PRECISION = Precision(subpixel_bits=8, vertex_mantissa_bits=24, color_bits=8, shading_ulps=1.0,
                      depth_ulps=4.0, derivative="quad", lod_bits=12, uv_subtexel_bits=12,
                      filter_weight_bits=12)


def cases() -> list:
    """(case id, Scene) of the sample, in catalogue order."""
    out = []
    for f in features.all_features():
        directed = f.directed(SIZE)
        if f.id.startswith(FAMILY_FEATURES):
            chosen = directed
        else:
            chosen = [c for c in directed if c[0] in TEXTURED_CASES.get(f.id, ())]
            chosen += [c for c in directed[:PLAIN_CASES.get(f.id, 0)] if c not in chosen]
        out += [(f"{f.id}/{name}", scene) for name, scene in chosen]
    return out


def is_full(case: str) -> bool:
    return case in FULL or case.startswith(FULL_PREFIX)


def summary(expectation) -> np.ndarray:
    """One row per field: sum, sum of squares and sum of |x|·(index mod 7 + 1) (NaN: absent)."""
    rows = []
    for name in FIELDS:
        a = getattr(expectation, name)
        if a is None:
            rows.append([np.nan] * 3)
            continue
        a = np.asarray(a, dtype=np.float64).ravel()
        w = (np.arange(a.size) % 7 + 1.0)
        rows.append([a.sum(), (a * a).sum(), (np.abs(a) * w).sum()])
    return np.array(rows)


def arrays(case: str, expectation) -> dict:
    """The full arrays of one case, keyed `case|field` (colours as 8-bit codes where exact)."""
    out = {}
    for name in FIELDS:
        a = getattr(expectation, name)
        if a is None:
            continue
        a = np.asarray(a)
        if name in ("color", "color_candidates") and expectation.color_step:
            codes = np.rint(a * 255.0)
            assert np.array_equal(codes / 255.0, a)
            a = codes.astype(np.uint8)
        out[f"{case}|{name}"] = a
    return out


def update(names: list) -> int:
    """Re-render only `names` with the current reference and replace their entries (for a change
    shown to correct the old Expectation; the commit says why)."""
    from reference import render
    old = dict(np.load(PATH))
    known = [str(n) for n in old["names"]]
    chosen = dict(cases())
    for case in names:
        exp = render(chosen[case], PRECISION)
        old["sums"][known.index(case)] = summary(exp)
        if is_full(case):
            old.update(arrays(case, exp))
        print("updated", case)
    np.savez_compressed(PATH, **old)
    return 0


def main() -> int:
    if sys.argv[1:2] == ["--update"]:
        return update(sys.argv[2:])
    from reference import render
    data, times = {}, {}
    names, sums = [], []
    for case, scene in cases():
        render(scene, PRECISION)                          # warm: compile first
        t0 = time.perf_counter()
        exp = render(scene, PRECISION)
        times[case] = time.perf_counter() - t0
        print(f"{times[case]:8.3f} s  {case}", flush=True)
        names.append(case)
        sums.append(summary(exp))
        if is_full(case):
            data.update(arrays(case, exp))
    missing = set(FULL) - set(names)
    if missing:
        raise SystemExit(f"FULL names unknown cases: {sorted(missing)}")
    np.savez_compressed(PATH, names=np.array(names), sums=np.array(sums), **data)
    print(f"wrote {PATH} ({PATH.stat().st_size / 1e6:.2f} MB), {sum(times.values()):.1f} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
