"""`conformance run --jobs N` equals the one-process run: same cells, same scenes, same verdicts."""
import json

import pytest

from tests.conftest import load_summary, run_cli

ARGS = ("run", "--backend", "numba", "--features", "mesh.triangles,depth.test,raster.coverage",
        "--cases", "mesh.*/*,depth.test/*,raster.coverage/shared_*,raster.coverage/search",
        "--examples", 2, "--seed", 4, "--size", 24, "--quiet")


@pytest.mark.parametrize("extra", [("--shard", "1/2"), ("--resume", "somewhere")])
def test_jobs_with_shard_or_resume_is_a_usage_error(tmp_path, capsys, extra):
    assert run_cli(*ARGS, "--jobs", 2, "--out", tmp_path / "x", *extra) == 2
    assert "--jobs" in capsys.readouterr().err


# Every `run` option, with a value that changes what the run records; --jobs is the variable and
# the three below cannot go with it (test_jobs_with_shard_or_resume_is_a_usage_error).
NOT_WITH_JOBS = ("--jobs", "--shard", "--resume")
PLANTED = "backends.numba_backend.planted:BottomRightFill"


def _every_option(tmp_path) -> dict:
    expectations = tmp_path / "known.toml"
    expectations.write_text('[[expect]]\nfeature = "raster.coverage"\nstatus = "fail"\nreason = "planted"\n')
    return {"--backend": PLANTED, "--driver": "auto", "--features": "mesh.triangles,raster.coverage",
            "--cases": "mesh.triangles/*,raster.coverage/shared_*,raster.coverage/search",
            "--examples": 1, "--seed": 7, "--size": 16, "--overwrite": None, "--skip-unavailable": None,
            "--timeout": 45.5, "--memory-limit": 4000, "--no-shrink": None, "--quiet": None, "--retries": 1,
            "--expectations": expectations, "--profile": "exact,gl"}


def test_every_run_option_survives_jobs(tmp_path):
    """The issue's `--profile gl --jobs 2` case and every other option: --jobs 2 records what --jobs 1 does."""
    from conformance.harness.cli import run_options
    options = _every_option(tmp_path)
    flags = {a.option_strings[-1] for a in run_options()} - set(NOT_WITH_JOBS) - {"--out", "--write-expectations"}
    assert flags == set(options), "a new `run` option: give it a value here"
    seen = {}
    for jobs in (1, 2):
        out = tmp_path / f"jobs{jobs}"
        argv = [w for flag, value in options.items() for w in ([flag] if value is None else [flag, value])]
        code = run_cli("run", *argv, "--write-expectations", tmp_path / f"w{jobs}.toml", "--jobs", jobs, "--out", out)
        run = json.loads((out / "run.json").read_text())
        same = lambda value: json.dumps(value, sort_keys=True).replace(str(out.resolve()), "OUT")
        rows = sorted((r["feature"], r["status"], r.get("actual_status"), r["examples"], same(r["profiles"]))
                      for r in load_summary(out)["rows"])
        records = sorted((r["feature"], r["scene_hash"], r["status"], json.dumps(r["profiles"], sort_keys=True))
                         for r in map(json.loads, (out / "results.jsonl").read_text().splitlines()))
        seen[jobs] = (code, run["config"], rows, records, (tmp_path / f"w{jobs}.toml").read_text().replace(str(out), "OUT"))
    assert seen[1][1]["profiles"] == ["exact", "gl"] and seen[1][1]["retries"] == 1 and not seen[1][1]["shrink"]
    assert seen[1][0] == 0 and ("raster.coverage", "expected-fail", "fail") == seen[1][2][1][:3]
    assert seen[2] == seen[1]
    run = json.loads((tmp_path / "jobs2" / "run.json").read_text())
    assert run["jobs"] == 2 and len(run["merged_from"]) == 2 and run["config"]["shard"] == [1, 1]
    assert not (tmp_path / ".jobs2.jobs").exists()          # the shards' scratch folders are gone
