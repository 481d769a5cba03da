"""Issue 20's goals, each measured in this run and said met or not: the reference's warm time
against llvmpipe's on the same scenes (same run), the slowest 64² directed texture scene, and the
whole catalogue's wall time at 64² and 256² with an empty expectation store.

The catalogue runs are real `conformance run`s (bench/suite.py), minutes each; `--quick` leaves
them out and says so.
"""
from __future__ import annotations

import os
import time

from .renderers import COLUMNS, time_columns, time_reference
from .scenes import scene
from .suite import run_suite

# (what, limit) — ratios to llvmpipe are same-run; seconds are wall time on this machine
RATIO_GOALS = (((128, 64), 15.0), ((512, 2000), 60.0))
TEXTURE_GOAL_S = 0.5
QUICK_TEXTURE_CASES = ("texture.bilinear/magnify_2x2",)   # --quick: one cheap scene (a smoke test); the full run times all
CATALOGUE_GOALS = ((64, 150.0), (256, 15 * 60.0))


def _met(value, limit) -> str:
    return "not measured" if value is None else ("met" if value <= limit else "NOT met")


def reference_ratios(goals, repeat: int, budget_s: float) -> list:
    """Warm reference time over llvmpipe's for the issue's lit scenes."""
    scenes = [scene(size, tris) for (size, tris), _ in goals]
    llvm = time_columns(scenes, repeat, budget_s, columns=[c for c in COLUMNS if c[0] == "llvmpipe"])["llvmpipe"]
    out = []
    for sc, ((size, tris), limit), gl_s in zip(scenes, goals, llvm["seconds"]):
        ref_s = time_reference(sc, repeat, budget_s)
        ratio = ref_s / gl_s if gl_s else None
        out.append({"goal": f"reference, warm, {size}²/{tris} lit triangles ≤ {limit:g}× llvmpipe",
                    "reference_s": ref_s, "llvmpipe_s": gl_s, "value": ratio, "limit": limit,
                    "unit": "×", "met": _met(ratio, limit)})
    return out


def texture_scenes(size: int = 64, only=None) -> dict:
    """The warm reference time of every directed texture case (or those named in `only`) at
    size² (numba's declared precision, as a run judging numba would use), the slowest first."""
    import reference
    from backends.numba_backend.backend import NumbaBackend
    from conformance import features
    precision = NumbaBackend().precision()
    times = {}
    for f in features.all_features():
        if f.family != "texture":
            continue
        for name, sc in f.directed(size):
            if only is not None and f"{f.id}/{name}" not in only:
                continue
            reference.render(sc, precision)                  # compile (or load) first
            t0 = time.perf_counter()
            reference.render(sc, precision)
            times[f"{f.id}/{name}"] = time.perf_counter() - t0
    worst = max(times, key=times.get)
    return {"goal": f"reference, warm, any {size}² directed texture scene ≤ {TEXTURE_GOAL_S} s",
            "value": times[worst], "worst_case": worst, "limit": TEXTURE_GOAL_S, "unit": "s",
            "met": _met(times[worst], TEXTURE_GOAL_S), "cases": len(times),
            "slowest": sorted(times.items(), key=lambda kv: -kv[1])[:5]}


def catalogue(sizes=None) -> list:
    """`conformance run --backend numba,moderngl --features '*' --examples 25 --size S --jobs N`
    (N = this machine's cores, as a user of a whole-catalogue run would), empty expectation store,
    for each goal's size (or only `sizes`)."""
    out = []
    for size, limit in CATALOGUE_GOALS:
        if sizes is not None and size not in sizes:
            continue
        r = run_suite("numba,moderngl", "*", 25, size=size, extra=("--jobs", str(os.cpu_count() or 1)))
        wall = r.get("wall_s")
        out.append({"goal": f"whole catalogue × numba + moderngl/llvmpipe × 25 examples at {size}², "
                            f"empty expectation store ≤ {limit:g} s", "value": wall, "limit": limit, "unit": "s",
                    "met": _met(wall, limit), "run": r})
    return out


def measure(quick: bool, repeat: int, budget_s: float, catalogue_sizes=None) -> dict:
    """Every goal; --quick measures the first ratio and one cheap texture scene only (its figure is
    no answer to the goal, which is about the slowest scene: the full run measures every one)."""
    return {"ratios": reference_ratios(RATIO_GOALS[:1] if quick else RATIO_GOALS, repeat, budget_s),
            "texture": texture_scenes(only=QUICK_TEXTURE_CASES if quick else None),
            "catalogue": [] if quick else catalogue(catalogue_sizes), "quick": quick,
            "catalogue_skipped": [size for size, _ in CATALOGUE_GOALS
                                  if not quick and catalogue_sizes is not None and size not in catalogue_sizes]}


def print_goals(res: dict) -> None:
    print("\nGoals (issue 20; this machine, this run)")
    rows = res["ratios"] + [res["texture"]] + res["catalogue"]
    for g in rows:
        value = "-" if g["value"] is None else (f"{g['value']:.2f}×" if g["unit"] == "×" else f"{g['value']:.2f} s")
        extra = ""
        if "reference_s" in g:
            extra = f" (reference {g['reference_s'] * 1e3:.1f} ms, llvmpipe {g['llvmpipe_s'] * 1e3:.2f} ms)"
        elif "worst_case" in g:
            extra = f" ({g['worst_case']}, of {g['cases']} cases)"
        elif "run" in g:
            r = g["run"]
            extra = (f" (error: {r['error']})" if "error" in r else
                     f" ({r['examples']} examples; reference {r['reference_s']:.0f} s, judge {r['judge_s']:.0f} s, "
                     f"backends {r['backend_s']:.0f} s summed over workers)")
        print(f"  {g['met']:>12}  {value:>10}  {g['goal']}{extra}")
    for size in res.get("catalogue_skipped", ()):
        print(f"  {'not measured':>12}  {'-':>10}  the whole catalogue at {size}² (left out by --catalogue)")
    if res["quick"]:
        print(f"  {'not measured':>12}  {'-':>10}  with --quick: the 512² ratio, the other texture scenes and "
              f"the whole-catalogue goals (64², 256²)")
