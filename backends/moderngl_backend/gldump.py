"""What the driver was given, for Frame.debug: the generated GLSL, the GL state at each draw as
the driver reports it back (glGet*, not what the backend meant to set), the framebuffer's
attachments and the driver's identity (docs/backends.md, "What the driver was given").

A driver developer reading a failure needs to rule out the suite's own GLSL generator and state
setup before blaming the driver: with the sources and the queried state the draw can be
reproduced by hand in any GL program, without this suite. The state is read just before each
draw call; the uniforms are the float32 values the backend wrote.
"""
from __future__ import annotations

import ctypes

import numpy as np

from . import rawgl

# enums of the state read back (values from the GL registry's gl.xml)
GL_POLYGON_MODE, GL_POLYGON_SMOOTH = 0x0B40, 0x0B41
GL_CULL_FACE_MODE, GL_FRONT_FACE = 0x0B45, 0x0B46
GL_DEPTH_RANGE, GL_DEPTH_WRITEMASK, GL_DEPTH_FUNC = 0x0B70, 0x0B72, 0x0B74
GL_VIEWPORT, GL_COLOR_WRITEMASK = 0x0BA2, 0x0C23
GL_POLYGON_OFFSET_UNITS, GL_POLYGON_OFFSET_FACTOR = 0x2A00, 0x8038
GL_SAMPLE_BUFFERS, GL_SAMPLES = 0x80A8, 0x80A9
GL_PROVOKING_VERTEX = 0x8E4F
GL_SHADING_LANGUAGE_VERSION = 0x8B8C
GL_DRAW_FRAMEBUFFER_BINDING = 0x8CA6
GL_PRIMITIVE_RESTART = 0x8F9D
GL_CLIP_DISTANCE0 = 0x3000
GL_COLOR_ATTACHMENT0 = 0x8CE0
GL_ATTACHMENT_OBJECT_TYPE, GL_ATTACHMENT_OBJECT_NAME = 0x8CD0, 0x8CD1
GL_ATTACHMENT_COMPONENT_TYPE = 0x8211
GL_ATTACHMENT_SIZES = (("R", 0x8212), ("G", 0x8213), ("B", 0x8214), ("A", 0x8215), ("D", 0x8216), ("S", 0x8217))
GL_RENDERBUFFER_WIDTH, GL_RENDERBUFFER_HEIGHT, GL_RENDERBUFFER_INTERNAL_FORMAT = 0x8D42, 0x8D43, 0x8D44
GL_RENDERBUFFER_SAMPLES = 0x8CAB

