"""The moderngl backend: real OpenGL drivers (Mesa llvmpipe/softpipe, a GPU's) headless via EGL.

Modules: backend.py (ModernglBackend), glsl.py (the GLSL generator for the
fixed-function state), rawgl.py (the few GL entry points moderngl lacks, via eglGetProcAddress),
gldump.py (what the driver was given, for Frame.debug: GLSL, queried GL state, identity).
See docs/backends.md, section "moderngl".
"""
from .backend import ModernglBackend

__all__ = ["ModernglBackend"]
