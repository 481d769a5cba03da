"""The texture part of the Scene contract: round trip, backward compatibility, hostile input.

Hostile texture files must get the one-line error naming the field and exit code 2, like every
other bad scene (tests/test_bad_input.py); a 10⁹-texel declaration is refused before allocation.
"""
import copy
import json

import numpy as np
import pytest

from conformance.contract.scene import Draw, Mesh, Pass, Scene, SceneError, Target
from conformance.contract.texture import Sampler, Texture, TextureStage, mip_sizes
from tests.conftest import run_cli

TRI = [[-1, -1, 0.5], [1, -1, 0.5], [-1, 1, 0.5]]


def _scene(**sampler):
    tex = Texture(name="checker", size=(4, 2), texels=np.arange(32, dtype=np.uint8).reshape(2, 4, 4),
                  mipmaps="auto")
    mesh = Mesh(positions=TRI, uvs=[[0, 0], [1, 0], [0, 1]])
    stage = TextureStage(sampler=Sampler(texture="checker", **sampler))
    return Scene(target=Target(width=8, height=8), passes=(Pass(draws=(Draw(mesh=mesh, stages=(stage,)),)),),
                 textures=(tex,))


def test_round_trip_keeps_texels_and_dtype():
    scene = _scene(mip_filter="linear", wrap=("clamp", "mirror", "repeat"))
    back = Scene.from_json(scene.to_json())
    assert back == scene
    assert back.textures[0].texels.dtype == np.uint8
    assert back.textures[0].texels[1, 3, 2] == 30
    assert back.passes[0].draws[0].stages[0].sampler.wrap == ("clamp", "mirror", "repeat")
    assert np.allclose(back.textures[0].base()[0, 1], np.array([4, 5, 6, 7]) / 255)


def test_scene_without_textures_serialises_as_before():
    """Defaulted texture fields stay out of the JSON, so old files and content hashes are unchanged."""
    plain = Scene(passes=(Pass(draws=(Draw(mesh=Mesh(positions=TRI)),)),))
    text = plain.to_json()
    for name in ("textures", "stages", "uvs", "uvw"):
        assert f'"{name}"' not in text
    assert Scene.from_json(text) == plain


def test_mip_sizes_halve_to_one():
    assert mip_sizes((5, 2)) == [(5, 2), (2, 1), (1, 1)]
    assert mip_sizes((1, 1, 8)) == [(1, 1, 8), (1, 1, 4), (1, 1, 2), (1, 1, 1)]


def _mutated(change):
    data = copy.deepcopy(_scene(mip_filter="linear").to_dict())
    change(data)
    return data


def _set(path, value):
    def change(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return change


TEX = ["textures", 0]
STAGE = ["passes", 0, "draws", 0, "stages", 0]

HOSTILE = {
    "wrong_size": (_set(TEX + ["texels"], [[[0, 0, 0, 0]] * 4]),
                   "textures[0].texels: expected texels of shape (2, 4, 4)"),
    "nan_texel": (lambda d: (_set(TEX + ["format"], "rgba32f")(d),
                             _set(TEX + ["texels", 0, 0, 0], float("nan"))(d)),
                  "textures[0].texels: value nan"),
    "chain_not_halving": (_set(TEX + ["mipmaps"], [[[[0, 0, 0, 0]] * 4] * 2]),
                          "textures[0].mipmaps[0]: expected texels of shape (1, 2, 4)"),
    "sampler_names_no_texture": (_set(STAGE + ["sampler", "texture"], "bricks"),
                                 "stages[0].sampler.texture: unknown texture 'bricks'"),
    "huge_volume": (lambda d: (_set(TEX + ["kind"], "3d")(d), _set(TEX + ["size"], [1000, 1000, 1000])(d)),
                    "textures[0].size: 1000000000 texels exceeds"),
    "uv_without_uvs": (lambda d: d["passes"][0]["draws"][0]["mesh"].pop("uvs"), "stages[0].coords: 'uv' needs mesh.uvs"),
    "uv_count": (_set(["passes", 0, "draws", 0, "mesh", "uvs"], [[0, 0]]), "mesh.uvs: 1 rows for 3 vertices"),
    "texel_range": (_set(TEX + ["texels", 0, 0, 0], 256), "rgba8 texels must be integers in [0, 255]"),
    "wrap_mode": (_set(STAGE + ["sampler", "wrap", 1], "border"), "sampler.wrap[1]: 'border' is not one of"),
    "anisotropy": (_set(STAGE + ["sampler", "max_anisotropy"], 64), "max_anisotropy: 64.0 is outside"),
    "mips_missing": (_set(TEX + ["mipmaps"], "none"), "mip_filter: texture 'checker' has no mipmaps"),
    "duplicate": (lambda d: d["textures"].append(copy.deepcopy(d["textures"][0])), "duplicate texture name"),
    "unknown_field": (_set(TEX + ["border"], 1), "textures[0].border: unknown field"),
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_texture_input_names_the_field(name):
    change, message = HOSTILE[name]
    with pytest.raises(SceneError) as info:
        Scene.from_dict(_mutated(change))
    assert message in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name", ["huge_volume", "nan_texel", "sampler_names_no_texture"])
def test_hostile_texture_file_is_exit_2(name, tmp_path, capsys):
    change, message = HOSTILE[name]
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(_mutated(change)))
    out = tmp_path / "replay"
    assert run_cli("replay", path, "--backend", "numba", "--out", out) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and message in err, err
    assert not out.exists()


def test_procedural_texture_has_no_texels():
    with pytest.raises(SceneError, match="procedural"):
        Texture(name="p", pattern="sine", texels=[[[0, 0, 0, 0]]])._validate("t")
    tex = Texture(name="p", kind="3d", size=(1, 1, 1), pattern="rings", frequency=(4, 4, 0))
    tex._validate("t")
    assert tex.procedural and tex.texels is None
