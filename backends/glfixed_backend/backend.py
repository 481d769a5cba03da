"""GlfixedBackend: a Scene drawn through OpenGL's fixed-function API only (docs/backends.md, "glfixed").

Mesa implements the OpenGL 1.x pipeline itself (its fixed-function vertex and fragment programs,
written and tested by others, exercised by piglit): the matrix stack, glLight/glMaterial,
glShadeModel, glFog, glTexEnv, glTexGen, glAlphaFunc. This backend hands the scene to that
pipeline and reads back what it drew, a second opinion beside the suite's own GLSL.

One compatibility-profile EGL context per instance (egl.py; the runner gives each backend its
own worker process, and Mesa reads GALLIUM_DRIVER once per process). Per scene: a framebuffer
object of the target's formats, every pass cleared and drawn, colour/depth/stencil read back
with row 0 at the top, every GL object deleted.
"""
from __future__ import annotations

import time

import numpy as np

from backends.base import BackendUnavailable, Frame, Unsupported
from conformance.contract.precision import Precision

from . import draw as drawing
from . import egl, fragment, lighting, lod, support, textures

CAPABILITIES = frozenset({
    "mesh.triangles", "mesh.strip", "mesh.fan",
    "transform.affine", "transform.view", "scenegraph.hierarchy",
    "projection.orthographic", "projection.perspective", "clip.frustum",
    "raster.coverage", "raster.interpolation", "depth.test", "depth.precision",
    "light.phong", "shade.flat", "shade.gouraud",
    "robust.degenerate", "robust.extreme", "aa.supersample",
    "fog.linear", "fog.exp", "alpha.test", "blend.alpha", "blend.premultiplied", "blend.sorted",
    "stencil.ops", "shadow.planar",
    "texture.nearest", "texture.bilinear", "texture.wrap", "texture.mipmap", "texture.anisotropic",
    "texture.volume", "texture.combine", "envmap.sphere", "envmap.cube", "lod.select",
})
# What fixed function cannot express: not declared, and why (the runner shows the reason;
# support.py says the same of a single scene that needs it).
UNSUPPORTED = {
    "shade.phong": support.PER_PIXEL,
    "bump.map": "bump mapping perturbs the normal per pixel; fixed function lights per vertex",
    "envmap.bump": "EMBM offsets sphere-map coordinates per pixel by a texel: a dependent read GL's "
                   "texture environment cannot make",
    "shader.seed_program": "the lecture's program is a shader program; fixed function has none",
    "texture.ripmap": "ripmaps are no GL texture type (the per-axis level choice needs a shader)",
    "texture.sat": "summed-area tables are no GL filter (the four-corner read needs a shader)",
    "texture.procedural": "a procedural texture is evaluated per pixel; fixed function samples stored texels",
    **{f: "no accumulation buffer: an EGL surfaceless context has no accumulation bits and a framebuffer "
          "object no accumulation attachment" for f in ("accum.buffer", "accum.motion_blur", "accum.depth_of_field")},
    **{f"compose.{name}": "its scenes light textured draws with specular k_s > 0, " + support.BLINN
       for name in ("textured_fog", "lit_texture", "alpha_cutout", "textured_blend")},
    "compose.multipass_textured": "its passes accumulate (no accumulation buffer here) and light with "
                                  "specular k_s > 0 (Blinn–Phong in fixed function)",
    "compose.shading_tricks": "its draws are bump-mapped or bump-environment-mapped: per-pixel normals "
                              "and dependent reads, which GL's texture environment cannot make",
    "compose.pipeline": "its passes draw bump mapping and the accumulation buffer, neither of which "
                        "fixed function has",
    "compose.shadow_on_texture": "every family it draws is declared, but the composed scenes have not been "
                                 "compared on glfixed yet: declare it once a run of it is read",
}

ATTACHMENTS = {   # (depth format, stencil bits) -> [(internal format, attachment point)]
    ("none", 0): [],
    ("d16", 0): [(0x81A5, 0x8D00)], ("d24", 0): [(0x81A6, 0x8D00)], ("d32f", 0): [(0x8CAC, 0x8D00)],
    ("d24", 8): [(0x88F0, 0x821A)], ("d32f", 8): [(0x8CAD, 0x821A)],
    ("d16", 8): [(0x81A5, 0x8D00), (0x8D48, 0x8D20)], ("none", 8): [(0x8D48, 0x8D20)],
}
_CONTEXTS = 0          # contexts made in this process: Mesa read GALLIUM_DRIVER at the first


