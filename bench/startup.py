"""Cold and warm start: a fresh process with an empty compilation cache, then the same again
with the cache the first one left (numba's cache=True files, JAX's persistent cache).

Each measurement is a subprocess, so nothing of this process's imports or compiled programs
helps it; the caches live in a temporary folder for the duration.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile

NUMBA = """
import time, json
t0 = time.perf_counter()
from backends.numba_backend.backend import NumbaBackend
from bench.scenes import scene
backend = NumbaBackend()
t1 = time.perf_counter()
backend.render(scene(64, 64))
print(json.dumps({"start_s": t1 - t0, "first_render_s": time.perf_counter() - t1}))
"""

REFERENCE = """
import time, json
t0 = time.perf_counter()
import reference
from conformance.contract.precision import Precision
from bench.scenes import scene
t1 = time.perf_counter()
reference.render(scene(64, 64), Precision())
print(json.dumps({"start_s": t1 - t0, "first_render_s": time.perf_counter() - t1,
                  "compilations": reference.compilation_count()}))
"""


def _run(code: str, env: dict) -> dict:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, **env}, cwd=os.getcwd())
    if proc.returncode != 0:
        return {"error": proc.stderr.strip()[-500:]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def measure(numba: bool = True) -> dict:
    """{"numba": {"cold": …, "warm": …}, "reference": {"cold": …, "warm": …}}; seconds. Without
    `numba` (--quick) numba's entry only says it was not measured: its cold start compiles every
    kernel, a minute and more on two cores, too long for a smoke test."""
    out = {}
    with tempfile.TemporaryDirectory(prefix="bench-start-") as tmp:
        for name, code, env in (("numba", NUMBA, {"NUMBA_CACHE_DIR": os.path.join(tmp, "numba")}),
                                ("reference", REFERENCE, {"XDG_CACHE_HOME": tmp,
                                                          "JAX_COMPILATION_CACHE_DIR": os.path.join(tmp, "jax")})):
            if name == "numba" and not numba:
                out[name] = {"not_measured": "--quick"}
                continue
            out[name] = {"cold": _run(code, env), "warm": _run(code, env)}
    return out
