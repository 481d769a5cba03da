"""The reports on a synthetic results folder: matrix cells and roll-ups, feature pages and their
pictures, junit.xml, and run-vs-run comparison."""
import hashlib
import json
import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import pytest
from PIL import Image

from conformance.results import schema as cres
from conformance.results.expectations import Expectation, Expectations
from reports import ResultsError, compare_runs, format_comparison, write_all, write_compare_html
from reports import statuses as st
from reports.html import feature_page_name

COLUMNS = [("numba", "numba"), ("moderngl", "llvmpipe"), ("moderngl", "softpipe")]

FEATURES = {
    "mesh.triangles": {"family": "core", "section": "Mesh representation", "description": "indexed triangle lists",
                       "policy": {"check_color": True, "ssim_min": None, "reasons": "geometry: no bad pixel"}},
    "depth.test": {"family": "core", "section": "Visibility", "description": "compare functions",
                   "policy": {"check_depth": True, "reasons": "depth is exact"}},
    "depth.precision": {"family": "core", "section": "Visibility", "description": "d16/d24/d32f",
                        "policy": {"check_depth": True, "depth_relaxed_extra": 1.0 / 65535, "reasons": "one d16 step"}},
    "texture.bilinear": {"family": "texture", "section": "Textures", "description": "bilinear",
                         "policy": {"ssim_min": 0.97, "reasons": "perceptual"}},
    "fog.linear": {"family": "fragment", "section": "Fog", "description": "linear fog", "policy": {"reasons": "fog"}},
    "blend.alpha": {"family": "fragment", "section": "Transparency", "description": "straight alpha",
                    "policy": {"reasons": "blend"}},
}

# (feature, backend, driver) -> list of (status, phase, ssim, bad_pixels); absent = not run.
PLAN = {
    ("mesh.triangles", "numba", "numba"): [("pass", "directed", 0.999, 0), ("pass", "generated", 0.998, 0),
                                           ("pass", "generated", 0.9995, 0)],
    ("mesh.triangles", "moderngl", "llvmpipe"): [("pass", "directed", 0.997, 0)],
    ("mesh.triangles", "moderngl", "softpipe"): [("pass", "directed", 0.996, 0)],
    ("depth.test", "numba", "numba"): [("pass", "directed", 1.0, 0), ("pass", "generated", 0.999, 0)],
    ("depth.test", "moderngl", "llvmpipe"): [("pass", "directed", 1.0, 0)],
    # depth.test on softpipe: not run (a partial run)
    ("depth.precision", "numba", "numba"): [("pass", "directed", 0.995, 0)],
    ("depth.precision", "moderngl", "llvmpipe"): [("pass", "directed", 0.99, 0), ("warn", "generated", 0.98, 0)],
    ("depth.precision", "moderngl", "softpipe"): [("pass", "directed", 0.99, 0), ("fail", "generated", 0.91, 40),
                                                  ("fail", "minimal", 0.93, 12)],
    ("texture.bilinear", "numba", "numba"): [("unsupported", "directed", None, None)],
    ("texture.bilinear", "moderngl", "llvmpipe"): [("pass", "directed", 0.99, 0), ("crash", "generated", None, None)],
    ("texture.bilinear", "moderngl", "softpipe"): [("timeout", "directed", None, None)],
    ("fog.linear", "numba", "numba"): [("fail", "directed", 0.8, 300), ("pass", "generated", 0.99, 0)],
    ("fog.linear", "moderngl", "llvmpipe"): [("pass", "directed", 0.999, 0)],
    ("fog.linear", "moderngl", "softpipe"): [("error", "directed", None, None)],
    ("blend.alpha", "numba", "numba"): [("skip", "directed", None, None)],
    ("blend.alpha", "moderngl", "llvmpipe"): [("pass", "directed", 0.97, 0)],
    ("blend.alpha", "moderngl", "softpipe"): [("pass", "directed", 0.98, 0)],
}

HOSTILE_NAME = "<script>alert('x')</script>"
# (feature, backend, driver, example index) -> ambiguous fraction; every other example has 1 %.
AMBIGUITY = {("depth.precision", "moderngl", "llvmpipe", 0): 0.54}


def _png(path: Path, colour):
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", (16, 16), colour).resize((128, 128), Image.NEAREST).save(path)


