"""The accumulation buffer, which the GL core profile dropped, as an RGBA32F texture target
(docs/backends.md, "Accumulation buffer"): each glAccum op is a full-screen triangle.

  accum v   A += v·C   (blend ONE, ONE)          load v  A = v·C
  mult v    A = v·A    (blend ZERO, SRC_COLOR)   add v   A += v   (blend ONE, ONE)
  return v  C = v·A    drawn into the scene's framebuffer (its format clamps and rounds)

C is read with texelFetch at the fragment's own pixel from the scene's colour texture, so the
ops are exact per sample (no filtering) and the orientation of both buffers is the same.
float32 throughout: an RGBA16F accumulator drifts by more than 2% after 1000 small additions.
"""
from __future__ import annotations

import numpy as np

from . import rawgl

NEAREST = 0x2600

VERTEX = """#version 330 core
in vec2 in_xy;
void main() { gl_Position = vec4(in_xy, 0.0, 1.0); }
"""
FRAGMENT = """#version 330 core
uniform sampler2D u_source;
uniform float u_value;
uniform int u_constant;     // 1: write vec4(u_value) (mult, add); 0: u_value * source
out vec4 f_color;
void main() {
    f_color = (u_constant == 1) ? vec4(u_value) : u_value * texelFetch(u_source, ivec2(gl_FragCoord.xy), 0);
}
"""


class Accumulator:
    """An RGBA32F accumulation target for one scene, released with the scene's objects."""

    def __init__(self, ctx, keep, width, height):
        self.ctx = ctx
        self.texture = keep(ctx.texture((width, height), 4, dtype="f4"))
        self.texture.filter = (NEAREST, NEAREST)    # complete without mipmaps (texelFetch needs it)
        self.fbo = keep(ctx.framebuffer(color_attachments=[self.texture]))
        self.fbo.use()
        rawgl.glClearColor(0.0, 0.0, 0.0, 0.0)
        rawgl.glClear(rawgl.GL_COLOR_BUFFER_BIT)
        self.program = keep(ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT))
        tri = np.array([[-1.0, -1.0], [3.0, -1.0], [-1.0, 3.0]], dtype=np.float32)
        self.vao = keep(ctx.vertex_array(self.program, [(keep(ctx.buffer(tri.tobytes())), "2f", "in_xy")]))

    def run(self, ops, scene_fbo, scene_texture) -> None:
        """The pass's ops in order; leaves the scene's framebuffer bound."""
        self.ctx.enable_only(0)
        for cap in (rawgl.GL_STENCIL_TEST, rawgl.GL_DEPTH_TEST, rawgl.GL_CULL_FACE, rawgl.GL_SCISSOR_TEST):
            rawgl.glDisable(cap)
        rawgl.glColorMask(1, 1, 1, 1)
        rawgl.glDepthMask(0)
        for op in ops:
            v = float(op.value)
            self.program["u_value"].value = v
            if op.op == "return":
                scene_fbo.use()
                self._draw(self.texture, constant=False, blend=None)
                continue
            self.fbo.use()
            if op.op == "accum":
                self._draw(scene_texture, constant=False, blend=(rawgl.GL_ONE, rawgl.GL_ONE))
            elif op.op == "load":
                self._draw(scene_texture, constant=False, blend=None)
            elif op.op == "mult":
                self._draw(None, constant=True, blend=(rawgl.GL_ZERO, rawgl.GL_SRC_COLOR))
            else:                                  # add
                self._draw(None, constant=True, blend=(rawgl.GL_ONE, rawgl.GL_ONE))
        rawgl.glDisable(rawgl.GL_BLEND)
        scene_fbo.use()

    def _draw(self, source, *, constant, blend) -> None:
        if source is not None:
            source.use(location=0)
        self.program["u_source"].value = 0
        self.program["u_constant"].value = 1 if constant else 0
        if blend is None:
            rawgl.glDisable(rawgl.GL_BLEND)
        else:
            rawgl.glEnable(rawgl.GL_BLEND)
            rawgl.glBlendFuncSeparate(blend[0], blend[1], blend[0], blend[1])
            rawgl.glBlendEquationSeparate(rawgl.GL_FUNC_ADD, rawgl.GL_FUNC_ADD)
        self.vao.render()
