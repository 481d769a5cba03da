"""`python -m bench`: renderer rates, the reference's cost curve, the suite's throughput and
start-up, in one run, printed as tables and written as bench.json and bench.png.

    python -m bench [--quick] [--out bench-out] [--threads N] [--only renderers,reference,suite,startup,goals]
                    [--catalogue 64,256|none]

`goals` measures issue 20's targets and says which are met (the whole-catalogue runs, minutes
each, only without --quick).

Numbers from a shared machine are noisy: compare ratios measured in the same run only.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

from . import goals, plot, reference_cost, renderers, startup, suite
from .scenes import SPREAD, constant_depth, covered_samples, scene

FULL = {
    "sizes": [256, 1024, 2048], "triangles": [100, 1000, 10000, 100000],
    # the scenes (default spread: depth complexity grows with the count)
    "named": [(128, 64), (512, 2000), (1024, 20000)],
    "repeat": 5, "budget_s": 3.0,
    "softpipe_max_work": 1024 * 1024 * 1000,     # pixels × triangles beyond which softpipe is skipped
    "reference": [(64, 16), (64, 64), (128, 64), (128, 256), (256, 256), (256, 1000), (512, 2000)],
    "suite": {"features": "core", "examples": 5}, "startup": {"numba": True},
}
QUICK = {
    "sizes": [64], "triangles": [100], "named": [(128, 64)], "repeat": 1, "budget_s": 0.5,
    "softpipe_max_work": 1 << 40,
    "reference": [(32, 4), (32, 16), (64, 16)],
    "suite": {"features": "mesh.triangles", "examples": 1}, "startup": {"numba": False},
}
PARTS = ("renderers", "reference", "suite", "startup", "goals")


def bench_renderers(cfg: dict, threads: int) -> dict:
    specs = [{"size": s, "triangles": n, "spread": constant_depth(n), "set": "grid"}
             for s in cfg["sizes"] for n in cfg["triangles"]]
    specs += [{"size": s, "triangles": n, "spread": SPREAD, "set": "issue"} for s, n in cfg["named"]]
    scenes = [scene(p["size"], p["triangles"], spread=p["spread"]) for p in specs]
    for p, sc in zip(specs, scenes):
        p["fragments"] = covered_samples(sc)
        p["triangles_drawn"] = sc.triangle_count()
    big = {id(sc) for p, sc in zip(specs, scenes) if p["size"] ** 2 * p["triangles"] > cfg["softpipe_max_work"]}
    cols = renderers.time_columns(scenes, cfg["repeat"], cfg["budget_s"],
                                  skip=lambda label, sc: label == "softpipe" and id(sc) in big)
    for i, p in enumerate(specs):
        p["seconds"] = {label: c["seconds"][i] for label, c in cols.items()}
        p["fragments_per_s"] = {k: (p["fragments"] / v if v else None) for k, v in p["seconds"].items()}
        p["triangles_per_s"] = {k: (p["triangles_drawn"] / v if v else None) for k, v in p["seconds"].items()}
        ref = p["seconds"].get("llvmpipe")
        p["rate_vs_llvmpipe"] = {k: (ref / v if v and ref else None) for k, v in p["seconds"].items()}
    return {"threads": threads, "scenes": specs,
            "renderers": {k: {"renderer": c["renderer"], "unavailable": c["unavailable"]} for k, c in cols.items()}}


def print_renderers(res: dict) -> None:
    labels = list(res["renderers"])
    print(f"\nRenderers ({res['threads']} threads each): shaded fragments/s, and each rate as a ratio "
          f"to llvmpipe's (same run)")
    head = f"{'scene':>22} {'fragments':>11} " + " ".join(f"{lab + ' frag/s':>15}" for lab in labels)
    print(head + "  " + " ".join(f"{lab + '/llvm':>13}" for lab in labels if lab != "llvmpipe"))
    for p in res["scenes"]:
        name = f"{p['size']}², {p['triangles']} tris" + (" *" if p["set"] == "issue" else "")
        rates = " ".join(f"{_fmt(p['fragments_per_s'][lab]):>15}" for lab in labels)
        ratios = " ".join(f"{_ratio(p['rate_vs_llvmpipe'][lab]):>13}" for lab in labels if lab != "llvmpipe")
        print(f"{name:>22} {p['fragments']:11.3g} {rates}  {ratios}")
    print("  * the issue's scenes (triangle size fixed, depth complexity grows with the count); the others keep"
          " the depth complexity of 64 triangles")
    print(f"{'scene':>22} " + " ".join(f"{lab + ' tris/s':>15}" for lab in labels))
    for p in res["scenes"]:
        name = f"{p['size']}², {p['triangles']} tris" + (" *" if p["set"] == "issue" else "")
        print(f"{name:>22} " + " ".join(f"{_fmt(p['triangles_per_s'][lab]):>15}" for lab in labels))


def bench_reference(cfg: dict) -> dict:
    points = reference_cost.measure(cfg["reference"], cfg["repeat"], cfg["budget_s"])
    return {"points": points, "fit": reference_cost.fit(points)}


def print_reference(res: dict) -> None:
    print("\nReference (warm, this process): time per scene against pixels × triangles")
    print(f"{'scene':>18} {'pixels×tris':>12} {'time':>10} {'tiles':>6} {'bucket':>7}")
    for p in res["points"]:
        print(f"{p['size']}², {p['triangles']:>5} tris {p['pixels'] * p['triangles']:12.3g} "
              f"{p['seconds'] * 1e3:8.1f} ms {p['tiles']:>6} {p['bucket']:>7}")
    f = res["fit"]
    if f:
        print(f"  fit: t = {1e3 * 2.718281828 ** f['a']:.3g} ms · pixels^{f['b']:.2f} · triangles^{f['c']:.2f}"
              f"  (rms log error {f['rms_log_error']:.2f})")


def bench_suite(cfg: dict) -> dict:
    rows = [suite.run_suite(b, cfg["features"], cfg["examples"]) for b in ("numba", "moderngl")]
    return {"features": cfg["features"], "examples": cfg["examples"], "backends": rows}


def print_suite(res: dict) -> None:
    print(f"\nSuite: conformance run --features {res['features']} --examples {res['examples']}, per backend")
    for r in res["backends"]:
        if "error" in r:
            print(f"  {r['backend']:10} error: {r['error']}")
            continue
        print(f"  {r['backend']:10} {r['examples']:5} examples in {r['wall_s']:6.1f} s = "
              f"{r['examples_per_s']:6.2f} examples/s (backend {r['backend_s']:.1f} s, reference "
              f"{r['reference_s']:.1f} s, judge {r['judge_s']:.1f} s; JAX compilations {r['jax_compilations']})")


def print_startup(res: dict) -> None:
    print("\nStart-up (fresh process; cold = empty compilation cache, warm = the cache the cold one left)")
    for name, r in res.items():
        if "not_measured" in r:
            print(f"  {name:10} not measured with {r['not_measured']} (its cold start compiles every kernel: minutes)")
            continue
        for kind in ("cold", "warm"):
            m = r[kind]
            if "error" in m:
                print(f"  {name:10} {kind}: error: {m['error']}")
                continue
            extra = f", {m['compilations']} JAX compilations" if "compilations" in m else ""
            print(f"  {name:10} {kind}: start {m['start_s']:6.2f} s, first render {m['first_render_s']:6.2f} s{extra}")


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.3g}"


def _ratio(x) -> str:
    return "-" if x is None else f"{x:.2f}×"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny scenes, one repeat: a smoke test")
    ap.add_argument("--out", default="bench-out", help="folder for bench.json and bench.png")
    ap.add_argument("--threads", type=int, default=os.cpu_count(), help="threads for numba and llvmpipe alike")
    ap.add_argument("--only", default=",".join(PARTS), help="comma-separated parts: " + ", ".join(PARTS))
    ap.add_argument("--catalogue", default="64,256", metavar="SIZES",
                    help="target sizes of the whole-catalogue goals, comma-separated, or 'none' (minutes to hours each)")
    args = ap.parse_args(argv)
    parts = [p for p in args.only.split(",") if p]
    bad = [p for p in parts if p not in PARTS]
    if bad:
        print(f"python -m bench: error: --only {','.join(bad)}: not one of {', '.join(PARTS)}", file=sys.stderr)
        return 2
    try:
        sizes = [] if args.catalogue == "none" else [int(x) for x in args.catalogue.split(",") if x]
    except ValueError:
        print(f"python -m bench: error: --catalogue {args.catalogue}: not comma-separated sizes or 'none'", file=sys.stderr)
        return 2
    known = [size for size, _ in goals.CATALOGUE_GOALS]
    if any(size not in known for size in sizes):
        print(f"python -m bench: error: --catalogue {args.catalogue}: the goals are at {', '.join(map(str, known))}",
              file=sys.stderr)
        return 2
    cfg = QUICK if args.quick else FULL
    renderers.set_threads(args.threads)
    started = time.time()
    result = {"quick": args.quick, "machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                                               "python": platform.python_version()},
              "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started))}
    if "renderers" in parts:
        result["renderers"] = bench_renderers(cfg, args.threads)
        print_renderers(result["renderers"])
    if "reference" in parts:
        result["reference"] = bench_reference(cfg)
        print_reference(result["reference"])
    if "suite" in parts:
        result["suite"] = bench_suite(cfg["suite"])
        print_suite(result["suite"])
    if "startup" in parts:
        result["startup"] = startup.measure(**cfg["startup"])
        print_startup(result["startup"])
    if "goals" in parts:
        result["goals"] = goals.measure(args.quick, cfg["repeat"], cfg["budget_s"], sizes)
        goals.print_goals(result["goals"])
    result["duration_s"] = time.time() - started
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(result, indent=1))
    plot.write(result, out / "bench.png")
    print(f"\nwrote {out / 'bench.json'} and {out / 'bench.png'} ({result['duration_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