def make_results(out: Path, plan=PLAN, seed=1, started="2024-05-01T10:00:00+00:00") -> Path:
    """A results folder as the runner writes it (docs/results.md), with pictures for every
    non-passing example and the scene JSON of every example."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    run = {"started": started, "finished": started, "duration_s": 12.5, "argv": ["run", "--seed", str(seed)],
           "seed": seed, "examples": 2, "size": 16, "timeout_s": 60.0, "features": list(FEATURES),
           "host": "testhost", "platform": "Linux-test", "reference": {"compilations": 3},
           "versions": {"python": "3.11.7", "pipeline-conformance": "0.1.0", "numpy": "1.26.0"},
           "columns": [{"backend": b, "driver": d, "spec": b,
                        "describe": {"driver": d, "renderer": f"{d} renderer", "version": "4.5 (Core Profile) Mesa"},
                        "precision": {"subpixel_bits": 4 if d == "softpipe" else 8, "depth_formats": ["d16", "d24"]},
                        "unavailable": ""} for b, d in COLUMNS]}
    records = []
    for (feature, backend, driver), examples in plan.items():
        sub = f"artefacts/{feature}/{backend}-{driver}"
        for i, (status, phase, ssim, bad) in enumerate(examples):
            stem = hashlib.sha256(f"{feature}/{backend}/{driver}/{i}".encode()).hexdigest()[:16]
            scene_rel = f"{sub}/{stem}.json"
            scene_path = out / scene_rel
            scene_path.parent.mkdir(parents=True, exist_ok=True)
            scene_path.write_text(json.dumps({"target": {"width": 16, "height": 16},
                                              "meta": {"feature": feature, "status": status,
                                                       "name": HOSTILE_NAME}}))
            arts = {"scene": scene_rel}
            if status not in ("pass", "unsupported", "skip") or i == 0:
                for kind, colour in (("reference", (200, 40, 40)), ("output", (40, 200, 40)),
                                     ("diff", (250, 200, 0)), ("mask", (128, 128, 128))):
                    rel = f"{sub}/{stem}.{kind}.png"
                    _png(out / rel, colour)
                    arts[kind] = rel
            metrics = {} if ssim is None else {"ssim": ssim, "bad_pixels": bad, "bad_fraction": bad / 256,
                                               "max_abs": 1 - ssim, "mean_abs": (1 - ssim) / 10, "psnr": 40.0,
                                               "ambiguous_fraction": AMBIGUITY.get((feature, backend, driver, i), 0.01)}
            replay = f"conformance replay {out.name}/{scene_rel} --backend {backend}" + (
                f" --driver {driver}" if backend == "moderngl" else "")
            records.append({"feature": feature, "backend": backend, "driver": driver,
                            "scene_hash": stem * 4, "seed": seed, "phase": phase,
                            "name": "minimal" if phase == "minimal" else f"example-{i}",
                            "status": status, "reason": "" if status == "pass" else f"{status}: {bad} bad pixels",
                            "score": float(bad or 0), "metrics": metrics, "artefacts": arts, "replay": replay,
                            "timings": {"backend_s": 0.01, "reference_s": 0.02, "judge_s": 0.005},
                            "time": started})
    with open(out / cres.RESULTS, "w") as fh:
        for r in records:
            fh.write(json.dumps(r) + "\n")
    cres.write_json_atomic(out / cres.RUN, run)
    cres.write_json_atomic(out / cres.SUMMARY, cres.summarize(records, run))
    return out


class Cells(HTMLParser):
    """The matrix as {(row id, column id): status}; row id is a feature id or 'family:NAME'."""

    def __init__(self):
        super().__init__()
        self.cells, self.columns, self.row = {}, [], None
        self.links, self.images = {}, []
        self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "th" and "data-column" in a:
            self.columns.append(a["data-column"])
        if tag == "tr" and "data-feature" in a:
            self.row, self._col = a["data-feature"], 0
        if tag == "tr" and "data-family" in a:
            self.row, self._col = "family:" + a["data-family"], 0
        if tag == "td" and "data-status" in a and self.row:
            key = (self.row, self.columns[self._col])
            self.cells[key] = (a["data-status"], a.get("class", ""))
            self._cell, self._col = key, self._col + 1
        if tag == "a" and self._cell:
            self.links[self._cell] = a["href"]
        if tag == "img":
            self.images.append(a["src"])

    def handle_endtag(self, tag):
        if tag == "td":
            self._cell = None


def parse_html(path: Path) -> Cells:
    p = Cells()
    p.feed(path.read_text(encoding="utf-8"))
    return p


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = make_results(tmp_path_factory.mktemp("reports") / "run")
    write_all(out, features=FEATURES)
    return out


def test_every_cell_has_its_status_class(report):
    cells = parse_html(report / "index.html").cells
    cols = [f"{b}/{d}" for b, d in COLUMNS]
    for fid in FEATURES:
        for (b, d), col in zip(COLUMNS, cols):
            plan = PLAN.get((fid, b, d))
            expected = cres.worst(s for s, *_ in plan) if plan else st.NOT_RUN
            status, cls = cells[(fid, col)]
            assert status == expected, (fid, col)
            assert f"st-{expected}" in cls.split()
    assert cells[("depth.test", "moderngl/softpipe")][0] == "not-run"
    assert cells[("texture.bilinear", "moderngl/llvmpipe")][0] == "crash"


def test_family_rollup_is_worst_child(report):
    cells = parse_html(report / "index.html").cells
    expected = {("core", "numba/numba"): "pass", ("core", "moderngl/llvmpipe"): "warn",
                ("core", "moderngl/softpipe"): "fail", ("texture", "numba/numba"): "unsupported",
                ("texture", "moderngl/llvmpipe"): "crash", ("texture", "moderngl/softpipe"): "timeout",
                ("fragment", "numba/numba"): "fail", ("fragment", "moderngl/llvmpipe"): "pass",
                ("fragment", "moderngl/softpipe"): "error"}
    for (fam, col), status in expected.items():
        assert cells[(f"family:{fam}", col)][0] == status, (fam, col)


def test_rollup_matches_results_worst_and_orders_expectation_statuses():
    for combo in (["pass", "warn"], ["pass", "fail", "timeout"], ["skip", "unsupported"], ["crash", "error"],
                  ["skip", "pass"], ["unsupported"]):
        assert st.rollup(combo) == cres.worst(combo)
    assert st.rollup(["pass", "expected-fail"]) == "expected-fail"
    assert st.rollup(["expected-fail", "fail"]) == "fail"
    assert st.rollup(["unexpected-pass", "warn", "flake"]) == "unexpected-pass"
    assert st.rollup(["not-run", "pass"]) == "pass"
    assert st.rollup(["not-run"]) == "not-run"


def test_conformance_percentage_per_column(report):
    text = (report / "index.html").read_text()
    # numba: judged = mesh, depth.test, depth.precision, fog (fail) -> 3/4; texture unsupported, blend skip.
    head = re.search(r'data-column="numba/numba"[^>]*>.*?<span class="conf">([^<]*)<small>([^<]*)</small>',
                     text, re.S)
    assert head.group(1).strip() == "75%" and head.group(2).strip() == "3/4"
    softpipe = re.search(r'data-column="moderngl/softpipe"[^>]*>.*?<span class="conf">([^<]*)<small>([^<]*)</small>',
                         text, re.S)
    assert softpipe.group(2).strip() == "2/5"   # depth.test not run: not judged


def test_cells_link_to_feature_pages_with_pictures(report):
    html = parse_html(report / "index.html")
    link = html.links[("depth.precision", "moderngl/softpipe")]
    assert link == feature_page_name("depth.precision", "moderngl", "softpipe")
    page = report / link
    assert page.exists()
    feature = parse_html(page)
    assert feature.images, "the failing page shows pictures"
    for src in feature.images:
        assert not src.startswith(("/", "file:", "http")), src          # relative: the folder can move
        assert (page.parent / src).resolve().is_file(), src
    text = page.read_text()
    for kind in ("reference", "output", "diff", "mask"):
        assert f".{kind}.png" in text
    assert "conformance replay" in text and "--driver softpipe" in text
    assert "Minimal failing scene" in text and "&lt;script&gt;" in text and HOSTILE_NAME not in text
    assert "one d16 step" in text                   # the policy's reason
    assert (report / "features" / "plots").is_dir()
    assert ("depth.test", "moderngl/softpipe") not in html.links   # not run: nothing to link


def test_high_ambiguity_is_reported_per_cell_and_flagged_per_example(report):
    """A pass where half the pixels are ambiguous tested little: the summary, the matrix and the
    feature page say so."""
    rows = {(r["feature"], r["backend"], r["driver"]): r for r in json.loads((report / "summary.json").read_text())["rows"]}
    row = rows[("depth.precision", "moderngl", "llvmpipe")]
    assert row["high_ambiguity_examples"] == 1
    assert row["worst"]["ambiguous_fraction"] == 0.54 and row["median"]["ambiguous_fraction"] == pytest.approx(0.275)
    assert row["most_ambiguous_example"]["name"] == "example-0"
    assert rows[("depth.precision", "numba", "numba")]["high_ambiguity_examples"] == 0
    index = (report / "index.html").read_text()
    marked = re.findall(r'data-column="([^"]+)" title="([^"]*)">\s*<a [^>]*>.*?<span class="amb" data-high-ambiguity="(\d+)">◐(\d+)</span>',
                        index)
    assert [(col, n) for col, _, n, _ in marked] == [("moderngl/llvmpipe", "1")]
    assert "1 of 2 examples tested little (over 25% of their pixels ambiguous; most: 54%)" in marked[0][1]
    page = (report / feature_page_name("depth.precision", "moderngl", "llvmpipe")).read_text()
    assert re.search(r'id="ambiguity">median 27.5%, most 54.0%; <span class="amb-note">◐ 1 of 2 examples tested little', page)
    notes = re.findall(r'<div class="amb-note high-ambiguity">(.*?)</div>', page)
    assert len(notes) == 1 and notes[0].startswith("◐ 54.0% of the pixels are ambiguous (over 25%)")
    assert "most ambiguous" in page and 'class="num high-ambiguity"' in page
    calm = (report / feature_page_name("depth.precision", "numba", "numba")).read_text()
    assert "high-ambiguity" not in calm and "tested little" not in calm


def test_cli_table_shows_the_ambiguous_share_and_the_examples_that_tested_little(report):
    from conformance.harness.runner import format_table
    text = format_table(json.loads((report / "summary.json").read_text()))
    lines = {tuple(re.split(r"\s{2,}", line.strip())[:2]): line for line in text.splitlines()}
    assert lines[("depth.precision", "moderngl/llvmpipe")].rstrip().endswith("  54% ◐1")
    assert lines[("depth.precision", "numba/numba")].rstrip().endswith("  1%")
    assert "ambiguous = the largest share of ambiguous pixels in an example; ◐N = N examples over 25%, " \
           "which tested little" in text


def test_section_column_links_to_the_lecture_page(report):
    index = (report / "index.html").read_text()
    cell = re.search(r'data-feature="depth.test">.*?<td class="sec">(.*?)</td>', index).group(1)
    assert cell == '<a href="lecture.html#visibility">§ Visibility</a>'
    assert '<a href="lecture.html#textures">§ Textures</a>' in index
    lecture = (report / "lecture.html").read_text()
    for anchor in ("visibility", "textures", "mesh-representation", "fog", "transparency"):
        assert f'id="{anchor}"' in lecture, anchor
    assert "z-fighting" in lecture.lower() and "T·P" in lecture
    page = (report / feature_page_name("depth.test", "numba", "numba")).read_text()
    assert '<a href="../lecture.html#visibility">§ Visibility</a>' in page


def test_feature_page_for_every_row(report):
    summary = json.loads((report / "summary.json").read_text())
    for row in summary["rows"]:
        assert (report / feature_page_name(row["feature"], row["backend"], row["driver"])).is_file()
    examples = (report / feature_page_name("fog.linear", "numba", "numba")).read_text()
    assert examples.count('<tr><td class="num">') == 2      # one table row per example


def test_run_page_has_identities_and_versions(report):
    text = (report / "run.html").read_text()
    for needle in ("softpipe renderer", "subpixel_bits", "numpy", "1.26.0", "testhost", "conformance run --seed 1"):
        assert needle in text, needle


def test_no_network_assets(report):
    for page in [report / "index.html", report / "run.html", *(report / "features").glob("*.html")]:
        text = page.read_text()
        assert not re.search(r'(src|href)="(https?:)?//', text), page


def test_junit(report):
    """One testcase per case: each directed case, and the search of a cell (its generated and
    minimal examples), the feature id in the classname after the column's."""
    root = ET.parse(report / "junit.xml").getroot()
    cases = root.findall(".//testcase")
    expected = sum(sum(1 for r in rs if r[1] == "directed") + any(r[1] != "directed" for r in rs)
                   for rs in PLAN.values())
    assert len(cases) == expected == int(root.get("tests")) == 23
    by = {(c.get("classname"), c.get("name")): c for c in cases}
    fail = by[("conformance.moderngl.softpipe.depth.precision", "search")]
    failure = fail.find("failure")
    assert failure is not None and failure.get("type") == "fail"
    assert "conformance replay" in failure.get("message") and "40 bad px" in failure.get("message")
    assert len(list(by[("conformance.moderngl.softpipe.depth.precision", "example-0")])) == 0   # its directed case passed
    assert by[("conformance.moderngl.llvmpipe.texture.bilinear", "search")].find("failure").get("type") == "crash"
    assert by[("conformance.moderngl.softpipe.texture.bilinear", "example-0")].find("failure").get("type") == "timeout"
    assert by[("conformance.moderngl.softpipe.fog.linear", "example-0")].find("error") is not None
    assert by[("conformance.numba.numba.texture.bilinear", "example-0")].find("skipped") is not None
    assert by[("conformance.numba.numba.blend.alpha", "example-0")].find("skipped") is not None
    assert len(list(by[("conformance.numba.numba.mesh.triangles", "search")])) == 0   # a plain pass
    assert int(root.get("failures")) == 4 and int(root.get("errors")) == 1 and int(root.get("skipped")) == 2
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["conformance.numba.numba", "conformance.moderngl.llvmpipe",
                                               "conformance.moderngl.softpipe"]


