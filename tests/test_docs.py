"""The repository's docs stand alone and say what the code does: no pointer outside the
repository, the lecture summary covers every cited section, the README's commands and figures are
the real ones, and the docs' examples work as written."""
import re
import shlex
import types
from pathlib import Path

import numpy as np
import pytest

from conformance.harness.cli import build_parser
from conformance.judge import judge
from conformance.results.expectations import load as load_expectations
from conformance.features import all_features, families, get
from conformance.contract.scene import Pass, Scene, Target
from reports import lecture
from tests.conftest import load_summary, rows_by_feature, run_cli

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
SEARCHED = ("README.md", "docs", "conformance", "reference", "backends", "reports", "tests", "bench", ".ci",
            "pyproject.toml")
# Pointers to the team's notes beside the repository, which users never get.
OUTSIDE = re.compile(r"\.\./shared|shared/|DESIGN|CATALOGUE\.md|lecture-en")


def _files():
    for name in SEARCHED:
        path = ROOT / name
        candidates = [path] if path.is_file() else sorted(path.rglob("*"))
        for f in candidates:
            if f.is_file() and f.suffix in (".py", ".md", ".toml", ".html", "") and f != Path(__file__) \
                    and "__pycache__" not in f.parts:
                yield f


def _code_block_after(text: str, marker: str, lang: str = "") -> str:
    match = re.search(re.escape(marker) + r".*?```" + lang + r"\n(.*?)```", text, re.S)
    assert match, f"no ```{lang} block after {marker!r}"
    return match.group(1)


def test_nothing_points_outside_the_repository():
    hits = [f"{f.relative_to(ROOT)}:{n}: {line.strip()}" for f in _files()
            for n, line in enumerate(f.read_text(encoding="utf-8", errors="replace").splitlines(), 1)
            if OUTSIDE.search(line)]
    assert hits == []


def test_lecture_table_lists_every_feature_under_its_sections():
    text = (DOCS / "lecture.md").read_text(encoding="utf-8")
    table = dict(re.findall(r"^\| \[([^\]]+)\]\(#[^)]+\) \| (.*) \|$", text, flags=re.M))
    registered = {f.id: f for f in all_features()}
    for feature in registered.values():
        for section in lecture.sections(feature.section):
            row = table.get(section, "")
            assert f"`{feature.id}`" in row and not row.startswith("planned"), (feature.id, section, row)
    for section, row in table.items():
        for fid in re.findall(r"`([a-z_]+\.[a-z_]+)`", row):
            assert (fid in registered) != row.startswith("planned:"), (section, fid)
    _, anchors = lecture.render()
    assert {lecture.anchor(s) for s in table} <= anchors


# ------------------------------------------------------------------ docs/backends.md's skeleton

def _skeleton():
    code = _code_block_after((DOCS / "backends.md").read_text(encoding="utf-8"), "A minimal skeleton", "python")
    module = types.ModuleType("docs_skeleton")
    exec(compile(code, "docs/backends.md", "exec"), module.__dict__)
    return module.MyRenderer()


def test_docs_skeleton_renderer_gets_a_meaningful_first_verdict():
    from reference import render
    renderer = _skeleton()
    empty = Scene(target=Target(width=32, height=32), passes=(Pass(),))
    verdict = judge(render(empty, renderer.precision()), renderer.render(empty), get("mesh.triangles").policy)
    assert verdict.status == "pass", verdict.reason            # nothing to draw, nothing wrong
    for fid in sorted(renderer.capabilities()):
        feature = get(fid)
        for name, scene in feature.directed(32):
            exp = render(scene, renderer.precision())
            verdict = judge(exp, renderer.render(scene), feature.policy)
            clear = np.asarray(scene.target.clear_color, np.float64)
            covered = np.any(np.abs(exp.color_candidates - clear) > 1e-6, axis=(0, 3))   # any candidate drawn
            assert not (verdict.bad_mask & ~covered).any(), f"{fid}/{name}: bad pixels where nothing is drawn"
            assert "only alpha is off" not in verdict.reason, f"{fid}/{name}: {verdict.reason}"
            if verdict.status != "pass":
                assert verdict.bad_mask.sum() < verdict.bad_mask.size or covered.all(), f"{fid}/{name}"


