"""The few raw OpenGL entry points moderngl does not wrap, called through ctypes.

Why this module exists. moderngl (5.13) covers programs, buffers, vertex arrays, colour
renderbuffers and framebuffer objects, but it has no API for:

* ``glClipControl`` (GL 4.5 / ARB_clip_control): the spec's clip volume is ``0 <= z <= w`` and the
  window depth is ``z_ndc`` itself, which is ``glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)``;
* stencil state (``glStencilFunc/Op/Mask``, ``glClearStencil``) - ``Framebuffer.clear()`` clears
  colour and depth only, and always both;
* ``glBlendColor``, and ``glBlendFuncSeparate``/``glBlendEquationSeparate`` with the constant-colour
  factors, which moderngl's ``blend_func`` has no names for;
* depth/stencil attachments of a chosen internal format: moderngl's ``depth_renderbuffer`` and
  ``depth_texture`` are always ``GL_DEPTH_COMPONENT24``, so d16, d32f and packed depth-stencil
  (``GL_DEPTH24_STENCIL8``, ``GL_DEPTH32F_STENCIL8``) need ``glRenderbufferStorage`` and
  ``glFramebufferRenderbuffer`` on moderngl's framebuffer object;
* reading the stencil buffer (``glReadPixels(GL_STENCIL_INDEX)``) and plain ``glGetIntegerv``.

How. Entry points are resolved with ``eglGetProcAddress`` from the same ``libEGL`` that
glcontext loaded (``ctypes.util.find_library('EGL')``). Through libglvnd and Mesa, EGL returns
dispatch stubs for core *and* extension functions (EGL_KHR_get_all_proc_addresses), which call
into whatever context is current on this thread - the moderngl context, since a backend owns
exactly one context and renders from one thread. PyOpenGL would do the same with a much larger
dependency; nothing else in the backend talks to GL behind moderngl's back.

Every function is looked up lazily and cached; ``has(name)`` tells whether the driver offers it.
"""
from __future__ import annotations

import ctypes
import ctypes.util

# ---------------------------------------------------------------- enums (from the GL registry)
GL_NO_ERROR = 0
GL_DEPTH_BUFFER_BIT = 0x00000100
GL_STENCIL_BUFFER_BIT = 0x00000400
GL_COLOR_BUFFER_BIT = 0x00004000

GL_NEVER, GL_LESS, GL_EQUAL, GL_LEQUAL = 0x0200, 0x0201, 0x0202, 0x0203
GL_GREATER, GL_NOTEQUAL, GL_GEQUAL, GL_ALWAYS = 0x0204, 0x0205, 0x0206, 0x0207
GL_KEEP, GL_REPLACE, GL_INCR, GL_DECR, GL_INVERT = 0x1E00, 0x1E01, 0x1E02, 0x1E03, 0x150A
GL_INCR_WRAP, GL_DECR_WRAP, GL_ZERO = 0x8507, 0x8508, 0

# blending factors and equations (GL 4.5 core §17.3, Blending)
GL_ONE, GL_SRC_COLOR, GL_ONE_MINUS_SRC_COLOR, GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA = 1, 0x0300, 0x0301, 0x0302, 0x0303
GL_DST_ALPHA, GL_ONE_MINUS_DST_ALPHA, GL_DST_COLOR, GL_ONE_MINUS_DST_COLOR = 0x0304, 0x0305, 0x0306, 0x0307
GL_SRC_ALPHA_SATURATE = 0x0308
GL_CONSTANT_COLOR, GL_ONE_MINUS_CONSTANT_COLOR = 0x8001, 0x8002
GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA = 0x8003, 0x8004
GL_FUNC_ADD, GL_MIN, GL_MAX, GL_FUNC_SUBTRACT, GL_FUNC_REVERSE_SUBTRACT = 0x8006, 0x8007, 0x8008, 0x800A, 0x800B

GL_DEPTH_TEST = 0x0B71
GL_STENCIL_TEST = 0x0B90
GL_CULL_FACE = 0x0B44
GL_BLEND = 0x0BE2
GL_DITHER = 0x0BD0
GL_SCISSOR_TEST = 0x0C11
GL_POLYGON_OFFSET_FILL = 0x8037
GL_SAMPLE_ALPHA_TO_COVERAGE = 0x809E
GL_SAMPLE_COVERAGE = 0x80A0
GL_MULTISAMPLE = 0x809D
GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F   # the spec reads a cube face clamped to its edges
GL_DEPTH_CLAMP = 0x864F
GL_FRAMEBUFFER_SRGB = 0x8DB9
GL_RASTERIZER_DISCARD = 0x8C89
GL_COLOR_LOGIC_OP = 0x0BF2
GL_PROGRAM_POINT_SIZE = 0x8642

