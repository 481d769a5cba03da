"""The fragment family's contract fields: defaulted (old scene files load and hash as drawn
before), round-tripped through JSON, and hostile values rejected naming the field."""
import json

import pytest

from conformance.contract.fragment import Accum, AlphaTest, Blend, Fog, Stencil
from conformance.contract.scene import Draw, Mesh, Pass, RenderState, Scene, SceneError, Target

TRI = Mesh(positions=[[0, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5]])


def _scene(state=RenderState(), target=Target(), accum=()):
    return Scene(target=target, passes=(Pass(draws=(Draw(mesh=TRI, state=state),), accum=accum),))


def test_defaults_are_off_and_old_files_load():
    old = {"target": {"width": 8, "height": 8}, "passes": [{"draws": [{"mesh": {"positions": [[0, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5]]},
                                                                        "state": {"depth_test": False}}]}]}
    s = Scene.from_dict(old)
    st = s.passes[0].draws[0].state
    assert st.fog.mode == "none" and st.alpha.func == "always" and not st.blend.enabled and not st.stencil.test
    assert s.passes[0].accum == () and s.target.accum_buffer is False


def test_round_trip_of_every_fragment_field():
    state = RenderState(fog=Fog(mode="exp2", color=(0.5, 0.6, 0.7), density=0.3),
                        alpha=AlphaTest(func="gequal", ref=0.5),
                        blend=Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha",
                                    equation_alpha="max", color=(0.1, 0.2, 0.3, 0.4)),
                        stencil=Stencil(test=True, func="notequal", ref=3, read_mask=7, write_mask=0xF0,
                                        sfail="invert", dpfail="decr_wrap", dppass="incr"))
    s = _scene(state, Target(stencil_bits=8, accum_buffer=True), (Accum("load", 0.25), Accum("return", 1.0)))
    back = Scene.from_json(s.to_json())
    assert back == s
    bst = back.passes[0].draws[0].state
    assert bst.stencil.dpfail == "decr_wrap" and bst.blend.equation_alpha == "max"
    assert [a.op for a in back.passes[0].accum] == ["load", "return"]


@pytest.mark.parametrize("make, path", [
    (lambda: _scene(RenderState(blend=Blend(src_rgb="alpha"))), "passes[0].draws[0].state.blend.src_rgb"),
    (lambda: _scene(RenderState(blend=Blend(equation_rgb="mul"))), "passes[0].draws[0].state.blend.equation_rgb"),
    (lambda: _scene(RenderState(stencil=Stencil(write_mask=256)), Target(stencil_bits=8)),
     "passes[0].draws[0].state.stencil.write_mask"),
    (lambda: _scene(RenderState(stencil=Stencil(ref=-1)), Target(stencil_bits=8)), "passes[0].draws[0].state.stencil.ref"),
    (lambda: _scene(RenderState(stencil=Stencil(test=True))), "passes[0].draws[0].state.stencil.test"),
    (lambda: _scene(accum=(Accum("load", 1.0),)), "passes[0].accum"),
    (lambda: _scene(target=Target(accum_buffer=True), accum=(Accum("accum", float("nan")),)), "passes[0].accum[0].value"),
    (lambda: _scene(target=Target(accum_buffer=True), accum=(Accum("blur", 1.0),)), "passes[0].accum[0].op"),
    (lambda: _scene(RenderState(fog=Fog(mode="linear", start=2.0, end=2.0))), "passes[0].draws[0].state.fog.end"),
    (lambda: _scene(RenderState(alpha=AlphaTest(ref=1.5))), "passes[0].draws[0].state.alpha.ref"),
])
def test_hostile_fragment_fields_name_the_field(make, path):
    with pytest.raises(SceneError) as info:
        make()
    assert str(info.value).startswith(path + ":") and "\n" not in str(info.value)


def test_unknown_fragment_field_in_a_file_is_named():
    bad = {"passes": [{"draws": [{"mesh": {"positions": [[0, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5]]}, "state": {"fog": {"colour": [1, 1, 1]}}}]}]}
    with pytest.raises(SceneError, match=r"^passes\[0\]\.draws\[0\]\.state\.fog\.colour: unknown field"):
        Scene.from_json(json.dumps(bad))
