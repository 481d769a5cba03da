"""The numba software rasterizer backend (registered as "numba")."""
from .backend import CAPABILITIES, NumbaBackend

__all__ = ["NumbaBackend", "CAPABILITIES"]