class GlfixedBackend:
    name = "glfixed"
    CAPABILITIES = CAPABILITIES
    UNSUPPORTED = UNSUPPORTED
    DRIVERS = ("llvmpipe", "softpipe", "auto")
    # planted-bug hooks (planted.py): each changes one fixed-function call
    DIRECTIONAL_W = 0.0
    FOG_MODES = fragment.FOG_MODE
    TEX_ENV = textures.TEX_ENV
    PROVOKING = 0x8E4E                      # GL_LAST_VERTEX_CONVENTION, GL's default and the spec's
    PLANTED = ""

    def __init__(self, driver: str = "auto"):
        if driver not in self.DRIVERS:
            raise BackendUnavailable(f"glfixed: unknown driver {driver!r} (known: {', '.join(self.DRIVERS)})")
        egl.choose_driver(driver)
        global _CONTEXTS
        try:
            self._ctx = egl.CompatContext()
        except egl.ContextError as exc:
            raise BackendUnavailable(f"glfixed: no compatibility context for {driver!r} ({exc}); "
                                     f"{egl.INSTALL_HINT}") from None
        _CONTEXTS += 1
        from OpenGL import GL
        self._gl = GL
        self.renderer = GL.glGetString(GL.GL_RENDERER).decode()
        self.version = GL.glGetString(GL.GL_VERSION).decode()
        self.vendor = GL.glGetString(GL.GL_VENDOR).decode()
        if driver != "auto" and driver not in self.renderer.lower():
            self.close()
            why = ("Mesa reads GALLIUM_DRIVER once per process: create each driver's backend in its own process"
                   if _CONTEXTS > 1 else f"is Mesa's {driver} built? {egl.INSTALL_HINT}")
            raise BackendUnavailable(f"glfixed: asked for {driver!r} but EGL gave {self.renderer!r} ({why})")
        if "Compatibility" not in self.version and not self.version.startswith(("1.", "2.", "3.0")):
            self.close()
            raise BackendUnavailable(f"glfixed: {self.version!r} is not a compatibility profile")
        self.driver = driver if driver != "auto" else self.renderer.split()[0].lower()
        self.subpixel_bits = int(GL.glGetIntegerv(GL.GL_SUBPIXEL_BITS))
        self.clip_control = bool(GL.glClipControl)
        self.max_anisotropy = float(GL.glGetFloatv(0x84FF))
        self.formats = {key: self._probe(key) for key in ATTACHMENTS}
        self.depth_bits = self._depth_bits()

    # ------------------------------------------------------------ identity

    def describe(self) -> dict:
        return {"driver": self.driver, "renderer": self.renderer, "version": self.version, "vendor": self.vendor,
                "api": "OpenGL compatibility profile, fixed function only (PyOpenGL)",
                "clip_control": "glClipControl" if self.clip_control else "projection · (z' = 2z - w)",
                "max_anisotropy": self.max_anisotropy, "depth_bits": self.depth_bits}

    def capabilities(self) -> frozenset:
        return CAPABILITIES

    def precision(self) -> Precision:
        return Precision(
            subpixel_bits=self.subpixel_bits,   # what the driver reports (GL_SUBPIXEL_BITS)
            vertex_mantissa_bits=24,            # Mesa's matrix stack and vertex programs are float32
            color_bits=8, shading_ulps=1.0,     # float32 lighting and fog before RGBA8 rounding
            depth_ulps=2.0 if self.clip_control else 3.0,
            derivative="quad",
            depth_formats=tuple(f for f in ("d16", "d24", "d32f") if self.formats.get((f, 0))),
            lod_bits=8, uv_subtexel_bits=8, filter_weight_bits=8)   # Mesa's samplers, as for moderngl

    def close(self) -> None:
        ctx = getattr(self, "_ctx", None)
        if ctx is not None:
            ctx.release()
            self._ctx = None

    # ------------------------------------------------------------ framebuffers

    def _framebuffer(self, width, height, color_format, depth_format, stencil_bits):
        """(fbo, [renderbuffers]) complete for the formats, else Unsupported."""
        GL = self._gl
        fbo = int(GL.glGenFramebuffers(1))
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
        rbs = []
        color = GL.GL_RGBA8 if color_format == "rgba8" else GL.GL_RGBA32F
        for internal, point in [(color, GL.GL_COLOR_ATTACHMENT0)] + ATTACHMENTS[(depth_format, stencil_bits)]:
            rb = int(GL.glGenRenderbuffers(1))
            rbs.append(rb)
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, internal, width, height)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, point, GL.GL_RENDERBUFFER, rb)
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            self._delete(fbo, rbs, [])
            raise Unsupported(f"{self.driver}: framebuffer {color_format}/{depth_format}/stencil {stencil_bits} "
                              f"is incomplete (status {int(status):#x})")
        return fbo, rbs

    def _delete(self, fbo, rbs, texture_names) -> None:
        GL = self._gl
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        if texture_names:
            GL.glDeleteTextures(texture_names)
        if rbs:
            GL.glDeleteRenderbuffers(len(rbs), rbs)
        GL.glDeleteFramebuffers(1, [fbo])

    def _probe(self, key) -> bool:
        try:
            fbo, rbs = self._framebuffer(4, 4, "rgba8", *key)
        except (Unsupported, self._gl_error()):
            return False
        self._delete(fbo, rbs, [])
        return True

    def _gl_error(self):
        from OpenGL.error import GLError
        return GLError

    def _depth_bits(self) -> dict:
        GL, bits = self._gl, {}
        for fmt, internal in (("d16", 0x81A5), ("d24", 0x81A6), ("d32f", 0x8CAC)):
            rb = int(GL.glGenRenderbuffers(1))
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, internal, 4, 4)
            bits[fmt] = int(GL.glGetRenderbufferParameteriv(GL.GL_RENDERBUFFER, GL.GL_RENDERBUFFER_DEPTH_SIZE))
            GL.glDeleteRenderbuffers(1, [rb])
        return bits

    # ------------------------------------------------------------ render

    def render(self, scene) -> Frame:
        if self._ctx is None:
            raise RuntimeError("glfixed backend is closed")
        t0 = time.perf_counter()
        scene, lod_levels = lod.select(scene)
        support.check_scene(scene, self.formats)
        t = scene.target
        k = t.supersample
        width, height = t.width * k, t.height * k
        has_depth, has_stencil = t.depth_format != "none", t.stencil_bits == 8
        fbo, rbs = self._framebuffer(width, height, t.color_format, t.depth_format, t.stencil_bits)
        names: list = []
        debug = {"driver": "\n".join(self._driver_lines())}
        try:
            self._reset_state(width, height)
            for i, p in enumerate(scene.passes):
                self._clear(t, p.clear, has_depth, has_stencil)
                lighting.load_projection(p.projection, remap_z=not self.clip_control)
                lighting.load_view(p.view)
                lighting.place_lights(p.lights, directional_w=self.DIRECTIONAL_W)
                for j, d in enumerate(p.draws):
                    debug[f"pass {i} draw {j}"] = self._draw(scene, p, d, has_depth, has_stencil, names)
            color, depth, stencil = self._read(t, width, height, has_depth, has_stencil)
        finally:
            self._delete(fbo, rbs, names)
        if k > 1:
            color, depth, stencil = _resolve(color, depth, stencil, t)
        info = {"render_ms": (time.perf_counter() - t0) * 1e3, "driver": self.driver,
                **({"lod_levels": lod_levels} if lod_levels else {})}
        return Frame(color=color, depth=depth, stencil=stencil, info=info, debug=debug)

    def _driver_lines(self) -> list:
        lines = [f"GL_VENDOR: {self.vendor}", f"GL_RENDERER: {self.renderer}", f"GL_VERSION: {self.version}",
                 f"GL_SUBPIXEL_BITS: {self.subpixel_bits}", "fixed function only: no program is bound",
                 "depth: " + ("glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)" if self.clip_control
                              else "projection · (z' = 2z - w)"),
                 "y: clip y negated on GL_PROJECTION, glFrontFace(GL_CW); eye space = view space · diag(1, 1, -1)"]
        if self.PLANTED:
            lines.append(f"PLANTED BUG: {self.PLANTED} (backends/glfixed_backend/planted.py)")
        return lines

    def _reset_state(self, width, height) -> None:
        """Everything a previous scene may have left, and the choices made once (lighting.py)."""
        GL = self._gl
        GL.glUseProgram(0)
        for cap in (GL.GL_DITHER, GL.GL_MULTISAMPLE, GL.GL_SCISSOR_TEST, GL.GL_POLYGON_OFFSET_FILL,
                    GL.GL_POLYGON_SMOOTH, GL.GL_SAMPLE_ALPHA_TO_COVERAGE, GL.GL_COLOR_LOGIC_OP,
                    GL.GL_FRAMEBUFFER_SRGB, GL.GL_DEPTH_CLAMP, GL.GL_NORMALIZE, GL.GL_RESCALE_NORMAL,
                    GL.GL_COLOR_SUM, GL.GL_TEXTURE_CUBE_MAP_SEAMLESS):
            GL.glDisable(cap)
        GL.glViewport(0, 0, width, height)
        GL.glDepthRange(0.0, 1.0)
        if self.clip_control:
            GL.glClipControl(GL.GL_LOWER_LEFT, GL.GL_ZERO_TO_ONE)
        GL.glFrontFace(GL.GL_CW)             # y is mirrored on GL_PROJECTION: CCW in NDC is CW here
        GL.glProvokingVertex(self.PROVOKING)
        GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
        GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
        GL.glClampColor(GL.GL_CLAMP_FRAGMENT_COLOR, GL.GL_FIXED_ONLY)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        lighting.light_model()
        for unit in range(4):
            textures.reset_unit(unit)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        GL.glClientActiveTexture(GL.GL_TEXTURE0)

    def _clear(self, target, names, has_depth, has_stencil) -> None:
        GL, bits = self._gl, 0
        if "color" in names:
            GL.glColorMask(GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE, GL.GL_TRUE)
            GL.glClearColor(*(float(c) for c in target.clear_color))
            bits |= GL.GL_COLOR_BUFFER_BIT
        if "depth" in names and has_depth:
            GL.glDepthMask(GL.GL_TRUE)
            GL.glClearDepth(float(target.clear_depth))
            bits |= GL.GL_DEPTH_BUFFER_BIT
        if "stencil" in names and has_stencil:
            GL.glStencilMask(0xFF)
            GL.glClearStencil(int(target.clear_stencil))
            bits |= GL.GL_STENCIL_BUFFER_BIT
        if bits:
            GL.glClear(bits)

    def _draw(self, scene, p, d, has_depth, has_stencil, names) -> str:
        """One draw; returns what GL was given (Frame.debug)."""
        GL = self._gl
        if d.mesh.vertex_count < 3:
            return "nothing to draw (fewer than 3 vertices)"
        keep: list = []
        lighting.push_draw_matrices(scene, d)
        try:
            lighting.light_draw(d, p.lights)
            if d.shading != "unlit":
                GL.glEnable(GL.GL_NORMALIZE)
            drawing.vertex_arrays(d, keep)
            units = (drawing.bind_envmap(scene, d.envmap, names) if d.envmap is not None
                     else drawing.bind_stages(scene, d, keep, names, self.TEX_ENV))
            fragment.apply(d.state, has_depth, has_stencil, self.FOG_MODES)
            call = drawing.submit(d.mesh, keep)
            state = _state_lines(GL)             # as the driver drew with it, before the unit reset
        finally:
            for unit in range(max(1, len(d.stages))):
                textures.reset_unit(unit)
            GL.glActiveTexture(GL.GL_TEXTURE0)
            GL.glClientActiveTexture(GL.GL_TEXTURE0)
            GL.glDisable(GL.GL_NORMALIZE)
            lighting.pop_draw_matrices()
        return "\n".join([call, *state, *units])

    def _read(self, target, width, height, has_depth, has_stencil):
        """Colour, depth and stencil as stored; memory row 0 is image row 0 (y mirrored in the projection)."""
        GL = self._gl
        if target.color_format == "rgba8":
            raw = np.zeros((height, width, 4), np.uint8)
            GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, raw)
            color = raw.astype(np.float32) / np.float32(255.0)
        else:
            color = np.zeros((height, width, 4), np.float32)
            GL.glReadPixels(0, 0, width, height, GL.GL_RGBA, GL.GL_FLOAT, color)
            if target.supersample == 1:
                color = np.clip(color, 0.0, 1.0)
        depth = stencil = None
        if has_depth:
            depth = _read_depth(GL, target.depth_format, width, height)
        if has_stencil:
            stencil = np.zeros((height, width), np.uint8)
            GL.glReadPixels(0, 0, width, height, GL.GL_STENCIL_INDEX, GL.GL_UNSIGNED_BYTE, stencil)
        return color, depth, stencil


