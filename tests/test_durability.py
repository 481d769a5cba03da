"""Runs that survive interruption, crashing backends and more machines than one."""
import json
import os
import random
import signal
import subprocess
import sys
import time

from tests.conftest import load_summary, run_cli

ARGS = ["--backend", "numba", "--features", "mesh.*,depth.test", "--examples", "4", "--seed", "5",
        "--size", "16", "--quiet"]


def comparable_rows(out):
    """Summary rows without the replay command, which names the folder."""
    rows = []
    for row in load_summary(out)["rows"]:
        row = dict(row)
        row.pop("replay")
        rows.append(row)
    return rows


def conformance(*argv):
    """A separate process, as a user's run is (hypothesis's generation depends on what is loaded)."""
    return subprocess.run([sys.executable, "-m", "conformance", *map(str, argv)], capture_output=True,
                          text=True, timeout=600).returncode


def test_sigkill_then_resume_equals_uninterrupted(tmp_path):
    whole = tmp_path / "whole"
    assert conformance("run", *ARGS, "--out", whole) == 0
    total = len((whole / "results.jsonl").read_text().splitlines())

    cut = tmp_path / "cut"
    stop_after = random.Random(os.getpid()).randint(1, total - 1)      # a random moment mid-run
    proc = subprocess.Popen([sys.executable, "-m", "conformance", "run", *ARGS, "--out", str(cut)],
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        path = cut / "results.jsonl"
        if path.exists() and len(path.read_text().splitlines()) >= stop_after:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (cut / "summary.json").exists()

    # a partial folder still reports, marking the features that did not start as not run
    conformance("report", cut)
    started = {json.loads(l)["feature"] for l in (cut / "results.jsonl").read_text().splitlines()}
    assert len(load_summary(cut)["rows"]) == len(started) < 5
    if len(started) < 4:
        assert "not run" in (cut / "index.html").read_text()

    assert conformance("run", "--resume", cut, "--quiet") == 0
    assert comparable_rows(cut) == comparable_rows(whole)
    assert len((cut / "results.jsonl").read_text().splitlines()) == total


def test_two_shards_merged_equal_one_run(tmp_path):
    assert run_cli("run", *ARGS, "--out", tmp_path / "whole") == 0
    assert run_cli("run", *ARGS, "--shard", "1/2", "--out", tmp_path / "a") == 0
    assert run_cli("run", *ARGS, "--shard", "2/2", "--out", tmp_path / "b") == 0
    assert len(load_summary(tmp_path / "a")["rows"]) == 2
    assert run_cli("merge", tmp_path / "a", tmp_path / "b", "--out", tmp_path / "m") == 0
    assert comparable_rows(tmp_path / "m") == comparable_rows(tmp_path / "whole")
    assert (tmp_path / "m" / "index.html").exists() and (tmp_path / "m" / "junit.xml").exists()


def test_merge_refuses_shards_of_different_runs(tmp_path, capsys):
    assert run_cli("run", *ARGS, "--shard", "1/2", "--out", tmp_path / "a") == 0
    other = [a if a != "5" else "6" for a in ARGS]
    assert run_cli("run", *other, "--shard", "2/2", "--out", tmp_path / "b") == 0
    assert run_cli("merge", tmp_path / "a", tmp_path / "b", "--out", tmp_path / "m") == 2
    assert "seed" in capsys.readouterr().err


def test_crashing_and_hanging_backend_still_yields_complete_report(tmp_path):
    out = tmp_path / "hostile"
    code = run_cli("run", "--backend", "tests.hostile_backends:CrashOneInTen", "--features", "mesh.*,transform.*",
                   "--examples", "6", "--seed", "1", "--size", "16", "--timeout", "2", "--no-shrink",
                   "--quiet", "--out", out)
    assert code == 1
    records = [json.loads(l) for l in (out / "results.jsonl").read_text().splitlines()]
    statuses = {r["status"] for r in records}
    assert {"crash", "timeout"} <= statuses, statuses
    crash = next(r for r in records if r["status"] == "crash")
    assert "SIGSEGV" in crash["reason"] and (out / crash["artefacts"]["scene"]).exists()
    rows = load_summary(out)["rows"]
    assert [r["feature"] for r in rows] == ["mesh.triangles", "mesh.strip", "mesh.fan", "transform.affine", "transform.view"]
    assert (out / "index.html").exists()


def test_memory_limit_turns_an_allocation_storm_into_a_crash(tmp_path):
    out = tmp_path / "hog"
    code = run_cli("run", "--backend", "tests.hostile_backends:Hog", "--features", "mesh.fan", "--examples", "1",
                   "--size", "8", "--memory-limit", "1500", "--no-shrink", "--quiet", "--out", out)
    assert code == 1
    records = [json.loads(l) for l in (out / "results.jsonl").read_text().splitlines()]
    assert records and all(r["status"] == "crash" for r in records)
    assert "memory" in records[0]["reason"].lower()


def test_retries_mark_a_changing_verdict_as_flake(tmp_path):
    out = tmp_path / "flaky"
    run_cli("run", "--backend", "tests.hostile_backends:CrashFirstTime", "--features", "mesh.fan", "--examples", "2",
            "--size", "8", "--retries", "1", "--no-shrink", "--quiet", "--out", out)
    records = [json.loads(l) for l in (out / "results.jsonl").read_text().splitlines()]
    assert {r["status"] for r in records} == {"flake"}
    assert "crash then fail on retry 1" in records[0]["reason"]
    assert load_summary(out)["rows"][0]["status"] == "flake"