GL_SUBPIXEL_BITS = 0x0D50
GL_MAX_SAMPLES = 0x8D57
GL_MAX_TEXTURE_MAX_ANISOTROPY = 0x84FF
GL_CLIP_ORIGIN = 0x935C
GL_CLIP_DEPTH_MODE = 0x935D
GL_LOWER_LEFT = 0x8CA1
GL_UPPER_LEFT = 0x8CA2
GL_NEGATIVE_ONE_TO_ONE = 0x935E
GL_ZERO_TO_ONE = 0x935F

GL_FRAMEBUFFER = 0x8D40
GL_RENDERBUFFER = 0x8D41
GL_FRAMEBUFFER_COMPLETE = 0x8CD5
GL_DEPTH_ATTACHMENT = 0x8D00
GL_STENCIL_ATTACHMENT = 0x8D20
GL_DEPTH_STENCIL_ATTACHMENT = 0x821A
GL_RENDERBUFFER_DEPTH_SIZE = 0x8D54
GL_RENDERBUFFER_STENCIL_SIZE = 0x8D55

GL_DEPTH_COMPONENT16 = 0x81A5
GL_DEPTH_COMPONENT24 = 0x81A6
GL_DEPTH_COMPONENT32F = 0x8CAC
GL_DEPTH24_STENCIL8 = 0x88F0
GL_DEPTH32F_STENCIL8 = 0x8CAD
GL_STENCIL_INDEX8 = 0x8D48

GL_STENCIL_INDEX = 0x1901
GL_DEPTH_COMPONENT = 0x1902
GL_UNSIGNED_BYTE = 0x1401
GL_FLOAT = 0x1406
GL_PACK_ALIGNMENT = 0x0D05
GL_UNPACK_ALIGNMENT = 0x0CF5
GL_NONE = 0

_u, _i, _f, _d = ctypes.c_uint, ctypes.c_int, ctypes.c_float, ctypes.c_double
_p = ctypes.c_void_p
_SIGNATURES = {  # name: (restype, argtypes)
    "glClipControl": (None, [_u, _u]),
    "glSamplerParameteri": (None, [_u, _u, _i]),
    "glSamplerParameterf": (None, [_u, _u, _f]),
    "glStencilFunc": (None, [_u, _i, _u]),
    "glStencilFuncSeparate": (None, [_u, _u, _i, _u]),
    "glStencilOp": (None, [_u, _u, _u]),
    "glStencilOpSeparate": (None, [_u, _u, _u, _u]),
    "glStencilMask": (None, [_u]),
    "glClearStencil": (None, [_i]),
    "glClearColor": (None, [_f, _f, _f, _f]),
    "glClearDepth": (None, [_d]),
    "glClear": (None, [_u]),
    "glBlendColor": (None, [_f, _f, _f, _f]),
    "glBlendFuncSeparate": (None, [_u, _u, _u, _u]),
    "glBlendEquationSeparate": (None, [_u, _u]),
    "glColorMask": (None, [ctypes.c_ubyte] * 4),
    "glDepthMask": (None, [ctypes.c_ubyte]),
    "glDepthFunc": (None, [_u]),
    "glDepthRange": (None, [_d, _d]),
    "glEnable": (None, [_u]),
    "glDisable": (None, [_u]),
    "glIsEnabled": (ctypes.c_ubyte, [_u]),
    "glGetBooleanv": (None, [_u, ctypes.POINTER(ctypes.c_ubyte)]),
    "glGetDoublev": (None, [_u, ctypes.POINTER(_d)]),
    "glGetString": (ctypes.c_char_p, [_u]),
    "glGetFramebufferAttachmentParameteriv": (None, [_u, _u, _u, ctypes.POINTER(_i)]),
    "glGetIntegerv": (None, [_u, ctypes.POINTER(_i)]),
    "glGetFloatv": (None, [_u, ctypes.POINTER(_f)]),
    "glGetError": (_u, []),
    "glFinish": (None, []),
    "glPixelStorei": (None, [_u, _i]),
    "glBindTexture": (None, [_u, _u]),
    "glTexSubImage2D": (None, [_u, _i, _i, _i, _i, _i, _u, _u, ctypes.c_char_p]),
    "glReadBuffer": (None, [_u]),
    "glReadPixels": (None, [_i, _i, _i, _i, _u, _u, _p]),
    "glGenRenderbuffers": (None, [_i, ctypes.POINTER(_u)]),
    "glDeleteRenderbuffers": (None, [_i, ctypes.POINTER(_u)]),
    "glBindRenderbuffer": (None, [_u, _u]),
    "glRenderbufferStorage": (None, [_u, _u, _i, _i]),
    "glGetRenderbufferParameteriv": (None, [_u, _u, ctypes.POINTER(_i)]),
    "glBindFramebuffer": (None, [_u, _u]),
    "glFramebufferRenderbuffer": (None, [_u, _u, _u, _u]),
    "glCheckFramebufferStatus": (_u, [_u]),
    "glIsBuffer": (ctypes.c_ubyte, [_u]),
    "glIsProgram": (ctypes.c_ubyte, [_u]),
    "glIsVertexArray": (ctypes.c_ubyte, [_u]),
    "glIsFramebuffer": (ctypes.c_ubyte, [_u]),
    "glIsRenderbuffer": (ctypes.c_ubyte, [_u]),
    # texture state for the dump (gldump.textures): what each sampler uniform reads
    "glGetProgramiv": (None, [_u, _u, ctypes.POINTER(_i)]),
    "glGetActiveUniform": (None, [_u, _u, _i, ctypes.POINTER(_i), ctypes.POINTER(_i), ctypes.POINTER(_u), ctypes.c_char_p]),
    "glGetUniformLocation": (_i, [_u, ctypes.c_char_p]),
    "glGetUniformiv": (None, [_u, _i, ctypes.POINTER(_i)]),
    "glActiveTexture": (None, [_u]),
    "glGetTexParameteriv": (None, [_u, _u, ctypes.POINTER(_i)]),
    "glGetTexLevelParameteriv": (None, [_u, _i, _u, ctypes.POINTER(_i)]),
    "glGetSamplerParameteriv": (None, [_u, _u, ctypes.POINTER(_i)]),
    "glGetSamplerParameterfv": (None, [_u, _u, ctypes.POINTER(_f)]),
    "glGetTexParameterfv": (None, [_u, _u, ctypes.POINTER(_f)]),
}

