"""The GL side of a failure: a moderngl failure's artefacts hold the generated GLSL, the GL state
the driver reports at each draw and the driver's identity; the feature page shows them and
`conformance replay --dump-gl` prints them (docs/backends.md, "What the driver was given")."""
import json
from html.parser import HTMLParser

import pytest

from conformance.results import schema
from reports.html import feature_page_name
from tests.conftest import run_cli

PLANTED = "backends.moderngl_backend.planted:PerspectiveDepthGL"    # gl_FragDepth from a smooth z/w
CASES = "depth.test/perspective_tilted_through_plane_greater,depth.test/perspective_one_tilted_triangle"


def _llvmpipe():
    from backends.base import BackendUnavailable
    from backends.moderngl_backend.backend import ModernglBackend
    try:
        ModernglBackend(driver="llvmpipe").close()
    except BackendUnavailable as exc:
        return str(exc)
    return ""


@pytest.fixture(scope="module")
def gl_run(tmp_path_factory):
    # in a child process: this one must not hold an EGL context (GALLIUM_DRIVER is read once)
    import subprocess
    import sys
    why = subprocess.run([sys.executable, "-c", "from tests.test_gl_dump import _llvmpipe; print(_llvmpipe())"],
                         capture_output=True, text=True, timeout=120).stdout.strip()
    if why:
        pytest.skip(f"no llvmpipe here: {why}")
    out = tmp_path_factory.mktemp("gl") / "run"
    assert run_cli("run", "--backend", PLANTED, "--driver", "llvmpipe", "--cases", CASES, "--examples", 0,
                   "--size", 16, "--quiet", "--out", out) == 1
    return out


def _failing(out):
    return [r for r in schema.read_records(out) if r["status"] == "fail"]


def test_a_failure_keeps_what_the_driver_was_given(gl_run):
    failing = _failing(gl_run)
    assert [r["name"] for r in failing] == ["perspective_tilted_through_plane_greater", "perspective_one_tilted_triangle"]
    for r in failing:
        sections = json.loads((gl_run / r["artefacts"]["debug"]).read_text())
        assert list(sections)[:2] == ["driver", "framebuffer"]
        driver = sections["driver"]
        assert "GL_VENDOR: " in driver and "GL_RENDERER: llvmpipe" in driver and "GL_VERSION: " in driver
        assert "PLANTED BUGS in the generated GLSL: perspective-depth" in driver
        assert "#version 330" in sections["program 0: vertex shader"]
        # the planted line itself is in the sources: the suite's GLSL is on show, not only the driver's
        assert "gl_FragDepth = v_depth;" in sections["program 0: fragment shader"]
        fb = sections["framebuffer"]
        assert "GL_COLOR_ATTACHMENT0: GL_RENDERBUFFER" in fb and "GL_RGBA8 16x16" in fb
        assert "GL_DEPTH_COMPONENT24 16x16" in fb
        draws = [v for k, v in sections.items() if k.startswith("draw ")]
        assert draws and all("glClipControl: GL_LOWER_LEFT GL_ZERO_TO_ONE" in d for d in draws)
        for d in draws:
            for needle in ("glDepthRange: 0.0 1.0", "glFrontFace: GL_CW", "glProvokingVertex: GL_LAST_VERTEX_CONVENTION",
                           "glViewport: 0 0 16 16", "enabled: GL_DEPTH_TEST", "u_projection = "):
                assert needle in d, needle
    # the state is what the driver reports for the scene's draws, not a fixed text
    greater = json.loads((gl_run / failing[0]["artefacts"]["debug"]).read_text())
    funcs = [line for k, v in greater.items() if k.startswith("draw ") for line in v.splitlines()
             if line.startswith("glDepthFunc")]
    assert "glDepthFunc: GL_GREATER" in funcs
    passing = [r for r in schema.read_records(gl_run) if r["status"] == "pass"]
    assert all("debug" not in r["artefacts"] for r in passing)