NAMES = {
    0x0200: "GL_NEVER", 0x0201: "GL_LESS", 0x0202: "GL_EQUAL", 0x0203: "GL_LEQUAL", 0x0204: "GL_GREATER",
    0x0205: "GL_NOTEQUAL", 0x0206: "GL_GEQUAL", 0x0207: "GL_ALWAYS",
    0x0404: "GL_FRONT", 0x0405: "GL_BACK", 0x0408: "GL_FRONT_AND_BACK", 0x0900: "GL_CW", 0x0901: "GL_CCW",
    0x8E4D: "GL_FIRST_VERTEX_CONVENTION", 0x8E4E: "GL_LAST_VERTEX_CONVENTION",
    0x1B00: "GL_POINT", 0x1B01: "GL_LINE", 0x1B02: "GL_FILL",
    rawgl.GL_LOWER_LEFT: "GL_LOWER_LEFT", rawgl.GL_UPPER_LEFT: "GL_UPPER_LEFT",
    rawgl.GL_NEGATIVE_ONE_TO_ONE: "GL_NEGATIVE_ONE_TO_ONE", rawgl.GL_ZERO_TO_ONE: "GL_ZERO_TO_ONE",
    0x8058: "GL_RGBA8", 0x8814: "GL_RGBA32F", rawgl.GL_DEPTH_COMPONENT16: "GL_DEPTH_COMPONENT16",
    rawgl.GL_DEPTH_COMPONENT24: "GL_DEPTH_COMPONENT24", rawgl.GL_DEPTH_COMPONENT32F: "GL_DEPTH_COMPONENT32F",
    rawgl.GL_DEPTH24_STENCIL8: "GL_DEPTH24_STENCIL8", rawgl.GL_DEPTH32F_STENCIL8: "GL_DEPTH32F_STENCIL8",
    rawgl.GL_STENCIL_INDEX8: "GL_STENCIL_INDEX8",
    0x8C17: "GL_UNSIGNED_NORMALIZED", 0x1406: "GL_FLOAT", 0x1404: "GL_INT", 0x1405: "GL_UNSIGNED_INT",
    rawgl.GL_RENDERBUFFER: "GL_RENDERBUFFER", 0x1702: "GL_TEXTURE", 0: "GL_NONE",
    0x2600: "GL_NEAREST", 0x2601: "GL_LINEAR", 0x2700: "GL_NEAREST_MIPMAP_NEAREST",
    0x2701: "GL_LINEAR_MIPMAP_NEAREST", 0x2702: "GL_NEAREST_MIPMAP_LINEAR", 0x2703: "GL_LINEAR_MIPMAP_LINEAR",
    0x2901: "GL_REPEAT", 0x812F: "GL_CLAMP_TO_EDGE", 0x812D: "GL_CLAMP_TO_BORDER", 0x8370: "GL_MIRRORED_REPEAT",
    0x0DE1: "GL_TEXTURE_2D", 0x806F: "GL_TEXTURE_3D", 0x8513: "GL_TEXTURE_CUBE_MAP",
    0x822E: "GL_R32F", 0x8230: "GL_RG32F", 0x8815: "GL_RGB32F", 0x8051: "GL_RGB8",
}

# Sampler uniform types (GLSL sampler2D …) -> (texture target, its binding query, the level query's target)
SAMPLERS = {0x8B5E: ("sampler2D", 0x0DE1, 0x8069, 0x0DE1), 0x8B5F: ("sampler3D", 0x806F, 0x806A, 0x806F),
            0x8B60: ("samplerCube", 0x8513, 0x8514, 0x8515)}       # a cube's levels: its +x face
GL_ACTIVE_UNIFORMS, GL_ACTIVE_TEXTURE, GL_TEXTURE0, GL_SAMPLER_BINDING = 0x8B86, 0x84E0, 0x84C0, 0x8919
SAMPLER_PARAMS = (("min", 0x2801), ("mag", 0x2800), ("wrap s", 0x2802), ("wrap t", 0x2803), ("wrap r", 0x8072))
SAMPLER_FLOATS = (("max anisotropy", 0x84FE), ("min lod", 0x813A), ("max lod", 0x813B), ("lod bias", 0x8501))
GL_TEXTURE_BASE_LEVEL, GL_TEXTURE_MAX_LEVEL, GL_TEXTURE_3D = 0x813C, 0x813D, 0x806F
LEVEL_PARAMS = (("width", 0x1000), ("height", 0x1001), ("depth", 0x8071), ("format", 0x1003))

