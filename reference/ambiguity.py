"""Candidates and tolerance: what a correct backend of the declared precision may output.

Candidate 0 is the ideal. Candidates 1–8 move every sample by δ·(±1|0, ±1|0), the eight
neighbours: a backend snaps window-space vertices to its subpixel grid (error ≤ half a step)
after a float vertex stage, which moves an edge by at most δ·(|n_x|+|n_y|), the move of the
diagonal neighbour that leans the same way (dEQP's "try the vertex snapped both ways"). A
triangle that lies inside the clip volume with every vertex on the grid cannot be moved by
snapping, so its δ is 0 and its edges (the top-left rule included) must be met exactly.
Candidates 9 and 10 bias every depth comparison and the near/far clip by the declared depth
error in favour of and against the incoming fragment (z-fighting), except against a depth the
same geometry stored (GL's invariance rule makes a redraw tie exactly). They cover a sample
wherever one of the moved samples of 1–8 is covered, so the two faces meeting at a silhouette
edge, which tie in depth exactly there, may take the pixel either way. They also decide the
highlight rule "N·L > 0" with a margin of ±ε (more and less highlight), the one discontinuity
of the lighting model, where a float backend's N·L may fall on either side.

Tolerance per channel: half the output step + declared shading error + sensitivity, where the
sensitivity is |∂c/∂x|·δ + |∂c/∂y|·δ + |∂c/∂a|·ε·|a|, forward-mode derivatives of the colour
of the fragment each candidate kept (moving its triangle's vertices by δ in x, in y, and
rounding its attributes to the vertex stage's mantissa ε), the largest over the candidates;
depth likewise, plus the declared depth error in format steps.
"""
from __future__ import annotations

import numpy as np

from conformance.contract.precision import Precision

from . import quantize

OFFSETS = np.array([(0, 0),
                    (-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1),
                    (0, 0), (0, 0)], dtype=np.float64)
BETA = np.array([0, 0, 0, 0, 0, 0, 0, 0, 0, 1, -1], dtype=np.float64)
VARIANT = np.array([0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2], dtype=np.int32)   # lighting.shade variant
UNION = BETA != 0                  # coverage of these: any of the moved samples of 0–8
N_CANDIDATES = OFFSETS.shape[0]

# How candidates decide a sample exactly on an edge (render's `ties`). "top-left": every candidate
# follows the spec's top-left rule. "any" (what OpenGL allows: no fill convention is mandated, only
# that exactly one of two triangles sharing the edge produces the sample): candidates 1–8 follow
# the eight axis-ordered conventions (piglit's triangle-rasterization list: top-left, left-top,
# top-right, …): a tie goes to the triangle whose interior lies on the primary side of the edge,
# the secondary side deciding an edge parallel to it. Each is consistent, so each candidate still
# covers a shared edge's samples exactly once, both owners of every such sample are candidates,
# and a silhouette edge's samples may be covered or not. Each is paired with the candidate whose
# sample move (OFFSETS) it suits: a diagonal move with the convention leaning the same way, an axis
# move with one whose primary side is across it, so that at a vertex on the grid of a triangle that
# snapping may move (its sample moved onto one of the vertex's edges) either triangle of the
# corner can own the sample.
TIE_RULES = ("top-left", "any")
TOP_LEFT = ((1.0, 0.0), (0.0, 1.0))   # interior to the right (a left edge), else below (a top edge)
CONVENTIONS = (((0, -1), (-1, 0)), ((-1, 0), (0, -1)), ((1, 0), (0, -1)), ((0, 1), (-1, 0)),
               ((0, -1), (1, 0)), ((-1, 0), (0, 1)), ((1, 0), (0, 1)), ((0, 1), (1, 0)))   # candidates 1–8


def tie_directions(ties: str) -> np.ndarray:
    """(K, 2, 2): per candidate, the primary and the secondary side its ties go to."""
    if ties not in TIE_RULES:
        raise ValueError(f"ties must be one of {TIE_RULES}, got {ties!r}")
    dirs = np.tile(np.asarray(TOP_LEFT, np.float64), (N_CANDIDATES, 1, 1))
    if ties == "any":
        dirs[1:9] = np.asarray(CONVENTIONS, np.float64)
    return dirs


def color_tolerance(color: np.ndarray, sensitivity: np.ndarray, fmt: str, precision: Precision):
    return (quantize.color_half_step(color, fmt)
            + precision.shading_ulps / 2.0 ** precision.color_bits + sensitivity)


def depth_tolerance(depth: np.ndarray, sensitivity: np.ndarray, fmt: str, precision: Precision):
    return precision.depth_ulps * quantize.depth_step(np, depth, fmt) + sensitivity


def disagreement(candidates: np.ndarray, tolerance: np.ndarray) -> np.ndarray:
    """(H, W) True where some candidate differs from candidate 0 by more than the tolerance."""
    diff = candidates[1:] - candidates[:1]            # candidate 0 never differs from itself
    np.abs(diff, out=diff)
    diff = diff > tolerance[None]
    axes = tuple(range(3, diff.ndim))
    return np.any(np.any(diff, axis=axes) if axes else diff, axis=0)
