"""The moderngl backend draws the families together in the spec's one fragment order (shading →
texture stages → alpha test → stencil/depth → fog → blend → colour write), on llvmpipe and
softpipe, against pixels worked out here by hand (never by the reference renderer).

Each driver runs in its own subprocess (GALLIUM_DRIVER is read once per process): this file is
also the child script (``python test_gl_composition.py llvmpipe``), which renders every scene on
the backend and on the cross-stage planted variants and prints the pixels as JSON.

Every scene is a full-window quad (or the issue's triangle) at view-space z = 0.5 under the
identity projection, so linear fog with start 0, end 1 has f = 0.5 at every pixel.
"""
from __future__ import annotations

import difflib
import json
import os
import subprocess
import sys

import numpy as np

try:
    import pytest
except ImportError:  # the child does not need pytest
    pytest = None

DRIVERS = ("llvmpipe", "softpipe")
CHILD_TIMEOUT = 180
SIZE = 16
STEP = 1 / 255
CROSS_STAGE = {"FogBeforeTextureGL": "fog_replace", "StageClampLateGL": "add_fog",
               "AlphaBeforeTextureGL": "alpha_test_texture"}
PROBES = {   # scene -> [(row, column)] read back
    "fog_replace": [(8, 8)], "fog_replace_k2": [(8, 8)], "alpha_test_texture": [(8, 2), (8, 13)],
    "blend_texture": [(8, 8)], "fog_blend_texture": [(8, 8)], "modulate_fog": [(8, 8)],
    "add_fog": [(8, 8)], "program_fog": [(8, 8)], "program_alpha_test": [(8, 1), (8, 14)],
    "supersampled_texels": [(8, 4), (8, 5), (8, 6)], "program_given_mips": [(8, 8)],
    "bump_stage_fog": [(8, 8)],
}


# ============================================================== scenes (child side)

def _texture(name, texels, mipmaps="none"):
    from conformance.contract.texture import Texture
    texels = np.asarray(texels, dtype=np.uint8)
    return Texture(name=name, size=(texels.shape[1], texels.shape[0]), texels=texels, mipmaps=mipmaps)


def _quad(color=(1, 1, 1, 1), **mesh):
    from conformance.contract.scene import Mesh
    return Mesh(positions=[(-1, -1, 0.5), (1, -1, 0.5), (1, 1, 0.5), (-1, 1, 0.5)], indices=[0, 1, 2, 0, 2, 3],
                uvs=[(0, 0), (1, 0), (1, 1), (0, 1)], colors=[color] * 4, **mesh)


def _textured(texels, combine="replace", clear=(0, 0, 0, 1), color=(1, 1, 1, 1), supersample=1, **state):
    from conformance.contract.scene import Draw, Pass, RenderState, Scene, Target
    from conformance.contract.texture import Sampler, TextureStage
    stage = TextureStage(sampler=Sampler(texture="t", min_filter="nearest", mag_filter="nearest"), combine=combine)
    draw = Draw(mesh=_quad(color), state=RenderState(**state), stages=(stage,))
    return Scene(target=Target(width=SIZE, height=SIZE, clear_color=clear, supersample=supersample),
                 passes=(Pass(draws=(draw,)),), textures=(_texture("t", texels),))


def _program(texels, clear=(0, 0, 0, 1), mipmaps="none", **state):
    """The lecture's program: N = L = (0, 0, -1), k_s = 0, so Diff = k_a + k_d = 0.5, Spec = 0."""
    from conformance.contract.advanced import Program
    from conformance.contract.scene import Draw, Light, Material, Pass, RenderState, Scene, Target
    draw = Draw(mesh=_quad(normals=[(0, 0, -1)] * 4), shading="gouraud", state=RenderState(**state),
                material=Material(ka=0.2, kd=0.3, ks=0.0), program=Program(texture="t"))
    light = Light(type="directional", color=(1, 1, 1), direction=(0, 0, 1))
    return Scene(target=Target(width=SIZE, height=SIZE, clear_color=clear),
                 passes=(Pass(draws=(draw,), lights=(light,)),), textures=(_texture("t", texels, mipmaps),))