def test_expectations_at_report_time(tmp_path):
    out = make_results(tmp_path / "run")
    exp = Expectations([Expectation("depth.precision", "fail", driver="softpipe", reason="4 subpixel bits"),
                        Expectation("mesh.triangles", "fail", backend="numba", reason="stale")])
    write_all(out, features=FEATURES, expectations=exp)
    cells = parse_html(out / "index.html").cells
    assert cells[("depth.precision", "moderngl/softpipe")][0] == "expected-fail"
    assert cells[("mesh.triangles", "numba/numba")][0] == "unexpected-pass"
    root = ET.parse(out / "junit.xml").getroot()
    by = {(c.get("classname"), c.get("name")): c for c in root.findall(".//testcase")}
    xf = by[("conformance.moderngl.softpipe.depth.precision", "search")]
    assert xf.find("failure") is None and "4 subpixel bits" in xf.find("system-out").text
    # the feature-level entry expects the feature to fail: its passing directed case stays a pass
    assert len(list(by[("conformance.moderngl.softpipe.depth.precision", "example-0")])) == 0
    # and where no case fails, every case is the stale entry's unexpected pass
    for name in ("example-0", "search"):
        assert by[("conformance.numba.numba.mesh.triangles", name)].find("failure").get("type") == "unexpected-pass"


