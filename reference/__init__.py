"""The float64 JAX reference renderer: the exact side of every comparison (docs/spec.md).

    from reference import render
    expectation = render(scene, precision)

Imports only the Scene and Precision contracts from `conformance`, never a backend.
"""
from . import jaxconfig  # noqa: F401  (x64 and the compilation cache first)
from .expectation import Expectation
from .render import compilation_count, render

__all__ = ["render", "compilation_count", "Expectation"]
