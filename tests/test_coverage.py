"""The coverage report (conformance/results/coverage.py): what each feature's strategy drew, in
summary.json and on the feature page. For every feature whose scenes the reference judges, each
parameter its § section names takes more than one value in one small run of the generated
examples alone (`--cases '*/search'`), and the clamp- and limit-reaching values are among them.
"""
import pytest

from conformance.features import all_features
from reports.html import feature_page_name
from tests.conftest import load_summary, run_cli

S = "passes.draws.state."
D = "passes.draws."
LIT = {D + "material.kd": None, D + "material.ks": None, D + "material.shininess": None,
       "passes.lights.type": {"directional", "point"}, "passes.lights.direction.z": None}
SAMPLED = {D + "stages.sampler.wrap": None, D + "mesh.uvs.min": None, D + "mesh.uvs.max": None}
LAYERS = {"target.color_format": {"rgba8", "rgba32f"}, "triangles_per_pass": None}
ACCUM = {"passes.accum.value": None, "passes.accum.op": None, "target.color_format": {"rgba8", "rgba32f"}}
ENV = {D + "model.linear": None, "triangles_per_pass": None}

# feature -> {parameter path its § section names: values it must reach, or None for 'more than one value'}
NAMED = {
    "mesh.triangles": {"triangles_per_pass": None, S + "depth_test": None},
    "mesh.strip": {"triangles_per_pass": None, S + "cull": None},
    "mesh.fan": {"triangles_per_pass": None, S + "cull": None},
    "transform.affine": {D + "model.linear": None, D + "model.offset": None},
    "transform.view": {"passes.view.linear": None, "passes.view.offset": None,
                       "passes.projection.perspective": {True, False}},
    "scenegraph.hierarchy": {"nodes.children": None, D + "node": None},
    "projection.orthographic": {"passes.projection.x_scale": None, "triangles_per_pass": None},
    "projection.perspective": {"passes.projection.x_scale": None, "triangles_per_pass": None},
    "clip.frustum": {"passes.projection.perspective": {True, False}, "triangles_per_pass": None},
    "raster.coverage": {S + "cull": None, "triangles_per_pass": None},
    "raster.interpolation": {"passes.projection.perspective": {True, False}, "triangles_per_pass": None},
    "depth.test": {S + "depth_func": None, S + "depth_write": {True, False}, "target.clear_depth": None},
    "depth.precision": {"target.depth_format": None, "target.depth_mode": {"z", "w"}},
    "light.phong": LIT,
    "shade.flat": LIT,
    "shade.gouraud": LIT,
    "shade.phong": LIT,
    "robust.degenerate": {"triangles_per_pass": None},
    "robust.extreme": {"target.width": None, "target.height": None},
    "texture.nearest": SAMPLED,
    "texture.bilinear": SAMPLED,
    "texture.wrap": {**SAMPLED, D + "stages.sampler.wrap": {"repeat", "clamp", "mirror"},
                     D + "stages.sampler.min_filter": {"nearest", "linear"}},
    "texture.mipmap": {D + "stages.sampler.mip_filter": None, D + "stages.sampler.min_filter": None},
    "texture.anisotropic": {D + "stages.sampler.max_anisotropy": None, D + "mesh.uvs.max": None},
    "texture.ripmap": {D + "stages.sampler.mip_filter": None, D + "stages.sampler.wrap": None},
    "texture.sat": SAMPLED,
    "texture.volume": {D + "stages.sampler.wrap": None, D + "stages.sampler.min_filter": None},
    "texture.procedural": {"textures.pattern": {"checker", "sine", "rings"}, D + "stages.coords": None},
    "texture.combine": {D + "stages.combine": None, D + "mesh.uvs.max": None},
    "fog.linear": {S + "fog.start": None, S + "fog.end": None},
    "fog.exp": {S + "fog.density": {0.0}, S + "fog.mode": {"exp", "exp2"}},
    "alpha.test": {S + "alpha.func": None, S + "alpha.ref": None},
    "blend.alpha": {**LAYERS, S + "blend.src_rgb": None, S + "blend.dst_rgb": None, S + "blend.equation_rgb": None},
    "blend.premultiplied": LAYERS,
    "blend.sorted": LAYERS,
    "stencil.ops": {S + "stencil.ref": {0, 255}, S + "stencil.write_mask": {0, 255},
                    S + "stencil.read_mask": {0, 255}, "target.clear_stencil": {0, 255},
                    S + "stencil.func": None, S + "stencil.dppass": None},
    "shadow.planar": {S + "stencil.dppass": None, S + "blend.enabled": None, "triangles_per_pass": None},
    "aa.supersample": {"target.supersample": None, "triangles_per_pass": None},
    "accum.buffer": ACCUM,
    "accum.motion_blur": ACCUM,
    "accum.depth_of_field": ACCUM,
    "bump.map": {D + "bump.surface": None, D + "bump.height": None, D + "bump.amplitude": None,
                 "passes.lights.direction.z": None},
    "envmap.sphere": ENV,
    "envmap.cube": ENV,
    "envmap.bump": ENV,
    "shader.seed_program": {D + "material.ks": None, "passes.lights.direction.z": None},
    "lod.select": {D + "lod.rule": {"distance", "size"}, "lod_budget": None, D + "lod.radius": None},
}
# the composition family: what each feature draws into the same draw or across passes
COMBINE = {D + "stages.combine": None, "triangles_per_pass": None}
NAMED.update({
    "compose.textured_fog": {**COMBINE, S + "fog.mode": {"linear", "exp", "exp2"}, S + "fog.start": None},
    "compose.lit_texture": {**COMBINE, "passes.lights.direction.x": None, D + "material.ks": None},
    "compose.alpha_cutout": {**COMBINE, S + "alpha.func": None, S + "alpha.ref": None},
    "compose.textured_blend": {**COMBINE, S + "blend.enabled": {True, False}, S + "blend.src_rgb": None},
    "compose.shadow_on_texture": {**COMBINE, S + "stencil.dppass": None, S + "blend.enabled": {True, False}},
    "compose.multipass_textured": {**COMBINE, "passes.accum.op": None, "target.supersample": None},
    "compose.shading_tricks": {**COMBINE, D + "bump.height": None, S + "blend.enabled": None},
    "compose.pipeline": {**COMBINE, S + "stencil.func": None, S + "fog.mode": None, S + "blend.src_rgb": None,
                         "passes.accum.op": None},
})
JUDGED = [f.id for f in all_features()]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("coverage") / "run"
    assert run_cli("run", "--backend", "numba", "--features", ",".join(JUDGED), "--cases", "*/search",
                   "--examples", 12, "--seed", 1, "--size", 16, "--no-shrink", "--out", out, "--quiet") == 0
    return out, {r["feature"]: r for r in load_summary(out)["rows"]}