_egl = None
_cache: dict = {}


class RawGLError(RuntimeError):
    """An entry point is missing or a call left a GL error."""


def _libegl():
    global _egl
    if _egl is None:
        name = ctypes.util.find_library("EGL") or "libEGL.so.1"
        lib = ctypes.CDLL(name)
        lib.eglGetProcAddress.restype = ctypes.c_void_p
        lib.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        _egl = lib
    return _egl


def proc(name: str):
    """The ctypes function for GL entry point `name` (RawGLError if the driver lacks it)."""
    fn = _cache.get(name)
    if fn is None:
        restype, argtypes = _SIGNATURES[name]
        address = _libegl().eglGetProcAddress(name.encode())
        if not address:
            raise RawGLError(f"{name} is not available from this EGL/GL driver")
        fn = ctypes.CFUNCTYPE(restype, *argtypes)(address)
        _cache[name] = fn
    return fn


def has(name: str) -> bool:
    try:
        proc(name)
        return True
    except (RawGLError, OSError):
        return False


def __getattr__(name):  # rawgl.glClear(...) and friends
    if name in _SIGNATURES:
        return proc(name)
    raise AttributeError(name)


# ---------------------------------------------------------------- small conveniences

def get_integer(pname: int, count: int = 1):
    values = (_i * max(count, 4))()
    proc("glGetIntegerv")(pname, values)
    return values[0] if count == 1 else list(values[:count])


def get_float(pname: int) -> float:
    values = (_f * 4)()
    proc("glGetFloatv")(pname, values)
    return float(values[0])


def drain_errors() -> list:
    """Read and clear every pending GL error code."""
    errors = []
    get_error = proc("glGetError")
    for _ in range(32):
        code = get_error()
        if code == GL_NO_ERROR:
            break
        errors.append(code)
    return errors


def check(what: str) -> None:
    errors = drain_errors()
    if errors:
        raise RawGLError(f"{what}: GL error {', '.join(hex(e) for e in errors)}")


def gen_renderbuffer(internal_format: int, width: int, height: int) -> int:
    name = _u(0)
    proc("glGenRenderbuffers")(1, ctypes.byref(name))
    proc("glBindRenderbuffer")(GL_RENDERBUFFER, name.value)
    proc("glRenderbufferStorage")(GL_RENDERBUFFER, internal_format, width, height)
    proc("glBindRenderbuffer")(GL_RENDERBUFFER, 0)
    return name.value


def renderbuffer_bits(name: int) -> tuple:
    """(depth bits, stencil bits) of a renderbuffer as the driver allocated it."""
    value = _i(0)
    proc("glBindRenderbuffer")(GL_RENDERBUFFER, name)
    proc("glGetRenderbufferParameteriv")(GL_RENDERBUFFER, GL_RENDERBUFFER_DEPTH_SIZE, ctypes.byref(value))
    depth = value.value
    proc("glGetRenderbufferParameteriv")(GL_RENDERBUFFER, GL_RENDERBUFFER_STENCIL_SIZE, ctypes.byref(value))
    proc("glBindRenderbuffer")(GL_RENDERBUFFER, 0)
    return depth, value.value


def delete_renderbuffer(name: int) -> None:
    if name:
        proc("glDeleteRenderbuffers")(1, ctypes.byref(_u(name)))


def read_pixels(x, y, width, height, fmt, gltype, out) -> None:
    """glReadPixels into the numpy array `out` (C-contiguous, sized by the caller)."""
    proc("glPixelStorei")(GL_PACK_ALIGNMENT, 1)
    proc("glReadPixels")(x, y, width, height, fmt, gltype, out.ctypes.data_as(ctypes.c_void_p))
