"""The fragment family as the fixed-function API states it: glFog, glAlphaFunc, glStencil*,
glBlendFunc*/glBlendEquation* (OpenGL 2.1 §3.10 Fog, §4.1.4 Alpha Test, §4.1.5 Stencil Test,
§4.1.8 Blending). Nothing here computes a colour: each scene field becomes GL state."""
from __future__ import annotations

from OpenGL import GL

FOG_MODE = {"linear": GL.GL_LINEAR, "exp": GL.GL_EXP, "exp2": GL.GL_EXP2}
COMPARE = {"never": GL.GL_NEVER, "less": GL.GL_LESS, "equal": GL.GL_EQUAL, "lequal": GL.GL_LEQUAL,
           "greater": GL.GL_GREATER, "notequal": GL.GL_NOTEQUAL, "gequal": GL.GL_GEQUAL,
           "always": GL.GL_ALWAYS}
BLEND_FACTOR = {
    "zero": GL.GL_ZERO, "one": GL.GL_ONE, "src_color": GL.GL_SRC_COLOR,
    "one_minus_src_color": GL.GL_ONE_MINUS_SRC_COLOR, "dst_color": GL.GL_DST_COLOR,
    "one_minus_dst_color": GL.GL_ONE_MINUS_DST_COLOR, "src_alpha": GL.GL_SRC_ALPHA,
    "one_minus_src_alpha": GL.GL_ONE_MINUS_SRC_ALPHA, "dst_alpha": GL.GL_DST_ALPHA,
    "one_minus_dst_alpha": GL.GL_ONE_MINUS_DST_ALPHA, "constant_color": GL.GL_CONSTANT_COLOR,
    "one_minus_constant_color": GL.GL_ONE_MINUS_CONSTANT_COLOR, "constant_alpha": GL.GL_CONSTANT_ALPHA,
    "one_minus_constant_alpha": GL.GL_ONE_MINUS_CONSTANT_ALPHA, "src_alpha_saturate": GL.GL_SRC_ALPHA_SATURATE,
}
BLEND_EQUATION = {"add": GL.GL_FUNC_ADD, "subtract": GL.GL_FUNC_SUBTRACT,
                  "reverse_subtract": GL.GL_FUNC_REVERSE_SUBTRACT, "min": GL.GL_MIN, "max": GL.GL_MAX}
STENCIL_OP = {"keep": GL.GL_KEEP, "zero": GL.GL_ZERO, "replace": GL.GL_REPLACE, "incr": GL.GL_INCR,
              "decr": GL.GL_DECR, "invert": GL.GL_INVERT, "incr_wrap": GL.GL_INCR_WRAP,
              "decr_wrap": GL.GL_DECR_WRAP}


def apply_fog(fog, mode_map=FOG_MODE) -> None:
    """glFog from the eye distance GL computes itself: GL_FOG_COORD_SRC = GL_FRAGMENT_DEPTH
    (Mesa: |z_eye| per vertex, GL_EYE_PLANE_ABSOLUTE_NV), the factor per fragment (GL_NICEST)."""
    if fog.mode == "none":
        GL.glDisable(GL.GL_FOG)
        return
    GL.glEnable(GL.GL_FOG)
    GL.glHint(GL.GL_FOG_HINT, GL.GL_NICEST)
    GL.glFogi(GL.GL_FOG_COORD_SRC, GL.GL_FRAGMENT_DEPTH)
    GL.glFogi(GL.GL_FOG_MODE, mode_map[fog.mode])
    GL.glFogfv(GL.GL_FOG_COLOR, (*(float(c) for c in fog.color), 1.0))
    GL.glFogf(GL.GL_FOG_START, float(fog.start))
    GL.glFogf(GL.GL_FOG_END, float(fog.end))
    GL.glFogf(GL.GL_FOG_DENSITY, float(fog.density))


def apply_alpha(alpha) -> None:
    if alpha.func == "always":
        GL.glDisable(GL.GL_ALPHA_TEST)
        return
    GL.glEnable(GL.GL_ALPHA_TEST)
    GL.glAlphaFunc(COMPARE[alpha.func], float(alpha.ref))


def apply_blend(blend) -> None:
    if not blend.enabled:
        GL.glDisable(GL.GL_BLEND)
        return
    GL.glEnable(GL.GL_BLEND)
    GL.glBlendFuncSeparate(BLEND_FACTOR[blend.src_rgb], BLEND_FACTOR[blend.dst_rgb],
                           BLEND_FACTOR[blend.src_alpha], BLEND_FACTOR[blend.dst_alpha])
    GL.glBlendEquationSeparate(BLEND_EQUATION[blend.equation_rgb], BLEND_EQUATION[blend.equation_alpha])
    GL.glBlendColor(*(float(c) for c in blend.color))


def apply_stencil(st, has_stencil: bool) -> None:
    if not (st.test and has_stencil):
        GL.glDisable(GL.GL_STENCIL_TEST)
        return
    GL.glEnable(GL.GL_STENCIL_TEST)
    GL.glStencilFunc(COMPARE[st.func], int(st.ref), int(st.read_mask))
    GL.glStencilOp(STENCIL_OP[st.sfail], STENCIL_OP[st.dpfail], STENCIL_OP[st.dppass])
    GL.glStencilMask(int(st.write_mask))


def apply_depth(state, has_depth: bool) -> None:
    """Depth test and write mask; without a test GL writes no depth either (spec §Depth)."""
    if has_depth and state.depth_test:
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(COMPARE[state.depth_func])
        GL.glDepthMask(GL.GL_TRUE if state.depth_write else GL.GL_FALSE)
    else:
        GL.glDisable(GL.GL_DEPTH_TEST)
        GL.glDepthMask(GL.GL_FALSE)


def apply_cull(cull: str) -> None:
    if cull == "none":
        GL.glDisable(GL.GL_CULL_FACE)
        return
    GL.glEnable(GL.GL_CULL_FACE)
    GL.glCullFace(GL.GL_BACK if cull == "back" else GL.GL_FRONT)


def apply(state, has_depth: bool, has_stencil: bool, fog_modes=FOG_MODE) -> None:
    """Every per-draw fragment state of a RenderState."""
    apply_depth(state, has_depth)
    apply_cull(state.cull)
    apply_fog(state.fog, fog_modes)
    apply_alpha(state.alpha)
    apply_blend(state.blend)
    apply_stencil(state.stencil, has_stencil)