def test_case_level_expectations_at_report_time(tmp_path):
    """An entry naming FEATURE/CASE maps that case; the feature row takes its cases' worst."""
    out = make_results(tmp_path / "run")
    exp = Expectations([Expectation("depth.precision/search", "fail", driver="softpipe", reason="d16 on softpipe"),
                        Expectation("fog.linear/example-0", "fail", backend="numba", reason="fog bug"),
                        Expectation("mesh.triangles/search", "fail", backend="numba", reason="stale case")])
    write_all(out, features=FEATURES, expectations=exp)
    cells = parse_html(out / "index.html").cells
    assert cells[("depth.precision", "moderngl/softpipe")][0] == "expected-fail"
    assert cells[("fog.linear", "numba/numba")][0] == "expected-fail"
    assert cells[("mesh.triangles", "numba/numba")][0] == "unexpected-pass"    # a stale case entry
    assert cells[("mesh.triangles", "moderngl/llvmpipe")][0] == "pass"         # backend numba only
    root = ET.parse(out / "junit.xml").getroot()
    by = {(c.get("classname"), c.get("name")): c for c in root.findall(".//testcase")}
    assert "d16 on softpipe" in by[("conformance.moderngl.softpipe.depth.precision", "search")].find("system-out").text
    assert by[("conformance.numba.numba.mesh.triangles", "search")].find("failure").get("type") == "unexpected-pass"
    assert len(list(by[("conformance.numba.numba.mesh.triangles", "example-0")])) == 0
    # a case entry for another case does not hide a failure
    exp = Expectations([Expectation("depth.precision/example-0", "fail", driver="softpipe", reason="wrong case")])
    summary = cres.summarize(cres.read_records(out), cres.read_run(out), exp)
    row = next(r for r in summary["rows"] if (r["feature"], r["driver"]) == ("depth.precision", "softpipe"))
    assert row["status"] == "fail" and summary["unexpected"] >= 1


