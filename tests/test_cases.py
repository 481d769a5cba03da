"""Case-level results: case ids, --cases, list --cases, one JUnit testcase per case, case-level
expectations and the baseline command (docs/results.md "Cases", docs/expectations.md)."""
import json
import shutil
import xml.etree.ElementTree as ET

import pytest

from conformance import features
from conformance.harness import cases
from conformance.results import schema
from conformance.results.cases import BIAS, SEARCH
from conformance.results.expectations import load
from tests.conftest import load_summary, run_cli

PLANTED = "backends.numba_backend.planted:BottomRightFill"     # breaks the top-left rule
SELECTED = "raster.coverage/shared_diagonal_*,raster.coverage/axis_aligned_*,raster.coverage/search"
RUN = ["--backend", PLANTED, "--examples", 2, "--seed", 1, "--size", 16, "--quiet", "--no-shrink"]


def test_case_ids_are_unique_stable_and_never_the_derived_names():
    for f in features.all_features():
        names = cases.feature_cases(f, 64)
        assert names[-1] == SEARCH and len(set(names)) == len(names), f.id
        assert BIAS not in names and all("/" not in n for n in names), f.id
        assert cases.feature_cases(f, 16) == names, f"{f.id}: case names depend on the size"


def test_list_cases(capsys):
    assert run_cli("list", "--cases") == 0
    listed = capsys.readouterr().out.split()
    assert listed == [f"{f.id}/{n}" for f in features.all_features() for n in cases.feature_cases(f)]
    assert "raster.coverage/shared_diagonal_through_pixel_centres" in listed and "raster.coverage/search" in listed
    assert run_cli("list", "--cases", "raster.coverage/*,depth.test/search") == 0
    some = capsys.readouterr().out.split()
    assert some == [c for c in listed if c.startswith("raster.coverage/")] + ["depth.test/search"]


@pytest.mark.parametrize("argv", [("list", "--cases", "raster.coverage"), ("list", "--cases", "nope/*"),
                                  ("run", "--cases", "raster.coverage/no_such_case")])
def test_a_pattern_that_matches_no_case_is_a_one_line_error(argv, tmp_path, capsys):
    assert run_cli(*argv, *(["--out", tmp_path / "out"] if argv[0] == "run" else [])) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "matches no case" in err and repr(argv[2]) in err
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def planted_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cases") / "run"
    assert run_cli("run", *RUN, "--cases", SELECTED, "--out", out) == 1
    return out


def test_cases_select_exactly_the_matching_cases(planted_run):
    records = schema.read_records(planted_run)
    assert {r["feature"] for r in records} == {"raster.coverage"}
    directed = [r["name"] for r in records if r["phase"] == "directed"]
    assert directed == ["shared_diagonal_through_pixel_centres", "axis_aligned_edges_on_pixel_centres"]
    assert {r["case"] for r in records if r["phase"] != "directed"} == {SEARCH}
    summary = load_summary(planted_run)
    ids = [c["case"] for c in summary["cases"]]
    assert ids == ["raster.coverage/shared_diagonal_through_pixel_centres",
                   "raster.coverage/axis_aligned_edges_on_pixel_centres", "raster.coverage/search",
                   "raster.coverage/bias"]
    by = {c["name"]: c for c in summary["cases"]}
    # the planted rule gives tie pixels to the wrong triangle: both grid-exact directed cases fail
    assert by["shared_diagonal_through_pixel_centres"]["status"] == "fail"
    assert "bad pixels" in by["shared_diagonal_through_pixel_centres"]["reason"]
    assert by["search"]["examples"] == sum(1 for r in records if r["case"] == SEARCH)
    row = summary["rows"][0]
    assert row["status"] == schema.worst(c["status"] for c in summary["cases"]) == "fail"
    assert summary["run"]["config"]["cases"] == SELECTED.split(",")


def test_junit_has_one_testcase_per_case_with_the_feature_as_class(planted_run):
    root = ET.parse(planted_run / "junit.xml").getroot()
    testcases = root.findall(".//testcase")
    summary = load_summary(planted_run)
    assert [(t.get("classname"), t.get("name")) for t in testcases] == [
        ("conformance.planted-bottom-right.numba.raster.coverage", c["name"]) for c in summary["cases"]]
    by = {t.get("name"): t for t in testcases}
    failure = by["shared_diagonal_through_pixel_centres"].find("failure")
    assert failure is not None and "conformance replay" in failure.get("message")
    assert int(root.get("tests")) == len(summary["cases"])
    assert int(root.get("failures")) == sum(c["status"] == "fail" for c in summary["cases"])


