"""The Backend protocol: what every renderer under test offers the runner.

A backend receives a Scene (conformance.scene) and returns a Frame read from its own
target. It declares which features it supports and how precise it is; the judge turns
that declaration into tolerance. Backends never import `reference`, nor each other.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from conformance.precision import Precision
from conformance.scene import Scene


class Unsupported(Exception):
    """Raised by render() for a scene using something the backend cannot draw.

    The runner records the example as `unsupported`, never as `fail`.
    """


class BackendUnavailable(Exception):
    """The backend cannot start here (no EGL display, missing driver); the message says why."""


@dataclass
class Frame:
    """What a backend read back from its target, row 0 at the top.

    color: (H, W, 4) float32 in [0, 1], the stored values (an RGBA8 target gives k/255).
    depth: (H, W) float64 in [0, 1] as the depth buffer holds it, or None without depth.
    stencil: (H, W) uint8, or None without stencil.
    info: free-form timings and notes for the results file.
    """
    color: np.ndarray
    depth: np.ndarray | None = None
    stencil: np.ndarray | None = None
    info: dict = field(default_factory=dict)


@runtime_checkable
class Backend(Protocol):
    name: str

    def describe(self) -> dict:
        """Identity for results: {'driver', 'renderer', 'version', ...} as plain strings."""

    def capabilities(self) -> frozenset:
        """Feature ids (conformance catalogue) this backend renders; others are `unsupported`."""

    def precision(self) -> Precision:
        """Declared arithmetic precision (subpixel bits, depth formats, ...)."""

    def render(self, scene: Scene) -> Frame:
        """Draw the scene from cleared buffers and read everything back."""

    def close(self) -> None:
        """Release every resource the backend holds."""