def test_registry_is_optional(tmp_path):
    """Without feature metadata the report still renders, grouping by the id's family."""
    out = make_results(tmp_path / "run")
    write_all(out)
    cells = parse_html(out / "index.html").cells
    assert cells[("family:texture", "moderngl/llvmpipe")][0] == "crash"


def test_interrupted_run_without_summary(tmp_path):
    out = make_results(tmp_path / "run")
    (out / "summary.json").unlink()
    with open(out / "results.jsonl", "a") as fh:
        fh.write('{"feature": "cut sho')                      # a line cut short by a kill
    write_all(out, features=FEATURES)
    text = (out / "index.html").read_text()
    assert "summary.json is missing" in text


def _plan_with(changes: dict, drop=(), add=None):
    plan = {k: list(v) for k, v in PLAN.items() if k not in drop}
    plan.update(changes)
    plan.update(add or {})
    return plan


def test_compare_runs_categories(tmp_path):
    a = make_results(tmp_path / "a")
    b = make_results(tmp_path / "b", plan=_plan_with(
        {("mesh.triangles", "numba", "numba"): [("fail", "directed", 0.9, 20)],           # regression
         ("fog.linear", "numba", "numba"): [("pass", "directed", 0.99, 0)],               # fix
         ("blend.alpha", "moderngl", "llvmpipe"): [("pass", "directed", 0.90, 0)]},       # ssim moved
        drop=[("blend.alpha", "moderngl", "softpipe")],                                   # removed
        add={("depth.test", "moderngl", "softpipe"): [("pass", "directed", 1.0, 0)]}))    # new
    result = compare_runs(a, b)
    keys = {cat: {(e["feature"], e["column"]) for e in result[cat]} for cat in
            ("regressions", "fixes", "new", "removed", "changed_metrics")}
    assert keys["regressions"] == {("mesh.triangles", "numba/numba")}
    assert keys["fixes"] == {("fog.linear", "numba/numba")}
    assert keys["new"] == {("depth.test", "moderngl/softpipe")}
    assert keys["removed"] == {("blend.alpha", "moderngl/softpipe")}
    assert keys["changed_metrics"] == {("blend.alpha", "moderngl/llvmpipe")}
    assert result["regressions"][0]["before"] == "pass" and result["regressions"][0]["after"] == "fail"
    text = format_comparison(result)
    assert "regressions (1):" in text and "pass → fail" in text and "mesh.triangles" in text
    page = write_compare_html(result, tmp_path / "cmp" / "compare.html")
    html = page.read_text()
    assert "mesh.triangles" in html and 'id="regressions"' in html
    same = compare_runs(a, a)
    assert all(same["counts"][c] == 0 for c in same["counts"]) and same["unchanged"] == len(PLAN)


