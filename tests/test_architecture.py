"""The layers as import contracts (pyproject.toml, docs/architecture.md): lint-imports keeps them,
a backend that imports the reference breaks them, the documented import paths still work, and
the tree and docs/architecture.md agree."""
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINT_IMPORTS = Path(sys.executable).parent / "lint-imports"     # import-linter, from the test extras
PACKAGES = ("conformance", "reference", "backends", "reports", "bench")
CATALOGUE_MAX_LINES = 500


def _lint(folder: Path) -> tuple:
    """(exit code, the report with its wrapped lines joined)."""
    assert LINT_IMPORTS.is_file(), f"{LINT_IMPORTS} is missing: pip install -e '.[test]'"
    done = subprocess.run([str(LINT_IMPORTS), "--no-cache", "--no-logo"], cwd=folder, capture_output=True,
                          text=True, timeout=300)
    return done.returncode, " ".join((done.stdout + done.stderr).split())


def test_lint_imports_keeps_every_contract():
    code, report = _lint(ROOT)
    contracts = len(re.findall(r"^\[\[tool\.importlinter\.contracts\]\]", (ROOT / "pyproject.toml").read_text(),
                               flags=re.M))
    assert code == 0, report
    assert f"Contracts: {contracts} kept, 0 broken." in report, report
    assert contracts >= 7


def test_a_backend_that_imports_the_reference_breaks_the_contracts(tmp_path):
    for name in PACKAGES:
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    planted = tmp_path / "backends" / "numba_backend" / "backend.py"
    planted.write_text(planted.read_text() + "\nimport reference  # planted: the one import the rule forbids\n")
    code, report = _lint(tmp_path)
    assert code == 1, report
    assert "The reference and the backends are independent: they share only the contract BROKEN" in report
    assert "backends.numba_backend.backend -> reference" in report


def test_documented_import_paths_name_the_contract_itself():
    import backends.base
    import conformance.expectations
    import conformance.precision
    import conformance.scene
    import reference
    from conformance.contract import expectation, frame, precision, scene
    from conformance.results import expectations
    assert conformance.scene.Scene is scene.Scene and conformance.scene.load_scene is scene.load_scene
    assert conformance.scene.SceneError is scene.SceneError and conformance.scene.DEPTH_FUNCS is scene.DEPTH_FUNCS
    assert conformance.precision.Precision is precision.Precision
    assert backends.base.Frame is frame.Frame
    assert reference.Expectation is expectation.Expectation
    assert conformance.expectations.apply is expectations.apply and conformance.expectations.load is expectations.load


def test_no_catalogue_module_is_over_500_lines():
    """A family grows by § sections, one module each: a module this long wants splitting."""
    long = {str(p.relative_to(ROOT)): n for p in (ROOT / "conformance" / "features").rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > CATALOGUE_MAX_LINES}
    assert long == {}


def test_architecture_md_matches_the_tree():
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    named = set(re.findall(r"`((?:conformance|reference|backends|reports)/[\w/.]*)`", text))
    placeholder = re.compile(r"[A-Z]{4,}")           # conformance/features/FAMILY/SECTION.py
    missing = sorted(p for p in named if not placeholder.search(p) and not (ROOT / p.rstrip("/")).exists())
    assert missing == [], f"docs/architecture.md names what does not exist: {missing}"
    children = [p for p in sorted((ROOT / "conformance").iterdir()) if p.name != "__pycache__"
                and (p.suffix == ".py" or (p / "__init__.py").is_file()) and p.name != "__init__.py"]
    families = [p for p in sorted((ROOT / "conformance" / "features").iterdir()) if (p / "__init__.py").is_file()]
    for path in children + families:
        rel = str(path.relative_to(ROOT)) + ("/" if path.is_dir() else "")
        short = path.name + ("/" if path.is_dir() else "")
        assert rel in text or f"`{short}`" in text or f"`{path.stem}." in text, f"docs/architecture.md: {rel}"


def test_every_contract_module_can_be_imported_first():
    """The contract's parts validate through contract/validation.py, below them all: no import
    circle, so a plugin may import texture.py (or any other) before scene.py."""
    for name in ("scene", "texture", "fragment", "advanced", "validation"):
        done = subprocess.run([sys.executable, "-c", f"import conformance.contract.{name}"], cwd=ROOT,
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, (name, done.stderr[-2000:])
