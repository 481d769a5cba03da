"""Bad input at every entrance: one line naming the file and the field, exit code 2, nothing written.

tests/data/bad/ holds hostile scene files; EXPECTED.json says what each message must contain.
The fuzz test mutates valid scene JSON at random and asserts the loader either accepts it or
raises SceneError, and that no renderer crashes on what it accepts.
"""
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conformance.contract.scene import Scene, SceneError
from tests.conftest import run_cli

BAD = Path(__file__).parent / "data" / "bad"
EXPECTED = json.loads((BAD / "EXPECTED.json").read_text())


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bad_scene_file_is_exit_2_naming_the_field(name, capsys, tmp_path):
    out = tmp_path / "replay"
    assert run_cli("replay", BAD / name, "--backend", "numba", "--out", out) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert str(BAD / name) in err and EXPECTED[name] in err, err
    assert not out.exists()


def test_bad_results_folder_for_report_and_compare(tmp_path, capsys):
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "results.jsonl").write_text('{"feature": 3}\n')
    assert run_cli("report", broken) == 2
    assert "results.jsonl" in capsys.readouterr().err
    assert run_cli("compare", broken, tmp_path / "missing") == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not (broken / "index.html").exists()


def test_bad_expectations_file(tmp_path, capsys):
    exp = tmp_path / "exp.toml"
    exp.write_text('[[expect]]\nfeature = "depth.test"\nstatus = "broken"\nreason = "x"\n')
    assert run_cli("run", "--features", "depth.test", "--expectations", exp, "--out", tmp_path / "o") == 2
    err = capsys.readouterr().err
    assert "exp.toml" in err and "status" in err
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- fuzzing the loader

SEED_SCENE = json.loads((BAD / "index_out_of_range.json").read_text())
SEED_SCENE["passes"][0]["draws"][0]["mesh"].pop("indices")

junk = st.one_of(st.none(), st.booleans(), st.integers(-2**40, 2**40), st.floats(allow_nan=True, allow_infinity=True),
                 st.text(max_size=5), st.lists(st.integers(-3, 3), max_size=4), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


ALL_PATHS = [p for p in _paths(SEED_SCENE) if p]


def _path_text(path) -> str:
    """('passes', 0, 'draws') -> 'passes[0].draws', as SceneError names fields."""
    text = ""
    for key in path:
        text += f"[{key}]" if isinstance(key, int) else (f".{key}" if text else key)
    return text


@st.composite
def mutants(draw):
    """(JSON text, the fields changed or removed, whether the text was cut short)."""
    data = json.loads(json.dumps(SEED_SCENE))
    touched = []
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(ALL_PATHS))
        node = data
        try:
            for key in path[:-1]:
                node = node[key]
            if draw(st.booleans()) and isinstance(node, dict):
                node.pop(path[-1], None)
            else:
                node[path[-1]] = draw(junk)
            touched.append(_path_text(path))
        except (KeyError, IndexError, TypeError):
            pass
    text = json.dumps(data)
    cut = draw(st.integers(0, 9)) == 0
    if cut:
        text = text[: draw(st.integers(0, len(text)))]
    return text, touched, cut


def mutated():
    return mutants().map(lambda m: m[0])


def _names_a_touched_field(error_path: str, touched: list) -> bool:
    """The message names the field changed, one inside it, or a sibling it broke (a removed
    `positions` makes `colors` too many): the named field's object holds or is a changed field."""
    parent = error_path.rsplit(".", 1)[0].rsplit("[", 1)[0] if ("." in error_path or "[" in error_path) else ""
    return any(t.startswith(error_path) or error_path.startswith(t) or (parent and t.startswith(parent))
               for t in touched)


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(mutants())
def test_loader_accepts_or_names_the_field(mutant):
    text, touched, cut = mutant
    try:
        Scene.from_json(text)
    except SceneError as exc:
        message = str(exc)
        assert message and "\n" not in message
        if exc.path == "" and cut:
            assert message.startswith("not valid JSON: "), message
            return
        assert exc.path and message.startswith(f"{exc.path}: "), message
        assert _names_a_touched_field(exc.path, touched), (message, touched)


@pytest.fixture(scope="module")
def renderers():
    """numba in this process and the reference."""
    from backends.numba_backend import NumbaBackend
    import reference
    from conformance.contract.precision import Precision
    return NumbaBackend(), lambda s: reference.render(s, Precision())


@pytest.fixture(scope="module")
def gl_worker():
    """A real GL driver in its worker; skips, saying why, where it cannot start (a failure under
    CONFORMANCE_REQUIRE_GL=1, tests/conftest.py)."""
    from conformance.harness.worker import BackendWorker, WorkerUnavailable
    gl = BackendWorker("moderngl", {"driver": "llvmpipe"})
    try:
        gl.start()
    except WorkerUnavailable as exc:
        gl.close()
        pytest.skip(f"moderngl/llvmpipe did not start: {exc}")
    yield gl
    gl.close()


def _accepted(text):
    try:
        return Scene.from_json(text)
    except SceneError:
        return None


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(mutated())
def test_accepted_scenes_never_crash_a_renderer(renderers, text):
    """About a quarter of the mutants are valid scenes; each must render everywhere."""
    from backends.base import Unsupported
    if (scene := _accepted(text)) is None:
        return
    nb, ref = renderers
    try:
        frame = nb.render(scene)
        assert frame.color.shape == (scene.target.height, scene.target.width, 4)
    except Unsupported:
        pass
    expectation = ref(scene)
    assert expectation.color.shape == (scene.target.height, scene.target.width, 4)


def test_an_oversized_texture_is_refused_before_its_texels_are_parsed(tmp_path, capsys, monkeypatch):
    """A texture over MAX_TEXELS in a file of megabytes: refused from its declared size, json never parses it."""
    from conformance.contract import scene as scene_module
    from conformance.contract.texture import MAX_TEXELS, PRESCAN_CHARS
    body = json.loads((BAD / "index_out_of_range.json").read_text())
    body["passes"][0]["draws"][0]["mesh"].pop("indices")
    body["textures"] = [{"name": "big", "size": [4096, 2048], "texels": "TEXELS"}]
    row = "[" + ",".join(["[0,0,0,255]"] * 4096) + "]"
    text = json.dumps(body).replace('"TEXELS"', "[" + ",".join([row] * (PRESCAN_CHARS // len(row) + 1)) + "]")
    path = tmp_path / "big.json"
    path.write_text(text)

    class NoParsing:
        JSONDecodeError = json.JSONDecodeError

        @staticmethod
        def loads(_):
            raise AssertionError("the texels were parsed")
    monkeypatch.setattr(scene_module, "json", NoParsing)
    assert run_cli("replay", path, "--backend", "numba") == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"conformance: error: {path}: textures: the size [4096, 2048] at character ")
    assert err.endswith(f": {4096 * 2048} texels exceeds {MAX_TEXELS} (refused before parsing the texels)")


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck))
@given(mutated())
def test_accepted_scenes_never_crash_the_gl_backend(gl_worker, text):
    if (scene := _accepted(text)) is None:
        return
    outcome = gl_worker.render(scene)
    assert outcome.kind in ("ok", "unsupported"), outcome.detail
