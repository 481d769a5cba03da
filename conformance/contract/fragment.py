"""The per-fragment state of a draw and the accumulation ops of a pass (the fragment family).

Fog, alpha test, stencil and blending ride on a draw's RenderState; accumulation-buffer ops
run at the end of a pass. Every field defaults to "off" (GL's defaults), so scene files written
before these fields existed load unchanged and draw as before. Semantics: docs/spec.md,
"Per-fragment operations"; this module only checks shape and range, and which buffers a pass
reads (a stencil test without a stencil buffer, an accumulation op without an accumulation
buffer are errors, not silent no-ops).
"""
from __future__ import annotations

from dataclasses import dataclass

from .validation import SceneError, array, boolean, choice, integer, number, tuple_of

FOG_MODES = ("none", "linear", "exp", "exp2")
COMPARE_FUNCS = ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")
BLEND_FACTORS = ("zero", "one", "src_color", "one_minus_src_color", "dst_color", "one_minus_dst_color",
                 "src_alpha", "one_minus_src_alpha", "dst_alpha", "one_minus_dst_alpha",
                 "constant_color", "one_minus_constant_color", "constant_alpha",
                 "one_minus_constant_alpha", "src_alpha_saturate")
BLEND_EQUATIONS = ("add", "subtract", "reverse_subtract", "min", "max")
STENCIL_OPS = ("keep", "zero", "replace", "incr", "decr", "invert", "incr_wrap", "decr_wrap")
ACCUM_OPS = ("accum", "load", "mult", "add", "return")
MAX_ACCUM_OPS = 8           # per pass; more is a typo, not a scene
MAX_FOG_DISTANCE = 1e6


@dataclass(frozen=True, eq=False)
class Fog:
    """C = f·C_s + (1 − f)·C_f on RGB (lecture §Fog), z = the eye distance of the fragment."""
    mode: str = "none"
    color: tuple = (1.0, 1.0, 1.0)
    start: float = 0.0
    end: float = 1.0
    density: float = 1.0

    def _validate(self, path):
        s = object.__setattr__
        choice(f"{path}.mode", self.mode, FOG_MODES)
        s(self, "color", array(f"{path}.color", self.color, shape=(3,)))
        if (self.color < 0).any() or (self.color > 1).any():
            raise SceneError(f"{path}.color", "components must lie in [0, 1]")
        s(self, "start", number(f"{path}.start", self.start, -MAX_FOG_DISTANCE, MAX_FOG_DISTANCE))
        s(self, "end", number(f"{path}.end", self.end, -MAX_FOG_DISTANCE, MAX_FOG_DISTANCE))
        s(self, "density", number(f"{path}.density", self.density, 0.0, 1e3))
        if self.mode == "linear" and self.end == self.start:
            raise SceneError(f"{path}.end", f"linear fog needs end != start (both {self.start})")


@dataclass(frozen=True, eq=False)
class AlphaTest:
    """The fragment passes when `alpha FUNC ref`; `always` is off."""
    func: str = "always"
    ref: float = 0.0

    def _validate(self, path):
        choice(f"{path}.func", self.func, COMPARE_FUNCS)
        object.__setattr__(self, "ref", number(f"{path}.ref", self.ref, 0.0, 1.0))


@dataclass(frozen=True, eq=False)
class Blend:
    """OpenGL blending: result = equation(src·factor_src, dst·factor_dst), RGB and alpha apart."""
    enabled: bool = False
    src_rgb: str = "one"
    dst_rgb: str = "zero"
    src_alpha: str = "one"
    dst_alpha: str = "zero"
    equation_rgb: str = "add"
    equation_alpha: str = "add"
    color: tuple = (0.0, 0.0, 0.0, 0.0)

    def _validate(self, path):
        object.__setattr__(self, "enabled", boolean(f"{path}.enabled", self.enabled))
        for name in ("src_rgb", "dst_rgb", "src_alpha", "dst_alpha"):
            choice(f"{path}.{name}", getattr(self, name), BLEND_FACTORS)
        for name in ("equation_rgb", "equation_alpha"):
            choice(f"{path}.{name}", getattr(self, name), BLEND_EQUATIONS)
        object.__setattr__(self, "color", array(f"{path}.color", self.color, shape=(4,)))
        if (self.color < 0).any() or (self.color > 1).any():
            raise SceneError(f"{path}.color", "components must lie in [0, 1]")


@dataclass(frozen=True, eq=False)
class Stencil:
    """Test `(ref & read_mask) FUNC (stored & read_mask)`; then sfail / dpfail / dppass, written
    through write_mask. `test: false` is off (nothing read, nothing written)."""
    test: bool = False
    func: str = "always"
    ref: int = 0
    read_mask: int = 255
    write_mask: int = 255
    sfail: str = "keep"
    dpfail: str = "keep"
    dppass: str = "keep"

    def _validate(self, path):
        s = object.__setattr__
        s(self, "test", boolean(f"{path}.test", self.test))
        choice(f"{path}.func", self.func, COMPARE_FUNCS)
        for name in ("ref", "read_mask", "write_mask"):
            s(self, name, integer(f"{path}.{name}", getattr(self, name), 0, 255))
        for name in ("sfail", "dpfail", "dppass"):
            choice(f"{path}.{name}", getattr(self, name), STENCIL_OPS)


@dataclass(frozen=True, eq=False)
class Accum:
    """One glAccum at the end of a pass: accum A += v·C, load A = v·C, mult A = v·A,
    add A = A + v, return C = v·A (C is the colour buffer as stored, A the float accumulator)."""
    op: str = "accum"
    value: float = 1.0

    def _validate(self, path):
        choice(f"{path}.op", self.op, ACCUM_OPS)
        object.__setattr__(self, "value", number(f"{path}.value", self.value, -1e6, 1e6))


def validate_state(state, path):
    """The fragment fields of a RenderState (called from RenderState._validate)."""
    for name, kind in (("fog", Fog), ("alpha", AlphaTest), ("blend", Blend), ("stencil", Stencil)):
        value = getattr(state, name)
        if not isinstance(value, kind):
            raise SceneError(f"{path}.{name}", f"expected {kind.__name__}, got {value!r:.40}")
        value._validate(f"{path}.{name}")


def validate_accum(ops, path):
    """A pass's accumulation ops (called from Pass._validate)."""
    ops = tuple_of(path, ops, Accum)
    if len(ops) > MAX_ACCUM_OPS:
        raise SceneError(path, f"{len(ops)} accumulation ops exceeds {MAX_ACCUM_OPS}")
    for i, op in enumerate(ops):
        op._validate(f"{path}[{i}]")
    return ops


def check_buffers(target, passes):
    """Every buffer a pass reads must exist on the target (called from Scene.__post_init__)."""
    for i, p in enumerate(passes):
        if p.accum and not target.accum_buffer:
            raise SceneError(f"passes[{i}].accum", "the target has no accumulation buffer "
                             "(set target.accum_buffer: true)")
        if not target.stencil_bits:
            for j, d in enumerate(p.draws):
                if d.state.stencil.test:
                    raise SceneError(f"passes[{i}].draws[{j}].state.stencil.test",
                                     "the target has no stencil buffer (target.stencil_bits is 0)")

