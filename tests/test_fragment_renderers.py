"""The fragment family on every renderer: a few directed scenes per feature, judged against the
reference under the feature's policy (numba always, moderngl on llvmpipe where EGL is there),
the stencil buffer read back equal to the reference's, and the reference's own answers on
scenes whose result is known by hand."""
import numpy as np
import pytest

from conformance import features
from conformance.contract.fragment import Accum, Blend, Fog, Stencil
from conformance.contract.scene import Draw, Mesh, Pass, RenderState, Scene, Target
from conformance.judge import judge
from reference import render

SIZE = 16
# (feature, directed case names) — small, and between them every operation of the family
CASES = {
    "fog.linear": ("ramp_start_0.2_end_0.8", "alpha_not_fogged"),
    "fog.exp": ("ramp_exp2_density_3",),
    "alpha.test": ("gradient_greater_ref_0.4", "dropped_fragments_write_no_depth"),
    "blend.alpha": ("equation_reverse_subtract", "source_factor_src_alpha_saturate", "add_then_subtract_rgba32f"),
    "blend.premultiplied": ("3_premultiplied_layers",),
    "stencil.ops": ("dppass_incr_three_overlaps_clear_254", "dpfail_decr_wrap", "write_mask_0xaa",
                    "ref_0_read_mask_255_clear_0", "ref_255_read_mask_255_clear_255", "ref_255_read_mask_0_clear_90",
                    "ref_0_read_mask_0_clear_255"),
    "shadow.planar": ("two_cards_semi",),
    "aa.supersample": ("thin_slivers_k3",),
    "accum.buffer": ("mult_add_and_gain_rgba8", "difference_of_two_passes_rgba32f"),
    # return values other than 1: clamped on RGBA8, not on a float target
    "accum.motion_blur": ("square_sliding_right_return_2.5_rgba8", "square_sliding_right_return_0.5_rgba32f"),
    "accum.depth_of_field": ("three_squares_focus_at_5_return_1.8_rgba8", "three_squares_focus_at_5_return_0.4_rgba32f"),
}


def _scenes():
    for fid, names in CASES.items():
        directed = dict(features.get(fid).directed(SIZE))
        for name in names:
            yield fid, name, directed[name]


@pytest.fixture(scope="module")
def numba_backend():
    from backends.numba_backend.backend import NumbaBackend
    return NumbaBackend()


@pytest.fixture(scope="module")
def gl_backend():
    from backends.base import BackendUnavailable
    from backends.moderngl_backend import ModernglBackend
    try:
        backend = ModernglBackend(driver="llvmpipe")
    except BackendUnavailable as exc:
        pytest.skip(str(exc))
    yield backend
    backend.close()


@pytest.mark.parametrize("fid, name, scene", list(_scenes()), ids=lambda v: v if isinstance(v, str) else "")
def test_numba_and_moderngl_pass_the_fragment_cases(fid, name, scene, numba_backend, gl_backend):
    policy = features.get(fid).policy
    for backend in (numba_backend, gl_backend):
        expectation = render(scene, backend.precision())
        frame = backend.render(scene)
        verdict = judge(expectation, frame, policy)
        assert verdict.status == "pass", (backend.name, fid, name, verdict.reason)
        if scene.target.stencil_bits and scene.target.supersample == 1:
            assert np.array_equal(frame.stencil, expectation.stencil), (backend.name, name)


TRI = [[-1, -1, 0.5], [3, -1, 0.5], [-1, 3, 0.5]]          # covers the whole window


def _full(color, **state):
    return Draw(mesh=Mesh(positions=TRI, colors=[color] * 3), state=RenderState(depth_test=False, **state))


def _one(draws, **target):
    return Scene(target=Target(width=4, height=4, **target), passes=(Pass(draws=tuple(draws)),))


def test_reference_blend_reads_the_stored_rgba8_value():
    over = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha")
    # 0.5·0.3 stored as round(38.25) = 38; then 0.5·38/255 + 0.5·0 twice more
    e = render(_one([_full((0.3, 0, 0, 0.5), blend=over), _full((0, 0, 0, 0.5), blend=over)],
                    clear_color=(0, 0, 0, 1)))
    assert e.color[0, 0, 0] * 255 == pytest.approx(19.0)          # round(38 / 2) = 19, not 0.075·255


def test_reference_stencil_saturates_and_wraps():
    incr = [_full((1, 1, 1, 1), stencil=Stencil(test=True, dppass="incr")) for _ in range(3)]
    wrap = [_full((1, 1, 1, 1), stencil=Stencil(test=True, dppass="incr_wrap")) for _ in range(3)]
    assert (render(_one(incr, stencil_bits=8, clear_stencil=254)).stencil == 255).all()
    assert (render(_one(wrap, stencil_bits=8, clear_stencil=254)).stencil == 1).all()


def test_reference_fog_and_accumulation_by_hand():
    fog = Fog(mode="linear", start=0.0, end=1.0, color=(0.0, 0.0, 1.0))
    e = render(_one([_full((1, 0, 0, 1), fog=fog)]))               # z = 0.5: half fog
    assert e.color[0, 0, :3] * 255 == pytest.approx([128, 0, 128])
    passes = (Pass(draws=(_full((0.8, 0.4, 0.2, 1)),), accum=(Accum("load", 0.5),)),
              Pass(draws=(_full((0.2, 0.4, 0.6, 1)),), accum=(Accum("accum", 0.5), Accum("return", 1.0))))
    e = render(Scene(target=Target(width=4, height=4, accum_buffer=True, color_format="rgba32f"), passes=passes))
    assert e.color[0, 0, :3] == pytest.approx([0.5, 0.4, 0.4], abs=1e-6)
