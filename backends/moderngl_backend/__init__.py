"""The moderngl backend: real OpenGL drivers (Mesa llvmpipe/softpipe, a GPU's) headless via EGL.

Modules: backend.py (ModernglBackend), glsl.py (the GLSL generator: one fragment order for
every family) with its parts glsl_fragment.py (alpha test, fog), glsl_seed.py (the lecture's
program) and texture_glsl.py (texture stages); textures.py (the one texture binder);
fragment_state.py (blend, stencil); accum.py (accumulation buffer); lod.py (level of detail);
rawgl.py (the few GL entry points moderngl lacks, via eglGetProcAddress); gldump.py (what the
driver was given, for Frame.debug: GLSL, queried GL state, identity); planted.py (planted bugs).
See docs/backends.md, section "moderngl".
"""
from .backend import ModernglBackend

__all__ = ["ModernglBackend"]
