"""Every backend against the reference on every feature it supports, with a fixed seed.

Real deviations of a driver are listed, with their reasons, in tests/expectations.toml (the same
baseline format users write); anything else that fails is a regression of a backend or of the
reference, and fails here.
"""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import case_records, load_summary

EXPECTATIONS = Path(__file__).parent / "expectations.toml"


def conformance(*argv, timeout=900):
    return subprocess.run([sys.executable, "-m", "conformance", *map(str, argv)], capture_output=True, text=True,
                          timeout=timeout)


def egl_available() -> str:
    """'' where moderngl starts here, else why not. `conformance backends --json` exits 0 whatever
    is installed, so a non-zero exit is that command broken, which fails, never "no EGL"."""
    done = conformance("backends", "--json", timeout=300)
    assert done.returncode == 0, f"`conformance backends --json` exited {done.returncode}: {done.stderr[-2000:]}"
    entries = [e for e in json.loads(done.stdout) if e["backend"] == "moderngl"]
    if any(e.get("available") for e in entries):
        return ""
    reasons = "; ".join(f"{e['driver']}: {e.get('reason', '')}" for e in entries) or "moderngl not listed"
    return f"no EGL OpenGL driver here (apt-get install libegl1 libgl1-mesa-dri): {reasons}"


WHOLE = ("core", "robust")                          # every case and 8 generated examples
ALL_CASES = ("accum.motion_blur", "accum.depth_of_field")   # every directed case: no other test renders them
# combinations each renderer once refused, judged on every column (no `unsupported`)
COMBINED = ("compose.shading_tricks/cube_texture_in_a_stage_on_a_lit_cube",)


def _case_patterns() -> list:
    """Every feature of the catalogue: core and robust whole, every directed case of ALL_CASES,
    and the first directed case of each other feature (cheap: one render of each)."""
    patterns = []
    for f in _judged_features():
        if f.family in WHOLE or f.id in ALL_CASES:
            patterns.append(f"{f.id}/*")
        else:
            patterns.append(f"{f.id}/{f.directed(32)[0][0]}")
    return patterns + list(COMBINED)


def _judged_features() -> list:
    """The whole catalogue, the composition family included."""
    from conformance import features
    return features.all_features()


def _capabilities(backend) -> set:
    from backends import registry
    return set(registry.resolve(backend).CAPABILITIES)


COLUMNS = [("numba", "auto"), ("moderngl", "llvmpipe"), ("moderngl", "softpipe")]


@pytest.fixture(scope="module")
def catalogue_run(tmp_path_factory):
    """One run of every column: the reference builds each program once for all three (three
    runs built them three times), and each column is still judged on its own rows."""
    gl_missing = egl_available()
    backends, drivers = ("numba", []) if gl_missing else ("numba,moderngl", ["--driver", "llvmpipe,softpipe"])
    out = tmp_path_factory.mktemp("catalogue") / "run"
    # the baseline's size (64, the default): its entries name directed cases, fixed scenes at that size
    done = conformance("run", "--backend", backends, *drivers, "--cases", ",".join(_case_patterns()),
                       "--examples", 8, "--seed", 1, "--out", out, "--quiet",
                       "--expectations", EXPECTATIONS, "--timeout", 300, timeout=1500)
    return done, load_summary(out)["rows"], gl_missing, out


@pytest.mark.parametrize("backend, driver", COLUMNS)
def test_backend_matches_reference(backend, driver, catalogue_run):
    done, rows, gl_missing, _ = catalogue_run
    if backend == "moderngl" and gl_missing:
        pytest.skip(gl_missing)
    name = "numba" if backend == "numba" else backend
    rows = [r for r in rows if r["backend"] == name and (backend == "numba" or r["driver"] == driver)]
    assert rows, f"no rows for {backend}/{driver}: {done.stdout[-2000:]}"
    bad = [(r["feature"], r["status"], r.get("reason", "")) for r in rows
           if r["status"] not in ("pass", "warn", "expected-fail", "flake", "unsupported")]
    assert not bad, (bad, done.stdout[-4000:])
    judged = {r["feature"] for r in rows if r["status"] != "unsupported"}
    assert judged == {f.id for f in _judged_features()} & _capabilities(backend)
    assert set(ALL_CASES) <= judged


def test_every_column_draws_the_combinations(catalogue_run):
    """A cube texture in a texture stage (docs/spec.md): drawn and judged on every column."""
    _, _, gl_missing, out = catalogue_run
    records = [r for r in case_records(out) if f"{r['feature']}/{r.get('case')}" in COMBINED]
    columns = {(r["backend"], r.get("driver")) for r in records}
    assert len(columns) == (1 if gl_missing else 3), columns
    assert all(r["status"] == "pass" for r in records), [(r["backend"], r.get("driver"), r["status"],
                                                          r.get("reason")) for r in records]


def test_the_catalogue_run_exits_as_its_rows_say(catalogue_run):
    """Exit 0: every column conforms, or deviates only as tests/expectations.toml records."""
    done, rows, _, _ = catalogue_run
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]


def _children(pid: int) -> list:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def test_killing_the_worker_mid_run_is_a_crash_and_the_run_goes_on(tmp_path):
    if why := egl_available():
        pytest.skip(why)
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "conformance", "run", "--backend", "moderngl", "--driver",
                             "llvmpipe", "--features", "mesh.*", "--examples", "30", "--seed", "2", "--size", "16",
                             "--no-shrink", "--quiet", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    killed = None
    deadline = time.monotonic() + 300
    while killed is None and time.monotonic() < deadline and proc.poll() is None:
        results = out / "results.jsonl"
        if results.exists() and len(results.read_text().splitlines()) >= 5:
            workers = _children(proc.pid)
            if workers:
                killed = workers[-1]
                os.kill(killed, signal.SIGKILL)
        time.sleep(0.005)
    proc.communicate(timeout=600)
    assert killed is not None
    records = [json.loads(l) for l in (out / "results.jsonl").read_text().splitlines()]
    statuses = [r["status"] for r in records]
    rows = {r["feature"] for r in load_summary(out)["rows"]}
    assert rows == {"mesh.triangles", "mesh.strip", "mesh.fan"}
    assert "crash" in statuses, statuses
    crash = next(r for r in records if r["status"] == "crash")
    assert "SIGKILL" in crash["reason"]
    assert statuses.index("crash") < len(statuses) - 1     # examples after the crash ran too
