"""Renderers on the same scenes in the same run, as ratios: numba vs llvmpipe and softpipe.

    python -m bench.renderers [--size 64] [--triangles 50] [--repeat 100] [--no-reference]

Each backend renders in its own worker process, exactly as in a conformance run, started once
for all the scenes; the time is the backend's own render() time as its frame reports it (no
IPC, no scene parsing; the worker's time where a backend reports none), the median over the
repeats after one warm-up render. llvmpipe and numba get the same thread count
(LP_NUM_THREADS, NUMBA_NUM_THREADS), set before the workers start.
"""
from __future__ import annotations

import argparse
import os
import statistics
import time

from conformance.contract.precision import Precision
from conformance.harness.worker import BackendWorker, WorkerUnavailable

from .scenes import scene

COLUMNS = (("numba", "numba", {}), ("llvmpipe", "moderngl", {"driver": "llvmpipe"}),
           ("softpipe", "moderngl", {"driver": "softpipe"}))


def set_threads(threads: int) -> None:
    """The same thread count for every renderer (read by the workers when they start)."""
    os.environ["NUMBA_NUM_THREADS"] = str(threads)
    os.environ["LP_NUM_THREADS"] = str(threads)


def render_seconds(outcome) -> float:
    """The backend's own time for one render: numba's info.seconds.total, moderngl's
    info.render_ms, else the worker's time (which also parses the scene)."""
    info = getattr(outcome.frame, "info", None) or {}
    if isinstance(info.get("seconds"), dict) and "total" in info["seconds"]:
        return float(info["seconds"]["total"])
    if "render_ms" in info:
        return float(info["render_ms"]) / 1e3
    return outcome.seconds


def _median_time(render, repeat: int, budget_s: float) -> float:
    """Median of up to `repeat` renders (at least one), stopping once budget_s is spent."""
    times, spent = [], 0.0
    while len(times) < repeat and (not times or spent < budget_s):
        seconds = render()
        times.append(seconds)
        spent += seconds
    return statistics.median(times)


def time_columns(scenes: list, repeat: int, budget_s: float, columns=COLUMNS,
                 skip=lambda label, sc: False) -> dict:
    """{label: {"renderer": str, "seconds": [per scene or None], "unavailable": str}}."""
    out = {}
    for label, spec, options in columns:
        worker = BackendWorker(spec, options, timeout_s=600)
        try:
            worker.start()
        except WorkerUnavailable as exc:
            out[label] = {"renderer": None, "unavailable": str(exc), "seconds": [None] * len(scenes)}
            continue
        seconds = []
        try:
            for sc in scenes:
                if skip(label, sc):
                    seconds.append(None)
                    continue
                first = worker.render(sc)
                if first.kind != "ok":
                    raise RuntimeError(f"{label}: {first.kind}: {first.detail}")
                seconds.append(_median_time(lambda: render_seconds(worker.render(sc)), repeat, budget_s))
        finally:
            worker.close()
        out[label] = {"renderer": worker.hello.describe.get("renderer", spec), "unavailable": "",
                      "seconds": seconds}
    return out


def time_reference(sc, repeat: int, budget_s: float) -> float:
    """Warm time of the reference (in this process: it is what a run uses), after one render."""
    import reference

    def once():
        t0 = time.perf_counter()
        reference.render(sc, Precision())
        return time.perf_counter() - t0
    once()
    return _median_time(once, repeat, budget_s)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--triangles", type=int, default=50)
    ap.add_argument("--repeat", type=int, default=100)
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--no-reference", action="store_true", help="leave the reference out (minutes on big scenes)")
    args = ap.parse_args(argv)
    set_threads(args.threads)
    sc = scene(args.size, args.triangles)
    timings = {}
    for label, col in time_columns([sc], args.repeat, 10.0).items():
        seconds = col["seconds"][0]
        timings[label] = seconds
        what = (f"unavailable: {col['unavailable']}" if seconds is None
                else f"{seconds * 1e3:8.3f} ms  ({col['renderer']})")
        print(f"{label:10} {what}")
    if not args.no_reference:
        timings["reference"] = time_reference(sc, max(3, args.repeat // 20), 30.0)
        print(f"{'reference':10} {timings['reference'] * 1e3:8.3f} ms  (float64 JAX, with candidates and sensitivity)")
    base = timings["numba"]
    if base:
        print(f"\n{args.size}x{args.size}, {args.triangles} triangles; time relative to numba (same run):")
        for label, seconds in timings.items():
            if seconds is not None:
                print(f"  {label:10} {seconds / base:8.2f}x")


if __name__ == "__main__":
    main()
