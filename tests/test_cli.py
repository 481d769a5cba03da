"""The command line end to end: run → files → replay; bad input → one line and exit code 2."""
import json
import re
import subprocess
import sys

import pytest

from tests.conftest import load_summary, rows_by_feature, run_cli


@pytest.fixture(scope="module")
def numba_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    code = run_cli("run", "--backend", "numba", "--features", "mesh.*,depth.test", "--examples", 5,
                   "--seed", 3, "--size", 32, "--out", out, "--quiet")
    return code, out


def test_run_writes_results_and_summary(numba_run):
    code, out = numba_run
    assert code == 0
    summary = load_summary(out)
    rows = rows_by_feature(summary)
    assert set(rows) == {(f, "numba", "numba") for f in ("mesh.triangles", "mesh.strip", "mesh.fan", "depth.test")}
    for row in rows.values():
        assert row["status"] == "pass" and row["examples"] >= 5
        assert 0.9 < row["worst"]["ssim"] <= 1.0
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert len(records) == sum(r["examples"] for r in rows.values())
    assert {r["phase"] for r in records} >= {"directed", "generated"}
    for r in records:
        assert (out / r["artefacts"]["scene"]).exists()
    run = json.loads((out / "run.json").read_text())
    assert run["seed"] == 3 and run["columns"][0]["precision"]["subpixel_bits"] == 8


def test_replay_reproduces_recorded_verdict(numba_run, capsys):
    _, out = numba_run
    record = json.loads((out / "results.jsonl").read_text().splitlines()[0])
    scene_path = out / record["artefacts"]["scene"]
    assert run_cli("replay", scene_path, "--backend", "numba") == 0
    text = capsys.readouterr().out
    assert f"{record['feature']} on numba/numba: {record['status']} (recorded: {record['status']})" in text


def test_same_seed_same_scenes(numba_run, tmp_path):
    _, out = numba_run
    again = tmp_path / "again"
    assert run_cli("run", "--backend", "numba", "--features", "mesh.*,depth.test", "--examples", 5,
                   "--seed", 3, "--size", 32, "--out", again, "--quiet") == 0
    verdicts = lambda d: [(json.loads(l)["scene_hash"], json.loads(l)["status"], json.loads(l)["metrics"].get("bad_pixels"))
                          for l in (d / "results.jsonl").read_text().splitlines()]
    assert verdicts(out) == verdicts(again)


@pytest.mark.parametrize("argv, message", [
    (["run", "--features", "nope.*"], "--features: 'nope.*' matches no feature or family"),
    (["run", "--backend", "nosuch"], "unknown backend 'nosuch'"),
    (["run", "--backend", "no.such.module:Thing"], "cannot import 'no.such.module'"),
    (["run", "--backend", "os:path"], "backend 'os:path': 'path' is a module, not a backend class"),
    (["run", "--backend", "os:sep"], "backend 'os:sep': 'sep' is a str, not a backend class"),
    (["run", "--examples", "-3"], "must be >= 0"),
    (["run", "--profile", "exact,vulkan"], "--profile: unknown profile 'vulkan' (profiles: exact, gl)"),
    (["run", "--profile", ","], "--profile: empty profile list"),
    (["replay", "/nonexistent/scene.json"], "/nonexistent/scene.json: cannot read"),
])
def test_bad_usage_is_one_line_exit_2(argv, message, capsys, tmp_path):
    if argv[0] == "run":
        argv = argv + ["--out", str(tmp_path / "o")]
    assert run_cli(*argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o" / "summary.json").exists()


def test_malformed_scene_names_the_field(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"passes": [{"draws": [{"mesh": {
        "positions": [[0, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5]], "indices": [0, 1, 9]}}]}], "meta": {"feature": "mesh.triangles"}}))
    assert run_cli("replay", bad, "--backend", "numba") == 2
    err = capsys.readouterr().err.strip()
    assert err == f"conformance: error: {bad}: passes[0].draws[0].mesh.indices: index 9 at position 2 out of range for 3 vertices"


def test_list_shows_sections_and_support(capsys):
    assert run_cli("list") == 0
    text = capsys.readouterr().out
    assert "projection.perspective" in text and "Projection" in text
    line = next(l for l in text.splitlines() if l.startswith("shade.phong"))
    assert "yes" in line