def _bump_textured(fog):
    """A bump-mapped phong plane whose one stage replaces the shading by a red texel, fogged."""
    from conformance.contract.advanced import Bump
    from conformance.contract.scene import Draw, Light, Pass, RenderState, Scene, Target
    from conformance.contract.texture import Sampler, TextureStage
    stage = TextureStage(sampler=Sampler(texture="t", min_filter="nearest", mag_filter="nearest"), combine="replace")
    draw = Draw(mesh=_quad(normals=[(0, 0, -1)] * 4), shading="phong", bump=Bump(), stages=(stage,),
                state=RenderState(fog=fog))
    return Scene(target=Target(width=SIZE, height=SIZE), passes=(Pass(draws=(draw,), lights=(Light(),)),),
                 textures=(_texture("t", [[[255, 0, 0, 255]]]),))


def _uniform(size, rgba):
    return np.tile(np.asarray(rgba, dtype=np.uint8), (size, size, 1))


def scenes() -> dict:
    from dataclasses import replace

    from conformance.contract.fragment import AlphaTest, Blend, Fog
    from conformance.contract.scene import Draw, Mesh, Pass, RenderState, Scene, Target
    from conformance.contract.texture import Sampler, TextureStage
    fog = Fog(mode="linear", color=(0.0, 0.0, 1.0), start=0.0, end=1.0)
    over = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha",
                 src_alpha="one", dst_alpha="one_minus_src_alpha")
    # the issue's scene, verbatim: a red texture replacing white under fog f = 0.5 towards blue
    mesh = Mesh(positions=[[-0.9, -0.9, 0.5], [0.9, -0.9, 0.5], [0.0, 0.9, 0.5]], colors=[[1, 1, 1, 1]] * 3,
                uvs=[[0, 0], [1, 0], [0.5, 1]])
    stage = TextureStage(sampler=Sampler(texture="red", min_filter="nearest", mag_filter="nearest"), combine="replace")
    issue = Scene(target=Target(width=16, height=16),
                  passes=(Pass(draws=(Draw(mesh=mesh, state=RenderState(fog=fog), stages=(stage,)),)),),
                  textures=(_texture("red", [[[255, 0, 0, 255]] * 2] * 2),))
    half_alpha = [[[255, 255, 0, 64], [255, 255, 0, 192]]]
    return {
        "fog_replace": issue,
        "fog_replace_k2": replace(issue, target=replace(issue.target, supersample=2)),
        "alpha_test_texture": _textured(half_alpha, "modulate", clear=(0, 0, 1, 1),
                                        alpha=AlphaTest(func="greater", ref=0.5)),
        "blend_texture": _textured([[[255, 0, 0, 64]]], clear=(0, 0, 1, 1), blend=over),
        "fog_blend_texture": _textured([[[255, 0, 0, 128]]], clear=(0, 1, 0, 1), fog=fog, blend=over),
        "modulate_fog": _textured([[[255, 128, 0, 255]]], "modulate", color=(0.5, 1, 1, 1), fog=fog),
        "add_fog": _textured([[[153, 0, 0, 255]]], "add", color=(0.8, 0.2, 0, 1), fog=fog),
        "program_fog": _program([[[255, 128, 64, 255]]], fog=fog),
        "program_alpha_test": _program([[[255, 255, 255, 64], [255, 255, 255, 192]]], clear=(0, 0, 1, 1),
                                       alpha=AlphaTest(func="greater", ref=0.5)),
        "bump_stage_fog": _bump_textured(fog),
        # a red 64×64 level 0 with given green levels 1-3, minified 4× (λ = 2): the given levels show
        "program_given_mips": _program(_uniform(64, (255, 0, 0, 255)),
                                       mipmaps=tuple(_uniform(n, (0, 255, 0, 255)) for n in (32, 16, 8))),
        # black | white | black texels: the edge at u = 1/3 (window x 5.33) splits pixel 5's samples
        "supersampled_texels": _textured([[[0, 0, 0, 255], [255, 255, 255, 255], [0, 0, 0, 255]]], supersample=2),
    }


def _pixels(backend, scene_map, names) -> dict:
    out = {}
    for name in names:
        color = backend.render(scene_map[name]).color
        out[name] = [color[r, c].tolist() for r, c in PROBES[name]]
    return out


