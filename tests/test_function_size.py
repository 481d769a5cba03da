"""No function in the renderers (reference/, backends/) or the judge (conformance/judge.py) is over
MAX_LINES lines or MAX_PARAMS parameters (self and cls not counted): a function that long, or
that needs that much passed in, does several stages' work and wants splitting (DEVELOPERS.md).

ALLOWED was the list of functions over the limits while issue 19 split the renderers; it is
empty now, and the test still fails for any function over a limit, for an allowed one that grew,
and for an entry that no longer offends (so the list can only shrink).
"""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 80
MAX_PARAMS = 12
SCANNED = ("reference", "backends", "conformance/judge.py")

# "path::qualified name": (lines, parameters) when this list was made. Remove an entry when its
# function is split; never add one.
ALLOWED: dict = {}


def _functions(tree, prefix=""):
    """(qualified name, lines, parameters) of every function, methods and nested ones included."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            a = node.args
            names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs] + [x.arg for x in (a.vararg, a.kwarg) if x]
            params = len([n for n in names if n not in ("self", "cls")])
            yield prefix + node.name, node.end_lineno - node.lineno + 1, params
            yield from _functions(node, f"{prefix}{node.name}.")
        elif isinstance(node, ast.ClassDef):
            yield from _functions(node, f"{prefix}{node.name}.")


def _sizes() -> dict:
    files = []
    for entry in SCANNED:
        path = ROOT / entry
        files += sorted(path.rglob("*.py")) if path.is_dir() else [path]
    return {f"{f.relative_to(ROOT)}::{name}": (lines, params)
            for f in files for name, lines, params in _functions(ast.parse(f.read_text(encoding="utf-8")))}


def _offends(lines, params) -> bool:
    return lines > MAX_LINES or params > MAX_PARAMS


def test_the_walk_sees_methods_nested_functions_and_parameters():
    tree = ast.parse("class A:\n    def m(self, a, *b, c, **d):\n        def inner(x):\n            pass\n")
    assert list(_functions(tree)) == [("A.m", 3, 4), ("A.m.inner", 2, 1)]
    assert "conformance/judge.py::judge" in _sizes()
    long = "def f():\n" + "    x = 1\n" * MAX_LINES
    wide = "def g(" + ", ".join(f"a{i}" for i in range(MAX_PARAMS + 1)) + "):\n    pass\n"
    sizes = {name: (n, p) for name, n, p in _functions(ast.parse(long + wide))}
    assert _offends(*sizes["f"]) and _offends(*sizes["g"])
    assert not _offends(MAX_LINES, MAX_PARAMS)


def test_no_new_function_over_the_limits():
    found = {name: size for name, size in _sizes().items() if _offends(*size)}
    new = {name: size for name, size in found.items() if name not in ALLOWED}
    grew = {name: (ALLOWED[name], size) for name, size in found.items()
            if name in ALLOWED and (size[0] > max(ALLOWED[name][0], MAX_LINES) or size[1] > max(ALLOWED[name][1], MAX_PARAMS))}
    assert new == {}, f"over {MAX_LINES} lines or {MAX_PARAMS} parameters: split them: {new}"
    assert grew == {}, f"allowed functions that grew (allowed, now): {grew}"


def test_the_allow_list_only_names_current_offenders():
    sizes = _sizes()
    stale = sorted(name for name in ALLOWED if name not in sizes or not _offends(*sizes[name]))
    assert stale == [], f"no longer over the limits (or gone): remove from ALLOWED: {stale}"