# capabilities whose glIsEnabled is reported at every draw: the ones that change which samples
# are covered, what depth is stored or what colour is written
CAPS = (("GL_DEPTH_TEST", rawgl.GL_DEPTH_TEST), ("GL_CULL_FACE", rawgl.GL_CULL_FACE),
        ("GL_DEPTH_CLAMP", rawgl.GL_DEPTH_CLAMP), ("GL_STENCIL_TEST", rawgl.GL_STENCIL_TEST),
        ("GL_BLEND", rawgl.GL_BLEND), ("GL_SCISSOR_TEST", rawgl.GL_SCISSOR_TEST),
        ("GL_POLYGON_OFFSET_FILL", rawgl.GL_POLYGON_OFFSET_FILL), ("GL_POLYGON_SMOOTH", GL_POLYGON_SMOOTH),
        ("GL_MULTISAMPLE", rawgl.GL_MULTISAMPLE), ("GL_SAMPLE_ALPHA_TO_COVERAGE", rawgl.GL_SAMPLE_ALPHA_TO_COVERAGE),
        ("GL_SAMPLE_COVERAGE", rawgl.GL_SAMPLE_COVERAGE), ("GL_DITHER", rawgl.GL_DITHER),
        ("GL_FRAMEBUFFER_SRGB", rawgl.GL_FRAMEBUFFER_SRGB), ("GL_COLOR_LOGIC_OP", rawgl.GL_COLOR_LOGIC_OP),
        ("GL_RASTERIZER_DISCARD", rawgl.GL_RASTERIZER_DISCARD), ("GL_PRIMITIVE_RESTART", GL_PRIMITIVE_RESTART),
        ("GL_CLIP_DISTANCE0", GL_CLIP_DISTANCE0), ("GL_TEXTURE_CUBE_MAP_SEAMLESS", rawgl.GL_TEXTURE_CUBE_MAP_SEAMLESS))


def name(value: int) -> str:
    return NAMES.get(int(value), f"{int(value):#06x}")


def _booleans(pname: int, count: int) -> list:
    values = (ctypes.c_ubyte * 4)()
    rawgl.proc("glGetBooleanv")(pname, values)
    return [bool(v) for v in values[:count]]


def _doubles(pname: int, count: int) -> list:
    values = (ctypes.c_double * 4)()
    rawgl.proc("glGetDoublev")(pname, values)
    return [float(v) for v in values[:count]]


def gl_string(pname: int) -> str:
    value = rawgl.proc("glGetString")(pname)
    return value.decode(errors="replace") if value else ""


def draw_state(clip_control: bool, program: int | None = None) -> list:
    """The GL state that decides coverage, depth and colour, as the driver reports it now (with the
    textures `program`'s samplers read, when it is given)."""
    is_enabled = rawgl.proc("glIsEnabled")
    lines = ["enabled: " + (", ".join(n for n, cap in CAPS if is_enabled(cap)) or "none"),
             "disabled: " + ", ".join(n for n, cap in CAPS if not is_enabled(cap))]
    near, far = _doubles(GL_DEPTH_RANGE, 2)
    lines += [f"glDepthFunc: {name(rawgl.get_integer(GL_DEPTH_FUNC))}",
              f"glDepthMask: {_booleans(GL_DEPTH_WRITEMASK, 1)[0]}",
              f"glDepthRange: {near!r} {far!r}"]
    if clip_control:
        lines.append(f"glClipControl: {name(rawgl.get_integer(rawgl.GL_CLIP_ORIGIN))} "
                     f"{name(rawgl.get_integer(rawgl.GL_CLIP_DEPTH_MODE))}")
    else:
        lines.append("glClipControl: not used (GL's default GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE; "
                     "the vertex shader remaps z' = 2z - w)")
    lines += [f"glCullFace: {name(rawgl.get_integer(GL_CULL_FACE_MODE))}",
              f"glFrontFace: {name(rawgl.get_integer(GL_FRONT_FACE))}",
              f"glProvokingVertex: {name(rawgl.get_integer(GL_PROVOKING_VERTEX))}",
              f"glPolygonMode: {name(rawgl.get_integer(GL_POLYGON_MODE))}",
              f"glPolygonOffset: factor {rawgl.get_float(GL_POLYGON_OFFSET_FACTOR)!r} "
              f"units {rawgl.get_float(GL_POLYGON_OFFSET_UNITS)!r}",
              f"glViewport: {' '.join(str(v) for v in rawgl.get_integer(GL_VIEWPORT, 4))}",
              f"glColorMask: {' '.join(str(v) for v in _booleans(GL_COLOR_WRITEMASK, 4))}",
              f"draw framebuffer {rawgl.get_integer(GL_DRAW_FRAMEBUFFER_BINDING)}, GL_SAMPLE_BUFFERS "
              f"{rawgl.get_integer(GL_SAMPLE_BUFFERS)}, GL_SAMPLES {rawgl.get_integer(GL_SAMPLES)}"]
    return lines + (textures(program) if program is not None else [])