def _read_depth(GL, fmt, width, height) -> np.ndarray:
    """The stored depth: d16 as its 16-bit value, d24 recovered exactly from GL_UNSIGNED_INT's
    32-bit scaling, d32f as float32."""
    if fmt == "d32f":
        d = np.zeros((height, width), np.float32)
        GL.glReadPixels(0, 0, width, height, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, d)
        return d.astype(np.float64)
    if fmt == "d16":
        u = np.zeros((height, width), np.uint16)
        GL.glReadPixels(0, 0, width, height, GL.GL_DEPTH_COMPONENT, GL.GL_UNSIGNED_SHORT, u)
        return u.astype(np.float64) / 65535.0
    u = np.zeros((height, width), np.uint32)
    GL.glReadPixels(0, 0, width, height, GL.GL_DEPTH_COMPONENT, GL.GL_UNSIGNED_INT, u)
    return np.rint(u.astype(np.float64) * ((2.0 ** 24 - 1) / (2.0 ** 32 - 1))) / (2.0 ** 24 - 1)


def _state_lines(GL) -> list:
    """Fixed-function state queried from the driver right after the draw call (the state it drew with)."""
    def on(cap):
        return "on" if GL.glIsEnabled(cap) else "off"
    lines = [f"GL_LIGHTING {on(GL.GL_LIGHTING)}, GL_SHADE_MODEL {int(GL.glGetIntegerv(GL.GL_SHADE_MODEL)):#x}, "
             f"GL_COLOR_MATERIAL {on(GL.GL_COLOR_MATERIAL)}, GL_NORMALIZE {on(GL.GL_NORMALIZE)}",
             f"lights on: {[i for i in range(8) if GL.glIsEnabled(GL.GL_LIGHT0 + i)]}",
             f"GL_FOG {on(GL.GL_FOG)} mode {int(GL.glGetIntegerv(GL.GL_FOG_MODE)):#x}, "
             f"GL_ALPHA_TEST {on(GL.GL_ALPHA_TEST)}, GL_BLEND {on(GL.GL_BLEND)}, "
             f"GL_STENCIL_TEST {on(GL.GL_STENCIL_TEST)}, GL_DEPTH_TEST {on(GL.GL_DEPTH_TEST)}, "
             f"GL_CULL_FACE {on(GL.GL_CULL_FACE)}"]
    return lines


def _resolve(color, depth, stencil, target):
    """The k×k ordered grid's box resolve (docs/spec.md): the mean of each pixel's stored samples,
    stored again in the target's format; depth and stencil report sample (k//2, k//2)."""
    k, h, w = target.supersample, target.height, target.width
    mean = color.astype(np.float64).reshape(h, k, w, k, 4).mean(axis=(1, 3))
    if target.color_format == "rgba8":
        color = (np.rint(mean * 255.0) / 255.0).astype(np.float32)
    else:
        color = np.clip(mean, 0.0, 1.0).astype(np.float32)
    c = k // 2
    if depth is not None:
        depth = np.ascontiguousarray(depth.reshape(h, k, w, k)[:, c, :, c])
    if stencil is not None:
        stencil = np.ascontiguousarray(stencil.reshape(h, k, w, k)[:, c, :, c])
    return color, depth, stencil
