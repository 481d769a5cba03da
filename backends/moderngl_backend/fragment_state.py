"""The fragment family's fixed-function GL state for one draw: blending and the stencil test
(GL 4.5 core §17.3, "Blending" and "Stencil Test"), set through rawgl because moderngl has no stencil API and no
names for the constant-colour factors. Fog and the alpha test live in the GLSL
(glsl_fragment.py); the accumulation buffer in accum.py."""
from __future__ import annotations

from . import rawgl

BLEND_FACTOR = {
    "zero": rawgl.GL_ZERO, "one": rawgl.GL_ONE, "src_color": rawgl.GL_SRC_COLOR,
    "one_minus_src_color": rawgl.GL_ONE_MINUS_SRC_COLOR, "dst_color": rawgl.GL_DST_COLOR,
    "one_minus_dst_color": rawgl.GL_ONE_MINUS_DST_COLOR, "src_alpha": rawgl.GL_SRC_ALPHA,
    "one_minus_src_alpha": rawgl.GL_ONE_MINUS_SRC_ALPHA, "dst_alpha": rawgl.GL_DST_ALPHA,
    "one_minus_dst_alpha": rawgl.GL_ONE_MINUS_DST_ALPHA, "constant_color": rawgl.GL_CONSTANT_COLOR,
    "one_minus_constant_color": rawgl.GL_ONE_MINUS_CONSTANT_COLOR, "constant_alpha": rawgl.GL_CONSTANT_ALPHA,
    "one_minus_constant_alpha": rawgl.GL_ONE_MINUS_CONSTANT_ALPHA, "src_alpha_saturate": rawgl.GL_SRC_ALPHA_SATURATE,
}
BLEND_EQUATION = {"add": rawgl.GL_FUNC_ADD, "subtract": rawgl.GL_FUNC_SUBTRACT,
                  "reverse_subtract": rawgl.GL_FUNC_REVERSE_SUBTRACT, "min": rawgl.GL_MIN, "max": rawgl.GL_MAX}
COMPARE = {"never": rawgl.GL_NEVER, "less": rawgl.GL_LESS, "equal": rawgl.GL_EQUAL, "lequal": rawgl.GL_LEQUAL,
           "greater": rawgl.GL_GREATER, "notequal": rawgl.GL_NOTEQUAL, "gequal": rawgl.GL_GEQUAL,
           "always": rawgl.GL_ALWAYS}
STENCIL_OP = {"keep": rawgl.GL_KEEP, "zero": rawgl.GL_ZERO, "replace": rawgl.GL_REPLACE, "incr": rawgl.GL_INCR,
              "decr": rawgl.GL_DECR, "invert": rawgl.GL_INVERT, "incr_wrap": rawgl.GL_INCR_WRAP,
              "decr_wrap": rawgl.GL_DECR_WRAP}


def apply(state, has_stencil: bool) -> None:
    """Set (or switch off) blending and the stencil test for a draw with RenderState `state`."""
    blend = state.blend
    if blend.enabled:
        rawgl.glEnable(rawgl.GL_BLEND)
        rawgl.glBlendFuncSeparate(BLEND_FACTOR[blend.src_rgb], BLEND_FACTOR[blend.dst_rgb],
                                  BLEND_FACTOR[blend.src_alpha], BLEND_FACTOR[blend.dst_alpha])
        rawgl.glBlendEquationSeparate(BLEND_EQUATION[blend.equation_rgb], BLEND_EQUATION[blend.equation_alpha])
        rawgl.glBlendColor(*(float(c) for c in blend.color))
    else:
        rawgl.glDisable(rawgl.GL_BLEND)
    st = state.stencil
    if st.test and has_stencil:
        rawgl.glEnable(rawgl.GL_STENCIL_TEST)
        rawgl.glStencilFunc(COMPARE[st.func], int(st.ref), int(st.read_mask))
        rawgl.glStencilOp(STENCIL_OP[st.sfail], STENCIL_OP[st.dpfail], STENCIL_OP[st.dppass])
        rawgl.glStencilMask(int(st.write_mask))
    else:
        rawgl.glDisable(rawgl.GL_STENCIL_TEST)
