"""What a renderer declares about its own arithmetic; the reference turns it into tolerance.

This is contract data like the Scene: backends fill it in, the reference reads it, and
neither learns anything else about the other.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Precision:
    """Declared precision of a backend (docs/backends.md, docs/policy.md).

    subpixel_bits: fractional bits of snapped window coordinates (GL_SUBPIXEL_BITS).
    vertex_mantissa_bits: mantissa bits of the vertex stage (24 = float32).
    color_bits: bits per channel of the colour the backend computes before output
        quantisation (8 for RGBA8 targets, 24 for float targets).
    shading_ulps: extra colour error of the backend's shading arithmetic, in units of
        1/2^color_bits (e.g. float32 lighting, interpolation rounding).
    depth_ulps: depth error allowed on top of the format's own quantisation, in units of
        the format's step.
    derivative: 'quad' (2x2 finite differences, as GPUs do) or 'exact'.
    """
    subpixel_bits: int = 8
    vertex_mantissa_bits: int = 24
    color_bits: int = 8
    shading_ulps: float = 1.0
    depth_ulps: float = 2.0
    derivative: str = "quad"
    depth_formats: tuple = ("d16", "d24", "d32f")
    lod_bits: int = 8
    uv_subtexel_bits: int = 8
    filter_weight_bits: int = 8
    texture_latitude: str = "exact"

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "Precision":
        data = dict(data)
        if "depth_formats" in data:
            data["depth_formats"] = tuple(data["depth_formats"])
        return cls(**data)
