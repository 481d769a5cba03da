"""What a backend read back from its own target: the Frame the judge holds against an Expectation.

Contract data like the Scene: a backend fills it (docs/backends.md), the judge reads it, and
neither learns anything else about the other. `backends.base` re-exports it with the protocol.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Frame:
    """What a backend read back from its target, row 0 at the top.

    color: (H, W, 4) float32 in [0, 1], the stored values (an RGBA8 target gives k/255).
    depth: (H, W) float64 in [0, 1] as the depth buffer holds it, or None without depth.
    stencil: (H, W) uint8, or None without stencil.
    info: free-form timings and notes for the results file.
    debug: optional text sections, title -> text, saying what the backend gave the renderer it
        drives (for a GL backend: the generated GLSL, the GL state at each draw, the driver's
        identity). The harness keeps them beside a non-passing example's pictures, the feature
        page shows them and `conformance replay --dump-gl` prints them; the judge never reads
        them. Empty: nothing to show (docs/backends.md, "What the driver was given").
    """
    color: np.ndarray
    depth: np.ndarray | None = None
    stencil: np.ndarray | None = None
    info: dict = field(default_factory=dict)
    debug: dict = field(default_factory=dict)
