"""A headless OpenGL *compatibility* context through EGL, made with PyOpenGL.

The fixed-function API (glLight, glFog, glTexEnv, the matrix stack) lives only in the
compatibility profile, so the context is created with
EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT on Mesa's surfaceless platform
(EGL_MESA_platform_surfaceless): no window, no pbuffer; the backend draws into its own
framebuffer objects. The driver is picked the way Mesa reads it, from the environment, before
the first EGL display of the process exists: GALLIUM_DRIVER names the gallium driver,
LIBGL_ALWAYS_SOFTWARE keeps the loader on the software rasterizers, and glvnd's
__EGL_VENDOR_LIBRARY_FILENAMES points at Mesa's vendor file so a machine's NVIDIA EGL is not
chosen. PyOpenGL reads PYOPENGL_PLATFORM once, at its first import, so that is set here too.
"""
from __future__ import annotations

import ctypes
import os

SOFTWARE_DRIVERS = ("llvmpipe", "softpipe", "swrast")
MESA_EGL_VENDOR = "/usr/share/glvnd/egl_vendor.d/50_mesa.json"
EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
INSTALL_HINT = "apt-get install libegl1 libgl1-mesa-dri python3-opengl (or pip install PyOpenGL)"


class ContextError(RuntimeError):
    """No compatibility context here; the message says which step failed."""


def choose_driver(driver: str) -> None:
    """Set Mesa's driver-selection variables for `driver` ('auto' leaves the environment alone)."""
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    if driver == "auto":
        return
    os.environ["GALLIUM_DRIVER"] = driver
    if driver in SOFTWARE_DRIVERS:
        os.environ["LIBGL_ALWAYS_SOFTWARE"] = "1"
        if os.path.exists(MESA_EGL_VENDOR) and "__EGL_VENDOR_LIBRARY_FILENAMES" not in os.environ:
            os.environ["__EGL_VENDOR_LIBRARY_FILENAMES"] = MESA_EGL_VENDOR


class CompatContext:
    """An EGL display and a current compatibility-profile context (no surface)."""

    def __init__(self):
        try:
            from OpenGL import EGL
        except ImportError as exc:
            raise ContextError(f"cannot import PyOpenGL's EGL ({exc}); {INSTALL_HINT}") from None
        self._egl = EGL
        get_display = getattr(EGL, "eglGetPlatformDisplayEXT", None)
        if not get_display:
            raise ContextError("EGL has no eglGetPlatformDisplayEXT (EGL_EXT_platform_base)")
        self.display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL.EGL_DEFAULT_DISPLAY, None)
        major, minor = EGL.EGLint(), EGL.EGLint()
        if not self.display or not EGL.eglInitialize(self.display, ctypes.pointer(major), ctypes.pointer(minor)):
            raise ContextError("eglInitialize failed on the surfaceless platform (is Mesa's EGL installed?)")
        config = EGL.EGLConfig()
        count = EGL.EGLint()
        # EGL_SURFACE_TYPE 0: any config (the default, EGL_WINDOW_BIT, matches none without a window)
        attrs = (EGL.EGLint * 13)(EGL.EGL_SURFACE_TYPE, 0, EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT, EGL.EGL_RED_SIZE, 8,
                                  EGL.EGL_GREEN_SIZE, 8, EGL.EGL_BLUE_SIZE, 8, EGL.EGL_ALPHA_SIZE, 8, EGL.EGL_NONE)
        if not EGL.eglChooseConfig(self.display, attrs, ctypes.pointer(config), 1, ctypes.pointer(count)) \
                or count.value < 1:
            raise ContextError("no EGL config renders desktop OpenGL with RGBA8")
        if not EGL.eglBindAPI(EGL.EGL_OPENGL_API):
            raise ContextError("eglBindAPI(EGL_OPENGL_API) failed")
        ctx_attrs = (EGL.EGLint * 3)(EGL.EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                     EGL.EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL.EGL_NONE)
        self.context = EGL.eglCreateContext(self.display, config, EGL.EGL_NO_CONTEXT, ctx_attrs)
        if not self.context:
            raise ContextError("eglCreateContext refused a compatibility-profile context")
        if not EGL.eglMakeCurrent(self.display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, self.context):
            raise ContextError("eglMakeCurrent without a surface failed (EGL_KHR_surfaceless_context)")

    def release(self) -> None:
        EGL = self._egl
        if self.context:
            EGL.eglMakeCurrent(self.display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, EGL.EGL_NO_CONTEXT)
            EGL.eglDestroyContext(self.display, self.context)
            self.context = None
        if self.display:
            EGL.eglTerminate(self.display)
            self.display = None
