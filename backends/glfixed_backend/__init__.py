"""The glfixed backend: a Scene drawn by OpenGL's own fixed-function pipeline (compatibility
profile, EGL surfaceless, PyOpenGL) — Mesa's implementation of glLight, glFog, glTexEnv,
glTexGen as a second opinion on the suite's reading of the lecture. See docs/backends.md, "glfixed".

Modules: egl.py (the context), backend.py (GlfixedBackend), lighting.py (matrix stack, lights,
materials), fragment.py (fog, alpha, blend, stencil, depth), textures.py and draw.py (units,
texgen, vertex arrays), support.py (what fixed function cannot stand for), lod.py, planted.py.
"""
import os

# PyOpenGL picks its platform once, at its first import (the modules below import it): EGL,
# the only one this backend uses. The driver itself is chosen later, before the first display.
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

from .backend import GlfixedBackend  # noqa: E402

__all__ = ["GlfixedBackend"]
