"""Shared helpers: run the CLI in-process and read what it wrote."""
import json
import os
import re
from pathlib import Path

import pytest

from conformance.harness.cli import main


def run_cli(*argv):
    """Run `conformance ARGV...` in this process; returns the exit code."""
    return main([str(a) for a in argv])


def load_summary(out) -> dict:
    return json.loads((Path(out) / "summary.json").read_text())


def rows_by_feature(summary) -> dict:
    return {(r["feature"], r["backend"], r["driver"]): r for r in summary["rows"]}


@pytest.fixture
def cli():
    return run_cli


@pytest.fixture(autouse=True, scope="session")
def _expectation_store(tmp_path_factory):
    """The session's own expectation store (conformance.harness.expectation_store): tests
    neither read what earlier runs left in ~/.cache nor write there."""
    import os
    from conformance.harness import expectation_store
    previous = os.environ.get(expectation_store.ENV)
    os.environ[expectation_store.ENV] = str(tmp_path_factory.mktemp("expectations"))
    yield
    if previous is None:
        os.environ.pop(expectation_store.ENV, None)
    else:
        os.environ[expectation_store.ENV] = previous


# --- CI has EGL and llvmpipe: there a GL backend that cannot start is a failure, not a skip -------
REQUIRE_GL_ENV = "CONFORMANCE_REQUIRE_GL"
# Every GL test skips with the reason the backend gave: BackendUnavailable's "moderngl: ..." (or the
# worker's message carrying it), or "no EGL ..." where a probe found no driver.
_GL_UNAVAILABLE = re.compile(r"moderngl|\bEGL\b")


def gl_required() -> bool:
    return os.environ.get(REQUIRE_GL_ENV, "") not in ("", "0")


def _skip_reason(report) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:
        return str(longrepr[2])
    return str(longrepr)


def _fail_gl_skip(report):
    """Under CONFORMANCE_REQUIRE_GL=1 a skip because the GL backend could not start fails."""
    if gl_required() and report.skipped and _GL_UNAVAILABLE.search(_skip_reason(report)):
        reason = _skip_reason(report)
        report.outcome = "failed"
        report.longrepr = f"{REQUIRE_GL_ENV}=1 (CI has EGL and llvmpipe), but the GL backend did not start: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    _fail_gl_skip(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    _fail_gl_skip(outcome.get_result())


# --- planted-bug runs judged against the unplanted renderer's per-case results ---------------------
PASSING = ("pass", "warn")


def case_records(out) -> list:
    return [json.loads(line) for line in (Path(out) / "results.jsonl").read_text().splitlines() if line.strip()]


def turned_to_fail(out, feature: str, planted: str, unplanted: str) -> list:
    """The cases of `feature` (by scene: directed names, or generated scenes both renderers drew)
    that the backend named `planted` fails and `unplanted`, in the same run, passes: what the
    plant itself broke, not what the renderer already got wrong."""
    by_cell: dict = {}
    for r in case_records(out):
        if r["feature"] == feature and r.get("scene_hash"):
            by_cell.setdefault(r["backend"], {})[r["scene_hash"]] = r
    plain = by_cell.get(unplanted, {})
    failed = {h: r for h, r in by_cell.get(planted, {}).items() if r["status"] == "fail"}
    turned = [r for h, r in failed.items() if plain.get(h, {}).get("status") in PASSING]
    # a generated scene the search found on the planted column alone: replay it on the unplanted one
    turned += [r for h, r in failed.items() if h not in plain and _passes_on(out, r, unplanted)]
    return sorted(r.get("case") or r["scene_hash"][:12] for r in turned)


def _passes_on(out, record, backend: str) -> bool:
    """Whether `backend` (moderngl: on llvmpipe) passes the scene of `record` (conformance replay)."""
    import subprocess
    import sys
    scene = Path(out) / record["artefacts"]["scene"]
    driver = ["--driver", "llvmpipe"] if backend == "moderngl" else []
    done = subprocess.run([sys.executable, "-m", "conformance", "replay", str(scene), "--backend", backend, *driver,
                           "--feature", record["feature"]], capture_output=True, text=True, timeout=600)
    return done.returncode == 0


def backend_names(out) -> set:
    return {r["backend"] for r in case_records(out)}
