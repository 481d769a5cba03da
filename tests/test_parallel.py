"""`conformance run --jobs N` equals the one-process run: same cells, same scenes, same verdicts."""
import json

import pytest

from tests.conftest import load_summary, run_cli

ARGS = ("run", "--backend", "numba", "--features", "mesh.triangles,depth.test,raster.coverage",
        "--cases", "mesh.*/*,depth.test/*,raster.coverage/shared_*,raster.coverage/search",
        "--examples", 2, "--seed", 4, "--size", 24, "--quiet")


def _records(out):
    rows = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    return sorted((r["feature"], r["backend"], r["scene_hash"], r["phase"], r["status"]) for r in rows)


def test_jobs_equal_one_process(tmp_path):
    assert run_cli(*ARGS, "--out", tmp_path / "one") == 0
    assert run_cli(*ARGS, "--jobs", 2, "--out", tmp_path / "two") == 0
    one, two = load_summary(tmp_path / "one"), load_summary(tmp_path / "two")
    assert _records(tmp_path / "one") == _records(tmp_path / "two")
    strip = lambda rows: sorted((r["feature"], r["status"], r["examples"]) for r in rows)
    assert strip(one["rows"]) == strip(two["rows"])
    run = json.loads((tmp_path / "two" / "run.json").read_text())
    assert run["jobs"] == 2 and len(run["merged_from"]) == 2 and run["config"]["shard"] == [1, 1]
    assert not (tmp_path / ".two.jobs").exists()          # the shards' scratch folders are gone


@pytest.mark.parametrize("extra", [("--shard", "1/2"), ("--resume", "somewhere")])
def test_jobs_with_shard_or_resume_is_a_usage_error(tmp_path, capsys, extra):
    assert run_cli(*ARGS, "--jobs", 2, "--out", tmp_path / "x", *extra) == 2
    assert "--jobs" in capsys.readouterr().err