def observe(driver: str) -> dict:
    from backends.base import BackendUnavailable
    from backends.moderngl_backend import ModernglBackend, planted
    try:
        backend = ModernglBackend(driver=driver)
    except BackendUnavailable as exc:
        return {"available": False, "reason": str(exc)}
    found = scenes()
    out = {"available": True, "pixels": _pixels(backend, found, PROBES)}
    backend.close()
    for cls_name, scene_name in CROSS_STAGE.items():
        bug = getattr(planted, cls_name)(driver=driver)
        out[cls_name] = _pixels(bug, found, [scene_name])[scene_name]
        bug.close()
    return out


# ============================================================== hand-worked expectations

def _over(src, dst):
    """src over dst: rgb = a·src + (1 − a)·dst, alpha = a + (1 − a)·dst_a."""
    a = src[3]
    return [a * s + (1 - a) * d for s, d in zip(src[:3], dst[:3])] + [a + (1 - a) * dst[3]]


def _fog(rgb, f=0.5, color=(0.0, 0.0, 1.0)):
    return [f * c + (1 - f) * k for c, k in zip(rgb, color)]


def expected() -> dict:
    """[probe] -> RGBA, worked by hand from docs/spec.md's fragment order."""
    k = lambda v: v / 255                                       # noqa: E731  (texel k/255)
    fogged_red = _fog([1, 0, 0]) + [1]                          # replace, then fog: (0.5, 0, 0.5, 1)
    diff = 0.2 + 0.3                                            # the program's Diff (Spec = 0)
    return {
        "fog_replace": [fogged_red],
        "fog_replace_k2": [fogged_red],
        # alpha 64/255 fails 'greater 0.5' (clear shows), 192/255 passes
        "alpha_test_texture": [[0, 0, 1, 1], [1, 1, 0, k(192)]],
        "blend_texture": [_over([1, 0, 0, k(64)], [0, 0, 1, 1])],
        # fog first (RGB only, alpha kept), then blending with the fogged colour
        "fog_blend_texture": [_over(_fog([1, 0, 0]) + [k(128)], [0, 1, 0, 1])],
        "modulate_fog": [_fog([0.5 * 1, 1 * k(128), 0]) + [1]],
        # C + T = (1.4, 0.2, 0) clamped to (1, 0.2, 0) before fog
        "add_fog": [_fog([1, 0.2, 0]) + [1]],
        "program_fog": [_fog([diff * 1, diff * k(128), diff * k(64)]) + [1]],
        # the texel's alpha is the program's: left discarded, right drawn at Diff × white
        "program_alpha_test": [[0, 0, 1, 1], [diff, diff, diff, k(192)]],
        "program_given_mips": [[0, diff, 0, 1]],
        "bump_stage_fog": [fogged_red],
        # pixel 5: one sample column on texel 0 (black), one on texel 1 (white)
        "supersampled_texels": [[0, 0, 0, 1], [0.5, 0.5, 0.5, 1], [1, 1, 1, 1]],
    }


# what each cross-stage bug draws instead (by hand): it differs from the expected pixels above
PLANTED_PIXELS = {
    "FogBeforeTextureGL": [[1, 0, 0, 1]],                       # the texture replaces the fogged colour
    "StageClampLateGL": [_fog([1.4, 0.2, 0]) + [1]],            # fog reads the unclamped 1.4
    "AlphaBeforeTextureGL": [[1, 1, 0, 64 / 255], [1, 1, 0, 192 / 255]],   # shaded alpha 1 passes
}


# ============================================================== parent side (pytest)

def _run_children() -> dict:
    here = os.path.abspath(__file__)
    env = dict(os.environ)
    env.pop("GALLIUM_DRIVER", None)
    env["PYTHONPATH"] = os.path.dirname(os.path.dirname(here)) + os.pathsep + env.get("PYTHONPATH", "")
    results = {}
    for d in DRIVERS:            # one at a time: the machine's cores are shared
        proc = subprocess.run([sys.executable, here, d], capture_output=True, text=True, env=env,
                              timeout=CHILD_TIMEOUT)
        line = next((l for l in reversed(proc.stdout.splitlines()) if l.startswith("OBSERVED ")), None)
        results[d] = (json.loads(line[len("OBSERVED "):]) if line else
                      {"available": False, "crashed": True,
                       "reason": f"child exited {proc.returncode}: {proc.stderr.strip()[-2000:]}"})
    return results


def _changed_lines(a: str, b: str):
    """(lines only in a, lines only in b) by difflib: what a change of the source touched."""
    removed, added = [], []
    for line in difflib.ndiff(a.splitlines(), b.splitlines()):
        if line.startswith("- "):
            removed.append(line[2:])
        elif line.startswith("+ "):
            added.append(line[2:])
    return removed, added


