"""The whole suite's throughput: judged examples per second per backend, and its JAX
compilations, from a real `conformance run` (a subprocess, as a user runs it) with an empty
expectation store of its own, so every reference is rendered (what a first run pays)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run_suite(backend: str, features: str, examples: int, size: int = 64, extra=()) -> dict:
    """One `conformance run` of `backend`; examples per second over its wall time, and where
    the time went (sums of the records' backend, reference and judge seconds)."""
    with tempfile.TemporaryDirectory(prefix="bench-suite-") as tmp:
        out = Path(tmp) / "run"
        cmd = [sys.executable, "-m", "conformance", "run", "--backend", backend, "--features", features,
               "--examples", str(examples), "--size", str(size), "--out", str(out), "--quiet", *extra]
        env = dict(os.environ, CONFORMANCE_EXPECTATION_CACHE=str(Path(tmp) / "expectations"))
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
        wall = time.perf_counter() - t0
        if proc.returncode not in (0, 1):           # 1: some row did not conform, still a run
            return {"backend": backend, "error": (proc.stderr or proc.stdout).strip()[-500:]}
        records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines() if line]
        run = json.loads((out / "run.json").read_text())
    judged = [r for r in records if r["status"] not in ("unsupported", "skip")]
    spent = {k: sum(r.get("timings", {}).get(k, 0.0) for r in judged) for k in ("backend_s", "reference_s", "judge_s")}
    return {"backend": backend, "features": features, "examples": len(judged), "wall_s": wall,
            "examples_per_s": len(judged) / wall if wall else None, "exit_code": proc.returncode,
            "jax_compilations": run.get("reference", {}).get("compilations"),
            "run_duration_s": run.get("duration_s"), **spent}
