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
import threading
import time
from pathlib import Path

from conformance.harness import merge
from conformance.results import schema


# `run` options the parent keeps: where the merged run goes and how it is split, reported and
# mapped (the merge applies --expectations, the parent writes --write-expectations). Every other
# option is passed on to each shard as the user gave it, so an option added to the parser reaches
# the shards without anyone remembering it here (tests/test_parallel.py checks both lists).
PARENT_ONLY = ("jobs", "shard", "resume", "out", "overwrite", "quiet", "expectations", "write_expectations")


def passed_on(args) -> list:
    """The command-line words that give a shard every setting of `args` but the PARENT_ONLY ones."""
    from conformance.harness.cli import run_options
    words = []
    for action in run_options():
        value = getattr(args, action.dest)
        if action.dest in PARENT_ONLY or value is None or value is False:
            continue
        flag = action.option_strings[-1]
        words += [flag] if value is True else [flag, str(value)]
    return words


def shard_argv(args, index: int, jobs: int, out: Path) -> list:
    """The `conformance run` command of one shard: the run's own settings, quiet."""
    return [sys.executable, "-m", "conformance", "run", *passed_on(args),
            "--shard", f"{index}/{jobs}", "--out", str(out), "--quiet"]


POLL_S = 1.0      # how often the parent reads its shards' folders for the progress line


def shard_progress(dirs: list, plan: list) -> tuple:
    """(cells done, examples recorded, what each job runs now) from the shards' folders as they
    are written (cells.jsonl and results.jsonl are appended a whole line at a time). plan: each
    shard's cell labels in the order it runs them (runner.cells)."""
    done, examples, running = 0, 0, []
    for i, (folder, labels) in enumerate(zip(dirs, plan), 1):
        finished = len(schema.read_done_cells(folder))
        done += finished
        results = Path(folder) / schema.RESULTS
        if results.is_file():
            with open(results, "rb") as fh:
                examples += sum(chunk.count(b"\n") for chunk in iter(lambda: fh.read(1 << 20), b""))
        running.append(f"job {i}: {labels[finished] if finished < len(labels) else 'done'}")
    return done, examples, " | ".join(running)


def _wait(procs: list, dirs: list, plan: list, progress) -> list:
    """Wait for every shard, showing their progress; returns (exit code, stderr) per shard."""
    errors = [[] for _ in procs]
    readers = [threading.Thread(target=lambda p=p, e=e: e.append(p.stderr.read()), daemon=True)
               for p, e in zip(procs, errors)]
    for reader in readers:
        reader.start()
    while any(p.poll() is None for p in procs):
        if progress is not None:
            progress.update(*shard_progress(dirs, plan))
        time.sleep(POLL_S)
    for reader in readers:
        reader.join()
    if progress is not None:
        progress.update(*shard_progress(dirs, plan))
    return [(p.returncode, "".join(e)) for p, e in zip(procs, errors)]


def run_jobs(args, out: Path, jobs: int, expectations=None, plan=None) -> dict:
    """Run the shards side by side, merge them into `out`; returns the merged summary. plan: each
    shard's cell labels (for the progress line; None shows none)."""
    from conformance.harness.runner import Progress
    started = time.time()
    scratch = out.parent / f".{out.name}.jobs"
    shutil.rmtree(scratch, ignore_errors=True)
    dirs = [scratch / f"shard-{i}" for i in range(1, jobs + 1)]
    procs = [subprocess.Popen(shard_argv(args, i, jobs, d), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True) for i, d in enumerate(dirs, 1)]
    progress = Progress(sum(map(len, plan)), True) if plan is not None and not args.quiet else None
    failed = []
    try:
        for i, (code, err) in enumerate(_wait(procs, dirs, plan or [[] for _ in procs], progress), 1):
            if code not in (0, 1):          # 1: unexpected results, still a run
                failed.append(f"job {i}/{jobs} exited with {code}: {err.strip()[-400:]}")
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
