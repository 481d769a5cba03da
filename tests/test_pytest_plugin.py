"""The pytest plugin: features become tests in someone else's CI, failures carry the replay command."""
import subprocess
import sys
import xml.etree.ElementTree as ET

PLANTED = "backends.numba_backend.planted:TransposedMatrices"


def pytest_run(tmp_path, *args, cache=False):
    (tmp_path / "conftest.py").write_text("")   # an empty project: only the plugin's tests exist
    return subprocess.run([sys.executable, "-m", "pytest", *([] if cache else ["-p", "no:cacheprovider"]),
                           "-q", *args], cwd=tmp_path, capture_output=True, text=True, timeout=600)


def test_plugin_is_inert_without_the_option(tmp_path):
    done = pytest_run(tmp_path)
    assert done.returncode == 5          # no tests collected: the plugin added none


def test_features_run_as_tests_and_pass(tmp_path):
    done = pytest_run(tmp_path, "--conformance-backend", "numba", "--conformance-features", "mesh.*",
                      "--conformance-examples", "5", "--junitxml", "j.xml")
    assert done.returncode == 0, done.stdout[-3000:]
    assert "3 passed" in done.stdout
    cases = ET.parse(tmp_path / "j.xml").getroot().iter("testcase")
    assert sorted((c.get("classname"), c.get("name")) for c in cases) == [
        ("conformance", "mesh.fan[numba]"), ("conformance", "mesh.strip[numba]"),
        ("conformance", "mesh.triangles[numba]")]


def test_one_item_per_feature_and_column_with_node_ids(tmp_path):
    done = pytest_run(tmp_path, "--co", "--conformance-backend", "numba,moderngl", "--conformance-driver",
                      "llvmpipe,softpipe", "--conformance-features", "mesh.fan,depth.test")
    assert done.returncode == 0, done.stdout[-3000:]
    ids = [line for line in done.stdout.splitlines() if line.startswith("conformance::")]
    assert ids == [f"conformance::{f}[{c}]" for f in ("mesh.fan", "depth.test")
                   for c in ("numba", "moderngl/llvmpipe", "moderngl/softpipe")]
    assert "6 tests collected" in done.stdout


def test_k_selects_and_lf_reruns_only_the_failure(tmp_path):
    args = ["--conformance-backend", PLANTED, "--conformance-features", "mesh.fan,transform.affine",
            "--conformance-examples", "2"]
    first = pytest_run(tmp_path, *args, cache=True)
    assert first.returncode == 1 and "1 failed, 1 passed" in first.stdout, first.stdout[-3000:]
    assert f"FAILED conformance::transform.affine[{PLANTED}]" in first.stdout
    again = pytest_run(tmp_path, *args, "--lf", cache=True)
    assert again.returncode == 1 and "1 failed, 1 deselected" in again.stdout, again.stdout
    only = pytest_run(tmp_path, *args, "-k", "fan")
    assert only.returncode == 0 and "1 passed, 1 deselected" in only.stdout, only.stdout[-3000:]


def test_planted_bug_fails_with_replay_command(tmp_path):
    done = pytest_run(tmp_path, "--conformance-backend", PLANTED, "--conformance-features", "transform.affine",
                      "--conformance-examples", "5", "-n", "2")
    assert done.returncode == 1, done.stdout[-3000:]
    assert "transform.affine on " + PLANTED in done.stdout
    assert "replay: conformance replay " in done.stdout and f"--backend {PLANTED}" in done.stdout


def test_unknown_feature_backend_or_driver_is_a_collection_error(tmp_path):
    for args, message in ((["--conformance-backend", "numba", "--conformance-features", "nope"],
                           "'nope' matches no feature"),
                          (["--conformance-backend", "nosuch"], "unknown backend 'nosuch'"),
                          (["--conformance-backend", "moderngl", "--conformance-driver", "llvmpip"],
                           "unknown driver 'llvmpip' for moderngl (known: llvmpipe, softpipe, auto)")):
        done = pytest_run(tmp_path, *args)
        assert done.returncode == 2, done.stdout[-3000:]
        assert "ERROR collecting conformance" in done.stdout and f"conformance: " in done.stdout
        assert message in done.stdout and "1 error" in done.stdout


def test_bias_verdict_fails_the_test_as_it_fails_the_run(tmp_path):
    done = pytest_run(tmp_path, "--conformance-backend", "backends.numba_backend.planted:TruncatedColor",
                      "--conformance-features", "mesh.triangles", "--conformance-examples", "25",
                      "--conformance-size", "64")
    assert done.returncode == 1, done.stdout[-3000:]
    assert "bias: mean signed error in 8-bit steps R -0.5" in done.stdout


MY_RENDERER = '''
from backends.numba_backend.planted import BottomRightFill


class MyRenderer(BottomRightFill):
    """A plugin of one's own with a driver: numba with a planted fill-rule bug (fails exact, passes gl)."""
    name = "mine"
    DRIVERS = ("fast",)

    def __init__(self, driver="auto"):
        super().__init__()
        self.driver = driver

    def describe(self):
        return dict(super().describe(), driver=self.driver)
'''


def test_known_deviation_profile_and_cases_for_a_plugin_of_ones_own(tmp_path):
    """The options a user's CI needs: --conformance-cases picks cases, --conformance-expectations turns
    a known deviation into an xfail (and a stale entry into a failure), --conformance-profile judges by
    what OpenGL mandates; the failure header names the driver and the artefacts its backend's name."""
    (tmp_path / "mypkg").mkdir()
    (tmp_path / "mypkg" / "__init__.py").write_text("")
    (tmp_path / "mypkg" / "renderer.py").write_text(MY_RENDERER)
    known = tmp_path / "known.toml"
    known.write_text('[[expect]]\nfeature = "raster.coverage"\nbackend = "mine"\nstatus = "fail"\n'
                     'reason = "top-right fill rule"\n')
    args = ["--conformance-backend", "mypkg.renderer:MyRenderer", "--conformance-driver", "fast",
            "--conformance-features", "raster.coverage,mesh.fan", "--conformance-cases", "raster.coverage/shared_*",
            "--conformance-examples", "0", "--conformance-size", "16", "-rxX"]
    failing = pytest_run(tmp_path, *args)
    assert failing.returncode == 1 and "1 failed in" in failing.stdout, failing.stdout[-3000:]   # mesh.fan: no case
    assert "raster.coverage on mypkg.renderer:MyRenderer/fast (" in failing.stdout        # the header's driver
    assert "raster.coverage on mypkg.renderer:MyRenderer/fast: fail (shared_" in failing.stdout
    assert sorted(p.name for p in (tmp_path / ".conformance-pytest" / "raster.coverage").iterdir()) == ["mine-fast"]
    known_run = pytest_run(tmp_path, *args, "--conformance-expectations", known)
    assert known_run.returncode == 0 and "1 xfailed" in known_run.stdout, known_run.stdout[-3000:]
    assert "expected-fail (recorded fail): top-right fill rule" in known_run.stdout
    stale = pytest_run(tmp_path, *args, "--conformance-expectations", known, "--conformance-profile", "gl")
    assert stale.returncode == 1 and "1 failed" in stale.stdout, stale.stdout[-3000:]
    assert f"unexpected pass: {known} says it fails (top-right fill rule); update the baseline" in stale.stdout
    bad = pytest_run(tmp_path, *args, "--conformance-profile", "vulkan")
    assert bad.returncode == 2 and "unknown profile 'vulkan'" in bad.stdout, bad.stdout[-3000:]