def test_docs_skeleton_quoted_reason_is_what_the_judge_says():
    from reference import render
    renderer = _skeleton()
    feature = get("mesh.triangles")
    _, scene = feature.directed(64)[0]
    verdict = judge(render(scene, renderer.precision()), renderer.render(scene), feature.policy)
    assert verdict.reason.split(", ", 2)[0] in (DOCS / "backends.md").read_text(encoding="utf-8")
    assert verdict.reason.rsplit(", ", 1)[0] in (DOCS / "backends.md").read_text(encoding="utf-8")


# ------------------------------------------------------------------ docs/reports.md

def test_reports_md_names_only_the_families_that_exist():
    text = (DOCS / "reports.md").read_text(encoding="utf-8")
    match = re.search(r"grouped by family \((.*?)\)", text, re.S)
    assert match, "docs/reports.md: no 'grouped by family (...)'"
    named = re.findall(r"`([a-z]+)`", match.group(1).split(";")[0])       # before "; ... are planned"
    assert named == families()


# ------------------------------------------------------------------ README

def _readme() -> str:
    return README.read_text(encoding="utf-8")


def _sh_blocks(text: str) -> list:
    return re.findall(r"```sh\n(.*?)```", text, re.S)


def _command(block: str, program: str) -> list:
    """The argv of the first `program ...` command in a sh block (continuation lines joined)."""
    joined = block.replace("\\\n", " ")
    for part in re.split(r"&&|\n", joined):
        words = shlex.split(part)
        for i, w in enumerate(words):
            if w.endswith(program):
                return words[i + 1:]
    raise AssertionError(f"no {program} command in {block!r}")


def _quick_start_output(text: str):
    """(the example output block that follows the quick-start command, the paragraph after it)."""
    block = _sh_blocks(text)[0]
    rest = text[text.index(block) + len(block) + len("```"):]          # after the command's block
    match = re.search(r"\n```\n(.*?)```\n\n(.*?)\n\n", rest, re.S)
    assert match, "README: no example output after the quick-start command"
    return match.group(1), match.group(2)


def test_readme_test_command_is_what_ci_runs():
    block = next(b for b in _sh_blocks(_readme()) if "pytest" in b)
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    readme_pip = _command(block, "pip")
    readme_pytest = _command(block, "python")
    ci_pip = next(line for line in ci.splitlines() if "pip\" install" in line and ".[test]" in line)
    ci_pytest = next(line for line in ci.splitlines() if "-m pytest" in line)
    assert shlex.split(ci_pip)[1:] == ["install", "-q", *readme_pip[1:]] or shlex.split(ci_pip)[1:] == readme_pip
    assert shlex.split(ci_pytest)[1:] == readme_pytest
    # and the README says what .ci/run adds
    for extra in ("NUMBA_CACHE_DIR", "chromium"):
        assert extra in ci and extra in _readme()


def test_readme_says_the_browser_tests_need_chromium():
    text = _readme()
    assert "apt-get install chromium" in text and "tests/test_browser.py" in text
    assert re.search(r"without it[^.]*skipped", text, re.I)
    browser = (ROOT / "tests" / "test_browser.py").read_text(encoding="utf-8")
    assert re.search(r"apt-get install (-y )?chromium", browser)   # the skip message gives the same command


