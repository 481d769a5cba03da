"""Bugs that only show where stages meet (issue 19): fog applied before texturing, a stage's
result clamped late, the alpha test reading the colour before texturing. Each plant
(backends/numba_backend/planted.py) is caught by the composition family and by no
single-family feature: in one run beside the unplanted numba backend, judged against its case
results, the plant turns composition cases to fail and turns no case of the families it
straddles to fail (a single family's scenes never draw texturing together with fog, an alpha
test or blending, so they cannot see the order).
"""
import pytest

from tests.conftest import run_cli, turned_to_fail

NUMBA = "backends.numba_backend.planted:"
PLANTS = ("FogBeforeTexture", "CombineClampedLate", "AlphaTestBeforeTexture")
COMPOSE = ("compose.textured_fog", "compose.lit_texture", "compose.alpha_cutout", "compose.textured_blend",
           "compose.shadow_on_texture", "compose.multipass_textured", "compose.shading_tricks", "compose.pipeline")
SINGLE = ("texture.combine", "texture.bilinear", "fog.linear", "fog.exp", "alpha.test", "blend.alpha")


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    out = tmp_path_factory.mktemp("compose-planted") / "run"
    backends = ",".join(["numba"] + [NUMBA + p for p in PLANTS])
    # directed cases and a few generated scenes of each feature; exit 1: the plants fail
    assert run_cli("run", "--backend", backends, "--features", ",".join(COMPOSE + SINGLE), "--examples", 2,
                   "--seed", 1, "--no-shrink", "--out", out, "--quiet") == 1
    return out


@pytest.mark.parametrize("plant", PLANTS)
def test_caught_by_the_composition_family(out, plant):
    turned = {fid: turned_to_fail(out, fid, _backend_name(plant), "numba") for fid in COMPOSE}
    assert any(turned.values()), f"{plant} turned no composition case to fail"


@pytest.mark.parametrize("plant", PLANTS)
def test_no_single_family_feature_sees_it(out, plant):
    turned = {fid: turned_to_fail(out, fid, _backend_name(plant), "numba") for fid in SINGLE}
    assert not any(turned.values()), {fid: cases for fid, cases in turned.items() if cases}


def _backend_name(plant):
    from backends import registry
    return registry.resolve(NUMBA + plant).name
