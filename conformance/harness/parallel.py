"""`conformance run --jobs N`: the run split into N shard processes on this machine, merged.

Each job is an ordinary `conformance run --shard I/N` in its own process (its own reference
and its own backend workers, started once for all its cells), so the reference, which is
most of a run's time, works on every core; the shards' folders are then merged exactly as
`conformance merge` does and removed. The result equals a one-process run of the same
settings (cells are independent and seeded; see conformance.harness.merge).
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

from conformance.harness import merge


def shard_argv(args, index: int, jobs: int, out: Path) -> list:
    """The `conformance run` command of one shard: the run's own settings, quiet."""
    argv = [sys.executable, "-m", "conformance", "run", "--backend", args.backend,
            "--examples", str(args.examples), "--seed", str(args.seed), "--size", str(args.size),
            "--timeout", str(args.timeout), "--retries", str(args.retries),
            "--shard", f"{index}/{jobs}", "--out", str(out), "--quiet"]
    for flag, value in (("--features", args.features), ("--cases", args.cases)):
        if value is not None:
            argv += [flag, value]
    if args.driver is not None:
        argv += ["--driver", args.driver]
    if args.memory_limit is not None:
        argv += ["--memory-limit", str(args.memory_limit)]
    if args.no_shrink:
        argv.append("--no-shrink")
    if args.skip_unavailable:
        argv.append("--skip-unavailable")
    return argv


def run_jobs(args, out: Path, jobs: int, expectations=None) -> dict:
    """Run the shards side by side, merge them into `out`; returns the merged summary."""
    started = time.time()
    scratch = out.parent / f".{out.name}.jobs"
    shutil.rmtree(scratch, ignore_errors=True)
    dirs = [scratch / f"shard-{i}" for i in range(1, jobs + 1)]
    procs = [subprocess.Popen(shard_argv(args, i, jobs, d), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True) for i, d in enumerate(dirs, 1)]
    failed = []
    try:
        for i, proc in enumerate(procs, 1):
            _, err = proc.communicate()
            if proc.returncode not in (0, 1):          # 1: unexpected results, still a run
                failed.append(f"job {i}/{jobs} exited with {proc.returncode}: {err.strip()[-400:]}")
            elif not args.quiet:
                print(f"job {i}/{jobs} done ({time.time() - started:.0f} s)", file=sys.stderr)
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
    if failed:
        raise RuntimeError("; ".join(failed))
    summary = merge.merge(dirs, out, expectations,
                          run_update={"duration_s": round(time.time() - started, 3), "jobs": jobs,
                                      "argv": sys.argv[1:]})
    shutil.rmtree(scratch, ignore_errors=True)
    return summary