class _Details(HTMLParser):
    """The text inside <details class="gl-dump"> blocks."""

    def __init__(self):
        super().__init__()
        self.depth, self.blocks = 0, []

    def handle_starttag(self, tag, attrs):
        if tag == "details" and ("class", "gl-dump") in attrs and not self.depth:
            self.depth, self.blocks = 1, self.blocks + [""]
        elif tag == "details" and self.depth:
            self.depth += 1

    def handle_endtag(self, tag):
        if tag == "details" and self.depth:
            self.depth -= 1

    def handle_data(self, data):
        if self.depth:
            self.blocks[-1] += data


def test_the_feature_page_shows_the_glsl_and_state_of_the_failing_example(gl_run):
    record = _failing(gl_run)[0]
    page = gl_run / feature_page_name("depth.test", record["backend"], record["driver"])
    parser = _Details()
    parser.feed(page.read_text())
    assert parser.blocks, "no GL dump on the failure's page"
    shown = parser.blocks[0]
    for needle in ("what the backend gave its driver", "program 0: fragment shader", "gl_FragDepth = v_depth;",
                   "GL_RENDERER: llvmpipe", "glDepthFunc: GL_", "GL_DEPTH_COMPONENT24"):
        assert needle in shown, needle


def test_replay_dump_gl_prints_it(gl_run, capsys):
    record = _failing(gl_run)[0]
    assert run_cli("replay", gl_run / record["artefacts"]["scene"], "--dump-gl") == 1
    out = capsys.readouterr().out
    for needle in ("=== driver ===", "GL_RENDERER: llvmpipe", "=== program 0: vertex shader ===",
                   "=== program 0: fragment shader ===", "gl_FragDepth = v_depth;", "=== framebuffer ===",
                   "glDepthFunc: GL_GREATER", "glCullFace: ", "glProvokingVertex: "):
        assert needle in out, needle
    assert run_cli("replay", gl_run / record["artefacts"]["scene"]) == 1
    assert "=== driver ===" not in capsys.readouterr().out          # only on request


def test_replay_dump_gl_on_a_backend_without_a_dump_says_so(gl_run, capsys):
    record = _failing(gl_run)[0]
    assert run_cli("replay", gl_run / record["artefacts"]["scene"], "--backend", "numba", "--dump-gl") == 0
    assert "numba attached nothing about what it gave its driver" in capsys.readouterr().out


TEXTURED = "backends.moderngl_backend.planted:NearestMipGL"     # GL_LINEAR_MIPMAP_NEAREST for ..._MIPMAP_LINEAR


def test_a_texture_failure_dump_holds_the_texture_state(gl_run, tmp_path):
    """What a driver developer needs to redo a textured draw: per sampler uniform its unit, the bound
    texture's levels and format, the sampler's filters, wraps and anisotropy as the driver reports
    them (here the planted filter), and the UV attribute in the draw line."""
    out = tmp_path / "tex"
    assert run_cli("run", "--backend", TEXTURED, "--driver", "llvmpipe", "--cases",
                   "texture.mipmap/checker_floor_linear_mip_linear", "--examples", 0, "--size", 16, "--quiet",
                   "--out", out) == 1
    record, = _failing(out)
    sections = json.loads((out / record["artefacts"]["debug"]).read_text())
    draw = next(v for k, v in sections.items() if k.startswith("draw "))
    assert "interleaved float32 (position 4f, " in draw and ", uv 2f" in draw   # the UVs the shader reads
    lines = draw.splitlines()
    head = lines.index("u_tex0 (sampler2D) reads texture unit 0:")
    texture, levels, sampler = lines[head + 1:head + 4]
    assert texture.startswith("  GL_TEXTURE_2D texture ") and ", base level 0, max level " in texture
    assert levels == "  levels: 0: 16x16 GL_RGBA8; 1: 8x8 GL_RGBA8; 2: 4x4 GL_RGBA8; 3: 2x2 GL_RGBA8; 4: 1x1 GL_RGBA8"
    assert sampler.startswith("  sampler object ")
    for needle in ("min GL_LINEAR_MIPMAP_NEAREST", "mag GL_LINEAR", "wrap s GL_", "wrap t GL_", "max anisotropy 1.0"):
        assert needle in sampler, (needle, sampler)