def test_console_script_entry_point():
    done = subprocess.run([sys.executable, "-m", "conformance", "run", "--features", "bogus"],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "bogus" in done.stderr


def test_compare_lists_a_regression(tmp_path, capsys):
    good, bad = tmp_path / "good", tmp_path / "bad"
    args = ["--features", "mesh.fan,raster.coverage", "--examples", 3, "--seed", 3, "--size", 32, "--quiet"]
    assert run_cli("run", "--backend", "numba", *args, "--out", good) == 0
    assert run_cli("run", "--backend", "tests.hostile_backends:BuggyNumba", *args, "--out", bad) == 1
    capsys.readouterr()
    assert run_cli("compare", good, bad, "--html", tmp_path / "cmp.html") == 1
    text = capsys.readouterr().out
    assert "regression" in text.lower() and "raster.coverage" in text
    assert (tmp_path / "cmp.html").exists()


def test_expectations_turn_a_known_failure_into_exit_0(tmp_path):
    planted = "backends.numba_backend.planted:BottomRightFill"
    args = ["run", "--backend", planted, "--features", "raster.coverage", "--examples", 2, "--seed", 1,
            "--size", 16, "--quiet", "--no-shrink"]
    baseline = tmp_path / "baseline.toml"
    assert run_cli(*args, "--out", tmp_path / "a", "--write-expectations", baseline) == 1
    assert "raster.coverage" in baseline.read_text()
    assert run_cli(*args, "--out", tmp_path / "b", "--expectations", baseline) == 0
    assert load_summary(tmp_path / "b")["rows"][0]["status"] == "expected-fail"
    empty = tmp_path / "empty.toml"
    empty.write_text("# no known failures\n")
    assert run_cli(*args, "--out", tmp_path / "c", "--expectations", empty) == 1


def test_ctrl_c_names_the_resume_command_that_continues(tmp_path, capsys, monkeypatch):
    """Ctrl-C mid-run prints the `--resume DIR` command, and that command finishes the run."""
    import shlex
    from conformance.harness import runner
    real, calls = runner._run_cell, []

    def interrupt_second_cell(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)
    monkeypatch.setattr(runner, "_run_cell", interrupt_second_cell)
    out = tmp_path / "cut"
    argv = ("run", "--backend", "numba", "--features", "mesh.triangles,mesh.strip", "--examples", 0,
            "--size", 16, "--quiet", "--out", out)
    assert run_cli(*argv) == 130
    err = capsys.readouterr().err.strip()
    assert err == f"conformance: interrupted; continue with: conformance run --resume {out}"
    monkeypatch.setattr(runner, "_run_cell", real)
    assert run_cli(*shlex.split(err.split("continue with: conformance ")[1])) == 0
    assert {r["feature"] for r in load_summary(out)["rows"]} == {"mesh.triangles", "mesh.strip"}


@pytest.mark.parametrize("size, features, message", [
    (100000, "mesh.triangles", "argument --size: must be <= 4096, got 100000"),
    (4000, "aa.supersample", "--size 4000: aa.supersample's scenes are refused (target.supersample: 2x of "
                             "4000x4000 exceeds 4096 samples per side)"),
])
def test_a_refused_size_names_size_and_leaves_no_folder(tmp_path, capsys, size, features, message):
    """A --size the contract refuses is a usage error naming --size, written before the folder is, so
    the next run into the same folder just works."""
    out = tmp_path / "out"
    assert run_cli("run", "--features", features, "--size", size, "--examples", 0, "--out", out, "--quiet") == 2
    assert capsys.readouterr().err.strip() == f"conformance: error: {message}"
    assert not out.exists()
    assert run_cli("run", "--features", "mesh.triangles", "--size", 32, "--examples", 0, "--out", out, "--quiet") == 0


def test_list_keeps_columns_apart_with_long_plugin_names(capsys, monkeypatch):
    """Plugins' names (entry points) as columns: each header starts where its marks do, two spaces apart."""
    from backends import registry
    known = registry.known_names()
    monkeypatch.setattr(registry, "known_names", lambda: known + ["mypkg.renderer_MyRenderer", "otherpkg.gl"])
    assert run_cli("list") == 0
    lines = capsys.readouterr().out.splitlines()
    header, row = lines[0], next(l for l in lines if l.startswith("mesh.fan "))
    names = ["feature", "family", "§ section", *known, "mypkg.renderer_MyRenderer", "otherpkg.gl"]
    starts = [header.index(n) for n in names]
    assert all(header[s - 2:s] == "  " for s in starts[1:]), header
    assert [row[s:].split()[0] for s in starts[3:]] == ["yes"] * len(known) + ["-", "-"]


def test_progress_names_the_running_cell_its_examples_elapsed_time_and_an_estimate():
    """In a CI log: a line when a cell starts, naming it (not the one that finished), a heartbeat in
    a long cell with its example count, and an estimate once a cell is done."""
    import io
    from conformance.harness.runner import Progress
    now, stream = [0.0], io.StringIO()
    progress = Progress(3, True, stream=stream, clock=lambda: now[0])
    progress.begin("mesh.fan on numba/numba")
    now[0] = 20.0
    progress.example(4)
    progress.step()
    progress.begin("texture.anisotropic on numba/numba")
    for t in (30.0, 40.0, 51.0):
        now[0] = t
        progress.example()
    lines = stream.getvalue().splitlines()
    assert lines == [
        "[........................] 0/3 cells · mesh.fan on numba/numba · 0 examples · 0 s elapsed",
        "[########................] 1/3 cells · texture.anisotropic on numba/numba · 0 examples · 20 s elapsed · ~40 s left",
        "[########................] 1/3 cells · texture.anisotropic on numba/numba · 3 examples · 51 s elapsed · ~1m42s left"]


def test_a_run_shows_progress_and_a_long_replay_a_heartbeat(tmp_path, capsys, monkeypatch):
    from conformance.harness.cli import Heartbeat
    out = tmp_path / "run"
    assert run_cli("run", "--features", "mesh.triangles,mesh.strip", "--examples", 0, "--size", 32, "--out", out) == 0
    err = capsys.readouterr().err
    assert "0/2 cells · mesh.triangles on numba/numba · 0 examples · " in err
    assert "1/2 cells · mesh.strip on numba/numba · 0 examples · " in err and "2/2 cells · done · " in err
    record = json.loads((out / "results.jsonl").read_text().splitlines()[0])
    monkeypatch.setattr(Heartbeat, "EVERY_S", 0.01)
    assert run_cli("replay", out / record["artefacts"]["scene"]) == 0
    beats = [line for line in capsys.readouterr().err.splitlines() if line.startswith("replay: ")]
    assert beats and all(re.fullmatch(r"replay: \d+ s, (starting numba|rendering on numba and on the reference, "
                                      r"then judging \(a first reference render compiles its programs\))", b)
                         for b in beats), beats


def test_jobs_progress_comes_from_the_shards_folders(tmp_path):
    """--jobs N's parent reads its shards' folders: cells done, examples so far, what each job runs."""
    from conformance.harness.parallel import shard_progress
    plan = [["mesh.triangles on numba/numba", "mesh.fan on numba/numba"], ["mesh.strip on numba/numba"]]
    one, two = tmp_path / "shard-1", tmp_path / "shard-2"
    one.mkdir(), two.mkdir()
    (one / "cells.jsonl").write_text('["mesh.triangles", "numba", "numba"]\n')
    (one / "results.jsonl").write_text("{}\n" * 7)
    (two / "results.jsonl").write_text("{}\n" * 2 + '{"cut": ')
    assert shard_progress([one, two], plan) == (1, 9, "job 1: mesh.fan on numba/numba | job 2: mesh.strip on numba/numba")
    import io
    from conformance.harness.runner import Progress
    stream = io.StringIO()
    Progress(3, True, stream=stream, clock=lambda: 10.0).update(*shard_progress([one, two], plan))
    assert stream.getvalue() == ("[########................] 1/3 cells · job 1: mesh.fan on numba/numba | job 2: "
                                 "mesh.strip on numba/numba · 9 examples · 0 s elapsed · ~0 s left\n")