def test_baseline_round_trip(planted_run, tmp_path, capsys):
    """The baseline names every failing case; with it the same folder and a rerun exit 0."""
    baseline = tmp_path / "expectations.toml"
    assert run_cli("baseline", planted_run, "-o", baseline) == 0
    failing = [c for c in load_summary(planted_run)["cases"] if c["status"] == "fail"]
    exp = load(baseline)
    assert [e.feature for e in exp.entries] == [c["case"] for c in failing] and failing
    for entry, case in zip(exp.entries, failing):
        assert entry.case_level and entry.status == "fail"
        assert (entry.backend, entry.driver) == ("planted-bottom-right", "numba")
        assert entry.reason == "baseline: " + " ".join(case["reason"].split())
    assert f"wrote {len(failing)} expectation(s)" in capsys.readouterr().out
    report = tmp_path / "report"          # `report` rewrites the folder's summary: keep the fixture's
    shutil.copytree(planted_run, report)
    assert run_cli("report", report, "--expectations", baseline) == 0
    summary = load_summary(report)
    assert summary["unexpected"] == 0 and summary["rows"][0]["status"] == "expected-fail"
    assert run_cli("run", *RUN, "--cases", SELECTED, "--out", tmp_path / "again", "--expectations", baseline) == 0
    root = ET.parse(tmp_path / "again" / "junit.xml").getroot()
    assert int(root.get("failures")) == 0


def test_baseline_keeps_what_holds_and_drops_stale_entries(planted_run, tmp_path):
    by = {c["name"]: c["status"] for c in _raw_cases(planted_run)}
    assert by["shared_diagonal_through_pixel_centres"] == "fail" and by[SEARCH] == "fail"
    assert by["axis_aligned_edges_on_pixel_centres"] == "pass"       # vertical edges: this rule agrees
    old = tmp_path / "old.toml"
    old.write_text('''
[[expect]]
feature = "raster.coverage/shared_diagonal_through_pixel_centres"
status = "fail"
reason = "known: the planted fill rule"

[[expect]]
feature = "raster.coverage/axis_aligned_edges_on_pixel_centres"
backend = "planted-bottom-right"
status = "fail"
reason = "stale: it passes"

[[expect]]
feature = "depth.*"
driver = "softpipe"
status = "flake"
reason = "another column: kept"
''')
    new = tmp_path / "new.toml"
    assert run_cli("baseline", planted_run, "-o", new, "--expectations", old) == 0
    entries = load(new).entries
    assert [e.reason for e in entries[:2]] == ["known: the planted fill rule", "another column: kept"]
    assert [e.feature for e in entries[2:]] == ["raster.coverage/search"]
    assert entries[2].reason.startswith("baseline: 7 bad pixels")
    report = tmp_path / "report"
    shutil.copytree(planted_run, report)
    assert run_cli("report", report, "--expectations", new) == 0
    assert run_cli("report", report, "--expectations", old) == 1        # the stale entry: unexpected pass


def _raw_cases(out):
    return schema.summarize(schema.read_records(out), schema.read_run(out))["cases"]


def test_case_level_entry_maps_only_its_case_and_a_feature_entry_still_works(planted_run, tmp_path):
    records, run = schema.read_records(planted_run), schema.read_run(planted_run)
    one = tmp_path / "one.toml"
    one.write_text('[[expect]]\nfeature = "raster.coverage/shared_diagonal_through_pixel_centres"\n'
                   'status = "fail"\nreason = "top-left rule"\n')
    summary = schema.summarize(records, run, load(one))
    by = {c["name"]: c for c in summary["cases"]}
    assert by["shared_diagonal_through_pixel_centres"]["status"] == "expected-fail"
    assert by[SEARCH]["status"] == "fail"                     # not named: its failure is still unexpected
    assert by["axis_aligned_edges_on_pixel_centres"]["status"] == "pass"
    assert summary["rows"][0]["status"] == "fail" and summary["unexpected"] == 1
    feature = tmp_path / "feature.toml"
    feature.write_text('[[expect]]\nfeature = "raster.*"\nstatus = "fail"\nreason = "whole feature"\n')
    summary = schema.summarize(records, run, load(feature))
    assert summary["rows"][0]["status"] == "expected-fail" and summary["unexpected"] == 0
    assert all(c["status"] in ("expected-fail", "pass") for c in summary["cases"])
    assert {c["status"] for c in summary["cases"]} >= {"expected-fail"}


def test_cases_of_an_older_folder_are_derived_from_phases(planted_run, tmp_path):
    """Records written before `case` existed: a directed record is its name's case, the rest the search."""
    records = schema.read_records(planted_run)
    for r in records:
        del r["case"]
    old = schema.summarize(records, schema.read_run(planted_run))
    assert old["cases"] == load_summary(planted_run)["cases"]
    assert json.dumps(old["rows"], sort_keys=True) == json.dumps(load_summary(planted_run)["rows"], sort_keys=True)


def test_only_search_cases_with_no_examples_is_a_usage_error(tmp_path, capsys):
    assert run_cli("run", "--cases", "depth.test/search", "--examples", 0, "--out", tmp_path / "o") == 2
    assert "--examples 0 generates none" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_every_feature_row_is_the_worst_of_its_cases(tmp_path):
    """On the reports' synthetic folder (every status, directed and generated failures)."""
    from tests.test_reports import make_results
    out = make_results(tmp_path / "run")
    summary = schema.summarize(schema.read_records(out), schema.read_run(out))
    for row in summary["rows"]:
        mine = [c["status"] for c in summary["cases"]
                if (c["feature"], c["backend"], c["driver"]) == (row["feature"], row["backend"], row["driver"])]
        assert mine and row["status"] == schema.worst(mine), row["feature"]


def test_the_table_names_the_unexpected_cases(planted_run, capsys):
    assert run_cli("report", planted_run) == 1
    out = capsys.readouterr().out
    assert "unexpected cases: shared_diagonal_through_pixel_centres, search" in out