def test_small_metric_changes_are_not_reported(tmp_path):
    a = make_results(tmp_path / "a")
    b = make_results(tmp_path / "b", plan=_plan_with(
        {("blend.alpha", "moderngl", "llvmpipe"): [("pass", "directed", 0.975, 0)],       # < SSIM_CHANGE
         ("depth.precision", "moderngl", "softpipe"): [("fail", "generated", 0.91, 42)]}))  # 40 -> 42 px
    assert compare_runs(a, b)["changed_metrics"] == []


@pytest.mark.parametrize("damage, message", [
    (lambda d: (d / "summary.json").write_text("{not json"), "summary.json: not valid JSON"),
    (lambda d: (d / "summary.json").write_text('{"schema": "other/9", "rows": []}'), "schema is 'other/9'"),
    (lambda d: (d / "summary.json").write_text('{"schema": "conformance-results/1", "rows": [{"feature": "x"}]}'),
     "rows[0]: 'backend' missing"),
    (lambda d: [p.unlink() for p in (d / "summary.json", d / "results.jsonl")], "not a results folder"),
])
def test_malformed_folder_is_one_line_error(tmp_path, damage, message):
    good = make_results(tmp_path / "good")
    bad = make_results(tmp_path / "bad")
    damage(bad)
    with pytest.raises(ResultsError) as info:
        compare_runs(good, bad)
    assert message in str(info.value) and "\n" not in str(info.value)
    assert isinstance(info.value, ValueError)