def textures(program: int) -> list:
    """Each sampler uniform of `program`, the unit it reads and what the driver has bound there: the
    texture (target, internal format, every level's size, base and max level) and the sampling
    state (from the bound sampler object, else the texture's own): filters, wraps, anisotropy, LoD."""
    count, value = ctypes.c_int(0), ctypes.c_int(0)
    rawgl.proc("glGetProgramiv")(program, GL_ACTIVE_UNIFORMS, ctypes.byref(count))
    active = rawgl.get_integer(GL_ACTIVE_TEXTURE)
    lines = []
    for index in range(count.value):
        length, size, kind, text = ctypes.c_int(0), ctypes.c_int(0), ctypes.c_uint(0), ctypes.create_string_buffer(128)
        rawgl.proc("glGetActiveUniform")(program, index, 128, ctypes.byref(length), ctypes.byref(size),
                                         ctypes.byref(kind), text)
        if kind.value not in SAMPLERS:
            continue
        rawgl.proc("glGetUniformiv")(program, rawgl.proc("glGetUniformLocation")(program, text.value), ctypes.byref(value))
        unit = value.value
        rawgl.proc("glActiveTexture")(GL_TEXTURE0 + unit)
        lines += [f"{text.value.decode()} ({SAMPLERS[kind.value][0]}) reads texture unit {unit}:",
                  *_bound_texture(*SAMPLERS[kind.value][1:])]
    rawgl.proc("glActiveTexture")(active)
    return lines or ["textures: none (the program reads no sampler)"]


def _param(sampler: int, target: int, pname: int, floating: bool = False):
    """One sampling parameter: the bound sampler object's when there is one, else the texture's."""
    out = ctypes.c_float(0) if floating else ctypes.c_int(0)
    query = ("glGetSamplerParameter" if sampler else "glGetTexParameter") + ("fv" if floating else "iv")
    rawgl.proc(query)(sampler or target, pname, ctypes.byref(out))
    return out.value


def _levels(target: int, level_target: int, base: int, top: int) -> list:
    """'0: 16x16 GL_RGBA8', … for each allocated level from `base` to `top`."""
    value, levels = ctypes.c_int(0), []
    for level in range(base, min(top, 15) + 1):
        sizes = []
        for _, pname in LEVEL_PARAMS:
            rawgl.proc("glGetTexLevelParameteriv")(level_target, level, pname, ctypes.byref(value))
            sizes.append(value.value)
        if not sizes[0]:
            break
        dims = sizes[:3] if target == GL_TEXTURE_3D else sizes[:2]
        levels.append(f"{level}: {'x'.join(map(str, dims))} {name(sizes[3])}")
    return levels


def _bound_texture(target: int, binding: int, level_target: int) -> list:
    """The active unit's texture of `target` and its sampling state, as the driver reports them."""
    texture, sampler = rawgl.get_integer(binding), rawgl.get_integer(GL_SAMPLER_BINDING)
    if not texture:
        return [f"  {name(target)}: no texture bound"]
    base, top = (_param(0, target, p) for p in (GL_TEXTURE_BASE_LEVEL, GL_TEXTURE_MAX_LEVEL))
    state = [f"{label} {name(_param(sampler, target, p))}" for label, p in SAMPLER_PARAMS]
    state += [f"{label} {_param(sampler, target, p, floating=True)!r}" for label, p in SAMPLER_FLOATS]
    source = f"sampler object {sampler}" if sampler else "the texture's own sampling state (no sampler object)"
    return [f"  {name(target)} texture {texture}, base level {base}, max level {top}",
            f"  levels: {'; '.join(_levels(target, level_target, base, top)) or 'none'}",
            f"  {source}: {', '.join(state)}"]


