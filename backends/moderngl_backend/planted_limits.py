"""Planted bugs at the limits no scene used to reach, on the GL backend: each variant
has the driver draw the scene with one field's limit lost (the state GL is given, as a wrong
glStencilMask or glAccum value would be), so the suite must reach that limit to see it
(tests/test_planted_limits.py shows each caught on llvmpipe).
"""
from __future__ import annotations

from dataclasses import replace

from .backend import ModernglBackend


def _rewrite_passes(scene, per_pass):
    return replace(scene, passes=tuple(per_pass(p) for p in scene.passes))


class AccumReturnAsOneGL(ModernglBackend):
    """The accumulation buffer's return ignores its value: every return writes the buffer × 1."""
    name = "planted-gl-accum-return-as-one"

    def render(self, scene):
        def one(p):
            return replace(p, accum=tuple(replace(a, value=1.0) if a.op == "return" else a for a in p.accum))
        return super().render(_rewrite_passes(scene, one))


class StencilWriteMaskIgnoredGL(ModernglBackend):
    """The stencil write mask is ignored: every stencil write changes all eight bits."""
    name = "planted-gl-stencil-write-mask-ignored"

    def render(self, scene):
        def full(p):
            return replace(p, draws=tuple(
                replace(d, state=replace(d.state, stencil=replace(d.state.stencil, write_mask=255))) for d in p.draws))
        return super().render(_rewrite_passes(scene, full))