if pytest is not None and __name__ != "__main__":
    @pytest.fixture(scope="module")
    def observed():
        return _run_children()

    @pytest.fixture(params=DRIVERS)
    def obs(request, observed):
        o = observed[request.param]
        if o.get("crashed"):
            pytest.fail(f"{request.param}: {o['reason']}")
        if not o["available"]:
            pytest.skip(f"{request.param} unavailable: {o['reason']}")
        return o

    @pytest.mark.parametrize("name", list(PROBES))
    def test_composed_scene_by_hand(obs, name):
        got, want = np.array(obs["pixels"][name]), np.array(expected()[name])
        # one step for the RGBA8 rounding of a value near k + 1/2, one more for a blended write
        # (docs/spec.md, Blending: the blender may round the source and each product)
        allowed = (2 if "blend" in name else 1) * STEP + 1e-6
        assert np.abs(got - want).max() <= allowed, (name, got.tolist(), want.tolist())

    def test_the_issue_scene_is_half_red_half_blue(obs):
        r, g, b, a = obs["pixels"]["fog_replace"][0]
        assert abs(r - 0.5) <= STEP and g == 0 and abs(b - 0.5) <= STEP and a == 1

    @pytest.mark.parametrize("cls_name", list(CROSS_STAGE))
    def test_cross_stage_plant_changes_the_pixels(obs, cls_name):
        scene = CROSS_STAGE[cls_name]
        got = np.array(obs[cls_name])
        assert np.abs(got - np.array(PLANTED_PIXELS[cls_name])).max() <= STEP + 1e-6, (cls_name, got.tolist())
        assert np.abs(got - np.array(expected()[scene])).max() > 10 * STEP, cls_name

    @pytest.mark.parametrize("cls_name", list(CROSS_STAGE))
    def test_cross_stage_plant_changes_one_place_of_the_glsl(cls_name):
        from backends.moderngl_backend import glsl, planted
        from backends.moderngl_backend.texture_glsl import StageKey
        name, = getattr(planted, cls_name).PLANTED
        stages = (StageKey(kind="2d", coords="uv", combine="modulate"), StageKey(kind="2d", coords="uv", combine="add"))
        key = glsl.ProgramKey(shading="gouraud", lights=("directional",), fog="linear", alpha_func="greater",
                              stages=stages)
        bug = glsl.ProgramKey(**{**key.__dict__, "planted": (name,)})
        base_vs, base_fs = glsl.sources(key)
        bug_vs, bug_fs = glsl.sources(bug)
        assert bug_vs == base_vs
        removed, added = _changed_lines(base_fs, bug_fs)
        assert len(removed) == len(added) == 1, (name, removed, added)
        if name == "fog-before-texture":     # the same statement, moved ahead of the stages
            assert removed == added
            lines = bug_fs.splitlines()
            assert lines.index(added[0]) < min(i for i, l in enumerate(lines) if "texture stage 0" in l)
        # an untextured draw's program is the same with or without the bug
        plain = glsl.ProgramKey(shading="gouraud", lights=("directional",), fog="linear", alpha_func="greater")
        assert glsl.sources(plain) == glsl.sources(glsl.ProgramKey(**{**plain.__dict__, "planted": (name,)}))

    def test_generated_fragment_shader_follows_the_spec_order():
        from backends.moderngl_backend import glsl
        from backends.moderngl_backend.texture_glsl import StageKey
        for extra in ({"stages": (StageKey(kind="2d", coords="uv"),)}, {"program": "seed"},
                      {"shading": "phong", "bump": True}, {"shading": "phong", "envmap": "cube"}):
            key = glsl.ProgramKey(**{"shading": "gouraud", "lights": ("directional",), "fog": "exp",
                                     "alpha_func": "less", **extra})
            main = glsl.sources(key)[1].split("void main() {", 1)[1]
            order = ["vec4 shaded = clamp(", "// alpha test", "c.rgb = fog_rgb(c.rgb)", "f_color = c;"]
            if key.stages:
                order.insert(1, "// texture stage 0")
            at = [main.index(s) for s in order]
            assert at == sorted(at), (extra, order)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    print("OBSERVED " + json.dumps(observe(sys.argv[1]), default=float))
