"""A differential conformance suite for the classic 3D graphics pipeline."""
__version__ = "0.1.0"