def test_readme_quick_start_timings_are_measured_on_a_named_machine():
    text = _readme()
    quick = _sh_blocks(text)[0]
    argv = _command(quick, "conformance")
    assert argv[0] == "run" and build_parser().parse_args(argv).command == "run"
    output, after = _quick_start_output(text)
    seconds = re.findall(r"; ([0-9.]+) s, \d+ reference compilations", output)
    assert len(seconds) == 1, "the example output ends with the run's time"
    assert "cold" in after and "warm" in after and "cores" in after, "say which run and which machine"
    assert f"{seconds[0]} s" in after


def test_readme_example_output_is_what_the_command_prints(tmp_path):
    """The README's example output is what its quick-start command prints, line by line: every row,
    every column, the notes and totals; only the run's own seconds and compilations may differ.

    The earlier version compared two rows' status, examples and SSIM, from a run of only those two
    features in this process, so the other 15 rows and 4 columns drifted unseen (issue 24). This
    one runs the README's command as a user does: the same words, a process of its own. After a
    change of numerics, `python -m tests.update_readme` rewrites the block from a real run."""
    import subprocess
    import sys
    from tests.update_readme import RESULTS_LINE, quick_start_argv
    text = _readme()
    argv = quick_start_argv(text)
    shown, _ = _quick_start_output(text)
    done = subprocess.run([sys.executable, "-m", "conformance", *argv], cwd=tmp_path, capture_output=True,
                          text=True, timeout=1800)
    assert done.returncode == 0, done.stderr[-2000:]
    mask = lambda output: RESULTS_LINE.sub("; N s, N reference compilations", output).splitlines()
    assert mask(done.stdout) == mask(shown), "README's quick-start output is stale: run `python -m tests.update_readme`"


def test_readme_shows_the_mesa_expectations_run():
    text = _readme()
    block = next((b for b in _sh_blocks(text) if "--expectations tests/expectations.toml" in b), None)
    assert block, "README: no run with --expectations tests/expectations.toml"
    args = build_parser().parse_args(_command(block, "conformance"))
    assert args.backend == "moderngl" and set(args.driver.split(",")) >= {"llvmpipe", "softpipe"}
    section = text[text.index(block):]
    for entry in load_expectations(ROOT / "tests" / "expectations.toml").entries:
        label = {"fail": "expected fail", "flake": "flake"}[entry.status]
        assert re.search(rf"`{re.escape(entry.feature)}`[^\n]*{entry.driver}[^\n]*{label}", section), entry.feature


@pytest.mark.parametrize("doc", sorted(p.name for p in DOCS.glob("*.md")))
def test_docs_link_only_to_files_that_exist(doc):
    text = (DOCS / doc).read_text(encoding="utf-8")
    for target in re.findall(r"`(docs/[a-z_]+\.md)`", text):
        assert (ROOT / target).is_file(), f"{doc}: {target}"


def test_backends_md_lists_every_attribute_of_the_scene():
    """A plugin author learns from docs/backends.md, not from conformance/contract/, what a Scene holds:
    every dataclass of the contract's scene modules, each with every one of its fields, and a
    docs/spec.md section that exists."""
    import dataclasses
    import inspect
    from conformance.contract import advanced, fragment, scene, texture
    text = (DOCS / "backends.md").read_text(encoding="utf-8")
    table = {m.group(1): (m.group(2), m.group(3)) for m in
             re.finditer(r"^\| `([A-Za-z]+)` \| (.*) \| (.*) \|$", text, flags=re.M)}
    spec = (DOCS / "spec.md").read_text(encoding="utf-8")
    for module in (scene, texture, fragment, advanced):
        for name, cls in inspect.getmembers(module, dataclasses.is_dataclass):
            if cls.__module__ != module.__name__:
                continue
            assert name in table, f"docs/backends.md: no row for {name}"
            attributes, sections = table[name]
            listed = re.findall(r"`([a-z_0-9]+)`", attributes)
            assert {f.name for f in dataclasses.fields(cls)} <= set(listed), name
            for section in sections.split(", "):
                assert re.search(rf"^## {re.escape(section)}\b", spec, flags=re.M), (name, section)