def test_missing_folder_is_an_error(tmp_path):
    with pytest.raises(ResultsError, match="no such results folder"):
        compare_runs(tmp_path / "nope", tmp_path / "nope")


def test_feature_metadata_from_objects_registry_and_fallback(monkeypatch):
    from types import SimpleNamespace

    from conformance.judge import Policy
    from reports import catalogue

    feat = SimpleNamespace(id="fog.exp", family="fragment", section="Fog", description="exp fog",
                           policy=Policy(ssim_min=0.9, reasons="perceptual"))
    meta = catalogue.normalise("fog.exp", feat)
    assert meta["policy"]["ssim_min"] == 0.9 and meta["policy"]["reasons"] == "perceptual" and meta["known"]
    fake = [SimpleNamespace(id=i, family=fam, section="S", description="", policy=None)
            for i, fam in (("texture.wrap", "texture"), ("mesh.fan", "core"), ("mesh.strip", "core"))]
    import conformance.features as registry
    monkeypatch.setattr(registry, "all_features", lambda: fake)
    metas = catalogue.feature_metadata(["texture.wrap", "weird.thing", "mesh.strip", "mesh.fan"])
    assert list(metas) == ["mesh.fan", "mesh.strip", "texture.wrap", "weird.thing"]   # catalogue order
    assert metas["weird.thing"]["family"] == "other" and not metas["weird.thing"]["known"]

    def broken():
        raise ImportError("conformance.features.core is being written")
    monkeypatch.setattr(registry, "all_features", broken)
    metas = catalogue.feature_metadata(["texture.wrap", "mesh.fan"])
    assert [m["family"] for m in metas.values()] == ["core", "texture"]


def test_plots_in_worker_processes_and_cached(tmp_path):
    from reports import plots
    series = plots.plot_series([{"status": "pass", "metrics": {"ssim": 0.99, "max_abs": 0.01}},
                                {"status": "fail", "metrics": {"ssim": 0.8, "max_abs": float("nan")}},
                                {"status": "crash", "metrics": {}}])
    assert series == {"ssim": [[0.99], [0.8]], "max_abs": [[0.01], []]}
    jobs = [(series, tmp_path / f"p{i}.png", 0.9) for i in range(4)] + [
        ({"ssim": [[], []], "max_abs": [[], []]}, tmp_path / "empty.png", None)]
    assert plots.draw_plots(jobs, workers=2) == [True] * 4 + [False]
    assert not (tmp_path / "empty.png").exists()
    with Image.open(tmp_path / "p0.png") as img:
        assert img.width > 300 and img.text[plots.KEY_FIELD] == plots.plot_key(series, 0.9)
    before = (tmp_path / "p0.png").stat().st_mtime_ns
    assert plots.draw_plots(jobs[:1], workers=1) == [True]
    assert (tmp_path / "p0.png").stat().st_mtime_ns == before          # unchanged data: not redrawn


def test_an_expected_failure_keeps_its_status_everywhere(tmp_path):
    """The issue's texture.mipmap after `baseline`: two failing cases expected, a warning search. The
    feature is an expected failure in summary.json, the table, the matrix, "Needs attention" (as
    known, in its own colour) and junit.xml's properties; never `warn`, never conforming; exit 0."""
    from conformance.harness.runner import format_table
    plan = dict(PLAN)
    plan[("texture.bilinear", "moderngl", "llvmpipe")] = [("fail", "directed", 0.8, 30), ("fail", "directed", 0.7, 9),
                                                         ("warn", "generated", 0.98, 0)]
    out = make_results(tmp_path / "run", plan=plan)
    exp = Expectations([Expectation(f"texture.bilinear/example-{i}", "fail", backend="moderngl", driver="llvmpipe",
                                    reason="baseline: known") for i in (0, 1)])
    summary = cres.summarize(cres.read_records(out), cres.read_run(out), exp)
    row = next(r for r in summary["rows"] if (r["feature"], r["driver"]) == ("texture.bilinear", "llvmpipe"))
    assert (row["status"], row["actual_status"]) == ("expected-fail", "fail")
    totals = summary["totals"]["moderngl/llvmpipe"]
    assert (totals["passed"], totals["judged"]) == (5, 6)       # all but texture.bilinear
    line = next(l for l in format_table(summary).splitlines() if l.startswith("texture.bilinear  moderngl/llvmpipe"))
    assert line.split()[2] == "expected-fail"
    write_all(out, features=FEATURES, expectations=exp)
    cells = parse_html(out / "index.html").cells
    assert cells[("texture.bilinear", "moderngl/llvmpipe")] == ("expected-fail", "cell st-expected-fail")
    html = (out / "index.html").read_text(encoding="utf-8")
    problems = html[html.index('id="problems"'):]
    assert re.search(r'<td class="st-expected-fail"[^>]*data-known="yes">expected fail <small>\(known: recorded fail\)',
                     problems)
    matrix = html[html.index('data-column="moderngl/llvmpipe"'):]
    assert "<small>5/6</small>" in matrix.split("</th>")[0]
    root = ET.parse(out / "junit.xml").getroot()
    case = next(c for c in root.findall(".//testcase")
                if (c.get("classname"), c.get("name")) == ("conformance.moderngl.llvmpipe.texture.bilinear", "example-0"))
    props = {p.get("name"): p.get("value") for p in case.iter("property")}
    assert props == {"status": "expected-fail", "recorded": "fail"} and case.find("failure") is None
    from conformance.results.expectations import is_unexpected
    assert not is_unexpected(row["status"])           # only the exit code follows the expectation


