"""What the reference promises about a scene: the ideal image and how far a backend may stray.

The judge (conformance.compare) reads this; the reference fills it. All arrays are
float64 with row 0 at the top, shaped like the target (H, W, ...).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Expectation:
    """The reference's answer for one scene under one declared precision.

    color: (H, W, 4) the ideal colour, already quantised to the target's colour format.
    color_candidates: (K, H, W, 4) every value an ambiguous pixel may legitimately take
        (index 0 is `color`); a pixel passes if it is within tolerance of any candidate.
    color_tolerance: (H, W, 4) allowed absolute difference per channel (format step +
        declared arithmetic error + sensitivity of the pixel to the declared precision).
    ambiguous: (H, W) bool, True where the candidates disagree (edges within the
        declared subpixel precision, depth ties under the format's resolution).
    depth, depth_candidates (K, H, W), depth_tolerance (H, W): the same for the depth
        buffer as stored (quantised to the format), or None when the target has none.
    stencil: (H, W) uint8 or None.
    info: timings, compile counts, bucket sizes.
    """
    color: np.ndarray
    color_candidates: np.ndarray
    color_tolerance: np.ndarray
    ambiguous: np.ndarray
    depth: np.ndarray | None = None
    depth_candidates: np.ndarray | None = None
    depth_tolerance: np.ndarray | None = None
    stencil: np.ndarray | None = None
    info: dict = field(default_factory=dict)