def framebuffer() -> str:
    """The bound draw framebuffer's attachments: object, internal format, size, bits per channel."""
    query = rawgl.proc("glGetFramebufferAttachmentParameteriv")
    value = ctypes.c_int(0)

    def attachment(point, pname):
        query(rawgl.GL_FRAMEBUFFER, point, pname, ctypes.byref(value))
        return value.value

    lines = [f"framebuffer object {rawgl.get_integer(GL_DRAW_FRAMEBUFFER_BINDING)}"]
    for label, point in (("GL_COLOR_ATTACHMENT0", GL_COLOR_ATTACHMENT0), ("GL_DEPTH_ATTACHMENT", rawgl.GL_DEPTH_ATTACHMENT),
                         ("GL_STENCIL_ATTACHMENT", rawgl.GL_STENCIL_ATTACHMENT)):
        kind = attachment(point, GL_ATTACHMENT_OBJECT_TYPE)
        if kind == 0:
            lines.append(f"{label}: none")
            continue
        obj = attachment(point, GL_ATTACHMENT_OBJECT_NAME)
        bits = " ".join(f"{c}{attachment(point, p)}" for c, p in GL_ATTACHMENT_SIZES if attachment(point, p))
        text = f"{label}: {name(kind)} {obj}, bits {bits or '?'}, {name(attachment(point, GL_ATTACHMENT_COMPONENT_TYPE))}"
        if kind == rawgl.GL_RENDERBUFFER:
            rawgl.proc("glBindRenderbuffer")(rawgl.GL_RENDERBUFFER, obj)
            rb = {}
            for key, pname in (("format", GL_RENDERBUFFER_INTERNAL_FORMAT), ("width", GL_RENDERBUFFER_WIDTH),
                               ("height", GL_RENDERBUFFER_HEIGHT), ("samples", GL_RENDERBUFFER_SAMPLES)):
                rawgl.proc("glGetRenderbufferParameteriv")(rawgl.GL_RENDERBUFFER, pname, ctypes.byref(value))
                rb[key] = value.value
            rawgl.proc("glBindRenderbuffer")(rawgl.GL_RENDERBUFFER, 0)
            text += f", {name(rb['format'])} {rb['width']}x{rb['height']}, {rb['samples']} samples"
        lines.append(text)
    return "\n".join(lines)


def uniform_text(value) -> str:
    """A uniform as the float32 values written, in the order GLSL receives them."""
    if isinstance(value, bytes):
        array = np.frombuffer(value, dtype=np.float32)
    else:
        array = np.asarray(value, dtype=np.float32).ravel()
    return " ".join(repr(float(v)) for v in array)


class Dump:
    """The debug sections of one scene, filled as the backend draws it."""

    def __init__(self, driver: list):
        self.sections: dict = {"driver": "\n".join(driver)}
        self._programs: dict = {}       # (vertex, fragment) -> program number in this dump
        self._draws = 0

    def framebuffer(self, text: str):
        self.sections["framebuffer"] = text

    def draw(self, pass_index: int, sources: tuple, call: str, state: list, uniforms: dict):
        number = self._programs.get(sources)
        if number is None:
            number = self._programs[sources] = len(self._programs)
            self.sections[f"program {number}: vertex shader"] = sources[0]
            self.sections[f"program {number}: fragment shader"] = sources[1]
        lines = [f"pass {pass_index}, program {number}: {call}", *state, "uniforms (float32 as written):"]
        lines += [f"  {k} = {v}" for k, v in uniforms.items()]
        self.sections[f"draw {self._draws}: GL state"] = "\n".join(lines)
        self._draws += 1