def test_compare_says_when_the_runs_differ_in_settings(tmp_path):
    """A regression that comes only from --profile (or seed, size, expectations) is shown with a note
    saying how the runs differ, before the categories."""
    a = make_results(tmp_path / "a")
    b = make_results(tmp_path / "b", seed=2, plan=_plan_with({("mesh.triangles", "numba", "numba"):
                                                              [("fail", "directed", 0.9, 20)]}))
    run = cres.read_run(b)
    cres.write_json_atomic(b / cres.RUN, dict(run, profiles=["gl"], size=32))
    summary = json.loads((b / cres.SUMMARY).read_text())
    cres.write_json_atomic(b / cres.SUMMARY, dict(summary, expectations={"path": "known.toml", "entries": 2}))
    result = compare_runs(a, b)
    assert result["counts"]["regressions"] == 1
    text = format_comparison(result)
    notes = [line for line in text.splitlines() if line.startswith("  note: ")]
    assert notes[:3] == ["  note: the runs differ in seed (1 → 2): status and metric changes may come from "
                         "different examples, not from the renderer",
                         "  note: the runs differ in size (16 → 32): status and metric changes may come from "
                         "different examples, not from the renderer",
                         "  note: the runs differ in profile (exact → gl): status and metric changes may come from "
                         "a different judging profile, not from the renderer"]
    assert "  note: the runs differ in expectations (none → known.toml (2 entries))" in text
    assert text.index("note: the runs differ in profile") < text.index("regressions (1):")


def test_a_crash_row_shows_no_worst_metrics_of_its_passing_examples(report):
    """texture.bilinear on llvmpipe: a pass (SSIM 0.99, 0 bad px) and a crash. The crash gave no
    picture, so neither the table nor the matrix cell may show the pass's numbers as the row's worst."""
    from conformance.harness.runner import format_table
    text = format_table(json.loads((report / "summary.json").read_text()))
    line = next(l for l in text.splitlines() if l.startswith("texture.bilinear  ") and "moderngl/llvmpipe" in l)
    assert re.split(r"\s{2,}", line.strip())[2:6] == ["crash", "2", "-", "-"]
    html = (report / "index.html").read_text(encoding="utf-8")
    cell = re.search(r'<td class="cell st-crash" data-status="crash" data-column="moderngl/llvmpipe".*?</td>', html, re.S)
    assert cell and "0.990" not in cell.group(0) and "2 · –" in cell.group(0)


def test_the_histogram_of_ssims_near_one_has_plain_tick_labels():
    """SSIMs of 0.99999 and 1.0 used to be labelled `1e−6+9.9999e−1` (an offset); now plain decimals."""
    from reports.plots import figure
    fig = figure({"ssim": ([1.0, 0.99999, 1.0], []), "max_abs": ([0.0, 0.0039], [])})
    fig.canvas.draw()
    for ax in fig.axes:
        assert ax.xaxis.get_offset_text().get_text() == ""
        labels = [t.get_text().replace("−", "-") for t in ax.get_xticklabels() if t.get_text()]
        assert labels and all(len(label) <= 6 and float(label) == float(label) for label in labels), labels