def test_every_judged_feature_names_its_parameters():
    assert sorted(NAMED) == sorted(JUDGED)


@pytest.mark.parametrize("feature", JUDGED)
def test_each_named_parameter_takes_more_than_one_value(run, feature):
    coverage = run[1][feature]["coverage"]
    for path, must in NAMED[feature].items():
        assert path in coverage, (path, sorted(coverage))
        assert coverage[path]["distinct"] > 1, (path, coverage[path])
        assert must is None or must <= set(coverage[path]["values"]), (path, must, coverage[path]["values"])


def test_limits_are_reached(run):
    rows = run[1]
    cov = {fid: rows[fid]["coverage"] for fid in rows}
    # a return gain above 1 (the weights are at most 1/2): RGBA8 clamps what the return writes
    for fid in ("accum.motion_blur", "accum.depth_of_field"):
        assert cov[fid]["passes.accum.value"]["max"] > 1.0
    # linear fog with the start beyond some end (the ramp reversed)
    assert cov["fog.linear"][S + "fog.start"]["max"] > cov["fog.linear"][S + "fog.end"]["min"]
    # bump mapping lit from the viewer's side and from behind (the viewer looks along −z)
    z = cov["bump.map"]["passes.lights.direction.z"]
    assert z["min"] < 0.0 < z["max"], z
    # wrap modes a few periods below zero and about a hundred periods away
    assert cov["texture.wrap"][D + "mesh.uvs.min"]["min"] < -95.0
    assert cov["texture.wrap"][D + "mesh.uvs.max"]["max"] > 95.0


def test_the_feature_page_shows_the_coverage(run):
    out, rows = run
    page = (out / feature_page_name("stencil.ops", "numba", "numba")).read_text()
    assert 'id="coverage"' in page
    for path in NAMED["stencil.ops"]:
        assert f'data-param="{path}"' in page
