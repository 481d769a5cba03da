"""ModernglBackend: real OpenGL drivers, headless through EGL (docs/backends.md, "moderngl").

One EGL context per backend instance (the runner gives each backend its own worker process).
`driver` picks a Mesa gallium driver through GALLIUM_DRIVER *before* the context exists;
'auto' leaves the environment alone, which picks the machine's GPU driver where there is one.

Per scene: a framebuffer of the target's formats is built, every pass is cleared and drawn with
generated GLSL (glsl.py), colour/depth/stencil are read back with row 0 at the top, and every
per-scene GL object is released. Programs are cached by source (a bounded LRU released on
close()), as engines cache shader permutations; nothing else outlives a scene.
"""
from __future__ import annotations

import functools
import os
import re
import time
from collections import OrderedDict

import numpy as np

from backends.base import BackendUnavailable, Frame, Unsupported
from conformance.contract.advanced import HEIGHTS, SURFACES
from conformance.contract.precision import Precision
from conformance.contract.scene import Scene

from . import fragment_state, gldump, glsl, lod, rawgl
from .accum import NEAREST, Accumulator
from .textures import TextureBinder, stage_key

INSTALL_HINT = "apt-get install libegl1 libgl1-mesa-dri"
SOFTWARE_DRIVERS = ("llvmpipe", "softpipe", "swrast")
MESA_EGL_VENDOR = "/usr/share/glvnd/egl_vendor.d/50_mesa.json"

CAPABILITIES = frozenset({
    "mesh.triangles", "mesh.strip", "mesh.fan",
    "transform.affine", "transform.view", "scenegraph.hierarchy",
    "projection.orthographic", "projection.perspective", "clip.frustum",
    "raster.coverage", "raster.interpolation",
    "depth.test", "depth.precision",
    "light.phong", "shade.flat", "shade.gouraud", "shade.phong",
    "aa.supersample", "robust.degenerate", "robust.extreme",
    "lod.select", "bump.map", "envmap.sphere", "envmap.cube", "envmap.bump", "shader.seed_program",
    "texture.nearest", "texture.bilinear", "texture.wrap", "texture.mipmap", "texture.anisotropic",
    "texture.ripmap", "texture.sat", "texture.volume", "texture.procedural", "texture.combine",
    "fog.linear", "fog.exp", "alpha.test", "blend.alpha", "blend.premultiplied", "blend.sorted",
    "stencil.ops", "shadow.planar", "accum.buffer", "accum.motion_blur", "accum.depth_of_field",
    "compose.textured_fog", "compose.lit_texture", "compose.alpha_cutout", "compose.textured_blend",
    "compose.shadow_on_texture", "compose.multipass_textured", "compose.shading_tricks", "compose.pipeline",
})

# moderngl's comparison strings (ctx.depth_func)
DEPTH_FUNC = {"never": "0", "less": "<", "equal": "==", "lequal": "<=", "greater": ">",
              "notequal": "!=", "gequal": ">=", "always": "1"}

# (depth format, stencil bits) -> [(internal format, attachment point), ...]
ATTACHMENTS = {
    ("d16", 0): [(rawgl.GL_DEPTH_COMPONENT16, rawgl.GL_DEPTH_ATTACHMENT)],
    ("d24", 0): [(rawgl.GL_DEPTH_COMPONENT24, rawgl.GL_DEPTH_ATTACHMENT)],
    ("d32f", 0): [(rawgl.GL_DEPTH_COMPONENT32F, rawgl.GL_DEPTH_ATTACHMENT)],
    ("none", 0): [],
    ("d24", 8): [(rawgl.GL_DEPTH24_STENCIL8, rawgl.GL_DEPTH_STENCIL_ATTACHMENT)],
    ("d32f", 8): [(rawgl.GL_DEPTH32F_STENCIL8, rawgl.GL_DEPTH_STENCIL_ATTACHMENT)],
    ("d16", 8): [(rawgl.GL_DEPTH_COMPONENT16, rawgl.GL_DEPTH_ATTACHMENT),
                 (rawgl.GL_STENCIL_INDEX8, rawgl.GL_STENCIL_ATTACHMENT)],
    ("none", 8): [(rawgl.GL_STENCIL_INDEX8, rawgl.GL_STENCIL_ATTACHMENT)],
}
GL_MODE_NAMES = {"triangles": "GL_TRIANGLES", "strip": "GL_TRIANGLE_STRIP", "fan": "GL_TRIANGLE_FAN"}
DEPTH_BITS = {"d16": 16, "d24": 24, "d32f": 32}
PROGRAM_CACHE_SIZE = 32
_CONTEXTS_MADE = 0   # EGL contexts created in this process (GALLIUM_DRIVER is read at the first)


def short_driver_name(renderer: str, vendor: str = "") -> str:
    """'llvmpipe (LLVM 15.0.6, 256 bits)' -> 'llvmpipe'; 'NVIDIA H100/PCIe/SSE2' -> 'nvidia'."""
    text = renderer.strip().lower()
    for name in ("llvmpipe", "softpipe", "swrast", "zink", "virgl", "d3d12"):
        if text.startswith(name):
            return name
    if "nvidia" in (renderer + vendor).lower():
        return "nvidia"
    word = re.split(r"[\s(/]", text, maxsplit=1)[0]
    return word or "unknown"


def mesa_version(version: str) -> str | None:
    match = re.search(r"Mesa (\d+(?:\.\d+)*(?:-\S+)?)", version)
    return match.group(1) if match else None


def _mat_bytes(m) -> bytes:
    """A row-vector matrix as GLSL wants it: column-major float32, so the GLSL matrix equals m."""
    return np.asarray(m, dtype=np.float64).astype(np.float32).T.tobytes()


class ModernglBackend:
    name = "moderngl"
    CAPABILITIES = CAPABILITIES             # declared without a context, for `conformance list`
    # The --driver names this backend knows (Mesa's software rasterizers, or auto: what EGL picks,
    # a GPU's driver where there is one); `conformance backends` probes each.
    DRIVERS = ("llvmpipe", "softpipe", "auto")
    PLANTED: tuple = ()                     # planted GLSL bugs (glsl.PLANTED); only planted.py sets them
    LOD_WRONG_WAY = False                   # planted: LoD thresholds compared the wrong way
    SWAP_CUBE_FACES = False                 # planted: cube faces +x and -x uploaded exchanged

    def __init__(self, driver: str = "auto", clip_control: str = "auto", y_flip: str = "shader"):
        """driver: 'auto' or one of Mesa's software drivers in DRIVERS.
        clip_control: 'auto' (glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE) where the driver has
            it) or 'remap' (always emulate 0 <= z <= w in the vertex shader).
        y_flip: 'shader' (negate clip y, glFrontFace(GL_CW), read rows as stored) or 'readback'
            (GL's own orientation, rows flipped after glReadPixels). Same image except for
            samples exactly on an edge, where the driver's tie-break rule acts in a mirrored frame.
        """
        if driver not in self.DRIVERS:
            raise BackendUnavailable(f"moderngl: unknown driver {driver!r} (known: {', '.join(self.DRIVERS)})")
        if clip_control not in ("auto", "remap"):
            raise BackendUnavailable(f"moderngl: clip_control must be 'auto' or 'remap', got {clip_control!r}")
        self._clip_control_option = clip_control
        if y_flip not in ("shader", "readback"):
            raise BackendUnavailable(f"moderngl: y_flip must be 'shader' or 'readback', got {y_flip!r}")
        self.y_flip = y_flip
        self._front_face = "cw" if y_flip == "shader" else "ccw"
        self.requested_driver = driver
        if driver != "auto":
            # Must happen before the first EGL display is opened in this process.
            os.environ["GALLIUM_DRIVER"] = driver
            if driver in SOFTWARE_DRIVERS:
                os.environ["LIBGL_ALWAYS_SOFTWARE"] = "1"
                if os.path.exists(MESA_EGL_VENDOR) and "__EGL_VENDOR_LIBRARY_FILENAMES" not in os.environ:
                    os.environ["__EGL_VENDOR_LIBRARY_FILENAMES"] = MESA_EGL_VENDOR  # not NVIDIA's EGL
        try:
            import moderngl
        except ImportError as exc:
            raise BackendUnavailable(f"moderngl: cannot import moderngl ({exc}); pip install moderngl") from None
        self._mgl = moderngl
        try:
            self.ctx = moderngl.create_standalone_context(backend="egl", require=330)
        except Exception as exc:  # glcontext raises plain Exception
            reason = str(exc).strip().splitlines()[-1] if str(exc).strip() else type(exc).__name__
            raise BackendUnavailable(
                f"moderngl: no EGL OpenGL 3.3 context for driver {driver!r} ({reason}); "
                f"needs EGL and the Mesa drivers: {INSTALL_HINT}") from None
        info = self.ctx.info
        self.renderer = str(info.get("GL_RENDERER", ""))
        self.version = str(info.get("GL_VERSION", ""))
        self.vendor = str(info.get("GL_VENDOR", ""))
        detected = short_driver_name(self.renderer, self.vendor)
        global _CONTEXTS_MADE
        _CONTEXTS_MADE += 1
        if driver != "auto" and driver.lower() not in self.renderer.lower():
            self.ctx.release()
            self.ctx = None
            why = ("Mesa reads GALLIUM_DRIVER once per process and an earlier context exists here: "
                   "create each driver's backend in its own process" if _CONTEXTS_MADE > 1
                   else f"is Mesa's {driver} built? {INSTALL_HINT}")
            raise BackendUnavailable(f"moderngl: asked for driver {driver!r} but EGL gave {self.renderer!r} ({why})")
        self.driver = driver if driver != "auto" else detected
        self._default_fbo = self.ctx.detect_framebuffer()   # framebuffer 0, bound between scenes
        self.subpixel_bits = int(info.get("GL_SUBPIXEL_BITS") or rawgl.get_integer(rawgl.GL_SUBPIXEL_BITS))
        self.max_samples = int(self.ctx.max_samples)
        try:
            self.max_anisotropy = float(self.ctx.max_anisotropy)
        except Exception:
            self.max_anisotropy = None
        self._programs: OrderedDict = OrderedDict()
        self._compiled = 0
        self._live: list = []          # per-scene moderngl objects, released at scene end
        self._live_rb: list = []       # per-scene raw renderbuffers
        self.clip_control = self._probe_clip_control()
        self.formats = self._probe_formats()
        rawgl.drain_errors()

    # ------------------------------------------------------------ identity

    def describe(self) -> dict:
        return {"driver": self.driver, "renderer": self.renderer, "version": self.version,
                "vendor": self.vendor, "mesa": mesa_version(self.version),
                "clip_control": "glClipControl" if self.clip_control else "remap z' = 2z - w",
                "y_flip": self.y_flip, "max_samples": self.max_samples,
                "max_anisotropy": self.max_anisotropy}

    def capabilities(self) -> frozenset:
        return CAPABILITIES

    def precision(self) -> Precision:
        return Precision(
            subpixel_bits=self.subpixel_bits,
            vertex_mantissa_bits=24,            # float32 vertex stage
            color_bits=8,
            # float32 GLSL (lighting, pow, perspective-correct interpolation) before RGBA8
            # rounding: a value within float32 error of k + 1/2 may round either way, one step.
            # Measured: llvmpipe and softpipe match a float64 Phong evaluation exactly after
            # rounding on thousands of pixels (docs/backends.md).
            shading_ulps=1.0,
            # one step for float32 interpolation of z, and one more on drivers without
            # glClipControl, whose 2z - w remap rounds once more.
            depth_ulps=2.0 if self.clip_control else 3.0,
            derivative="quad",
            depth_formats=tuple(f for f in ("d16", "d24", "d32f") if self.formats.get((f, 0))),
            # what GL itself promises a texture unit keeps is little (OpenGL 4.5 §8.14 lets LOD
            # be approximated; GL_SUBPIXEL_BITS has no texture counterpart); Mesa's samplers
            # (gallivm for llvmpipe, softpipe's sp_tex_sample) carry 8 fractional bits of
            # texel position and blend weight, and LOD in float: 8 declared for all three
            lod_bits=8, uv_subtexel_bits=8, filter_weight_bits=8,
        )

    def close(self) -> None:
        ctx = getattr(self, "ctx", None)
        if ctx is None:
            return
        self._release_scene()
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()
        ctx.release()
        self.ctx = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------ probes

    def _probe_clip_control(self) -> bool:
        self._clip_ext = ((self.ctx.version_code >= 450 or "GL_ARB_clip_control" in self.ctx.extensions)
                          and rawgl.has("glClipControl"))
        if not self._clip_ext or self._clip_control_option == "remap":
            return False
        rawgl.drain_errors()
        rawgl.glClipControl(rawgl.GL_LOWER_LEFT, rawgl.GL_ZERO_TO_ONE)
        ok = not rawgl.drain_errors() and rawgl.get_integer(rawgl.GL_CLIP_DEPTH_MODE) == rawgl.GL_ZERO_TO_ONE
        return ok

    def _probe_formats(self) -> dict:
        """Which (depth format, stencil bits) framebuffers this driver completes."""
        result = {}
        for key in ATTACHMENTS:
            try:
                self._make_framebuffer(4, 4, "rgba8", *key)
                result[key] = True
            except Unsupported:
                result[key] = False
            finally:
                self._release_scene()
        rawgl.drain_errors()
        return result

    def depth_bits(self) -> dict:
        """Depth bits the driver allocates for each depth format (GL_RENDERBUFFER_DEPTH_SIZE)."""
        bits = {}
        for fmt, internal in (("d16", rawgl.GL_DEPTH_COMPONENT16), ("d24", rawgl.GL_DEPTH_COMPONENT24),
                              ("d32f", rawgl.GL_DEPTH_COMPONENT32F)):
            rb = rawgl.gen_renderbuffer(internal, 4, 4)
            bits[fmt] = rawgl.renderbuffer_bits(rb)[0]
            rawgl.delete_renderbuffer(rb)
        rawgl.drain_errors()
        return bits

    # ------------------------------------------------------------ per-scene objects

    def _keep(self, obj):
        self._live.append(obj)
        return obj

    def _release_scene(self) -> None:
        if self.ctx is None:
            return
        self._default_fbo.use()
        while self._live:
            self._live.pop().release()
        while self._live_rb:
            rawgl.delete_renderbuffer(self._live_rb.pop())

    def _make_framebuffer(self, width, height, color_format, depth_format, stencil_bits, color_texture=False):
        dtype = "f1" if color_format == "rgba8" else "f4"
        if color_texture:       # the accumulation ops read the colour buffer (accum.py)
            color = self._keep(self.ctx.texture((width, height), 4, dtype=dtype))
            color.filter = (NEAREST, NEAREST)
        else:
            color = self._keep(self.ctx.renderbuffer((width, height), 4, dtype=dtype))
        fbo = self._keep(self.ctx.framebuffer(color_attachments=[color]))
        fbo.depth_mask = True       # moderngl thinks it is colour-only and would glDepthMask(False)
        fbo.use()
        rawgl.drain_errors()
        for internal, point in ATTACHMENTS[(depth_format, stencil_bits)]:
            rb = rawgl.gen_renderbuffer(internal, width, height)
            self._live_rb.append(rb)
            rawgl.glFramebufferRenderbuffer(rawgl.GL_FRAMEBUFFER, point, rawgl.GL_RENDERBUFFER, rb)
        status = rawgl.glCheckFramebufferStatus(rawgl.GL_FRAMEBUFFER)
        errors = rawgl.drain_errors()
        if status != rawgl.GL_FRAMEBUFFER_COMPLETE or errors:
            raise Unsupported(f"{self.driver}: framebuffer {color_format}/{depth_format}/stencil {stencil_bits} "
                              f"is not supported (status {status:#x}, errors {[hex(e) for e in errors]})")
        return fbo

    def _program(self, key: glsl.ProgramKey):
        vs, fs = glsl.sources(key)
        source = vs + "\0" + fs
        prog = self._programs.get(source)
        if prog is None:
            prog = self.ctx.program(vertex_shader=vs, fragment_shader=fs)
            self._compiled += 1
            self._programs[source] = prog
            while len(self._programs) > PROGRAM_CACHE_SIZE:
                self._programs.popitem(last=False)[1].release()
        else:
            self._programs.move_to_end(source)
        return prog

    # ------------------------------------------------------------ state

    def _reset_state(self) -> None:
        """Every piece of GL state a previous scene (or moderngl) may have left behind."""
        mgl, ctx = self._mgl, self.ctx
        ctx.enable_only(mgl.NOTHING)
        ctx.front_face = "ccw"
        ctx.cull_face = "back"
        ctx.depth_func = "<"
        ctx.provoking_vertex = mgl.LAST_VERTEX_CONVENTION
        ctx.wireframe = False
        ctx.polygon_offset = (0.0, 0.0)
        ctx.blend_func = mgl.DEFAULT_BLENDING
        ctx.blend_equation = mgl.FUNC_ADD
        for cap in (rawgl.GL_STENCIL_TEST, rawgl.GL_SCISSOR_TEST, rawgl.GL_DITHER,
                    rawgl.GL_SAMPLE_ALPHA_TO_COVERAGE, rawgl.GL_SAMPLE_COVERAGE, rawgl.GL_DEPTH_CLAMP,
                    rawgl.GL_FRAMEBUFFER_SRGB, rawgl.GL_COLOR_LOGIC_OP, rawgl.GL_MULTISAMPLE,
                    rawgl.GL_TEXTURE_CUBE_MAP_SEAMLESS):
            rawgl.glDisable(cap)
        rawgl.glColorMask(1, 1, 1, 1)
        rawgl.glDepthMask(1)
        rawgl.glStencilMask(0xFF)
        rawgl.glStencilFunc(rawgl.GL_ALWAYS, 0, 0xFF)
        rawgl.glStencilOp(rawgl.GL_KEEP, rawgl.GL_KEEP, rawgl.GL_KEEP)
        rawgl.glBlendColor(0.0, 0.0, 0.0, 0.0)
        rawgl.glDepthRange(0.0, 1.0)
        if self.clip_control:
            rawgl.glClipControl(rawgl.GL_LOWER_LEFT, rawgl.GL_ZERO_TO_ONE)
        elif self._clip_ext:
            rawgl.glClipControl(rawgl.GL_LOWER_LEFT, rawgl.GL_NEGATIVE_ONE_TO_ONE)  # GL's default
        rawgl.drain_errors()

    def _clear(self, target, names, has_depth, has_stencil) -> None:
        """Raw glClear: fbo.clear() always clears colour *and* depth and never stencil."""
        bits = 0
        if "color" in names:
            rawgl.glColorMask(1, 1, 1, 1)
            r, g, b, a = (float(c) for c in target.clear_color)
            rawgl.glClearColor(r, g, b, a)
            bits |= rawgl.GL_COLOR_BUFFER_BIT
        if "depth" in names and has_depth:
            rawgl.glDepthMask(1)
            rawgl.glClearDepth(float(target.clear_depth))
            bits |= rawgl.GL_DEPTH_BUFFER_BIT
        if "stencil" in names and has_stencil:
            rawgl.glStencilMask(0xFF)
            rawgl.glClearStencil(int(target.clear_stencil))
            bits |= rawgl.GL_STENCIL_BUFFER_BIT
        if bits:
            rawgl.glDisable(rawgl.GL_SCISSOR_TEST)
            rawgl.glClear(bits)

    # ------------------------------------------------------------ render

    def render(self, scene: Scene) -> Frame:
        if self.ctx is None:
            raise RuntimeError("moderngl backend is closed")
        t0 = time.perf_counter()
        scene, lod_levels = lod.resolve(scene, self.LOD_WRONG_WAY)
        target = scene.target
        key = (target.depth_format, target.stencil_bits)
        if not self.formats.get(key, False):
            raise Unsupported(f"{self.driver}: depth {target.depth_format} with {target.stencil_bits} "
                              f"stencil bits is not supported by this driver")
        k = target.supersample
        width, height = target.width * k, target.height * k
        has_depth = target.depth_format != "none"
        has_stencil = target.stencil_bits == 8
        compiled_before = self._compiled
        self._reset_state()
        self._dump = gldump.Dump(self._driver_lines())
        self._gl_errors: list = []     # errors pending when the dump queried state (its own are dropped)
        try:
            fbo = self._make_framebuffer(width, height, target.color_format, *key,
                                         color_texture=target.accum_buffer)
            accumulator = (Accumulator(self.ctx, self._keep, width, height) if target.accum_buffer else None)
            fbo.use()
            self._dump.framebuffer(self._queried(gldump.framebuffer))
            self._binder = TextureBinder(self.ctx, self._keep, self.PLANTED, self.SWAP_CUBE_FACES)
            for index, p in enumerate(scene.passes):
                self._clear(target, p.clear, has_depth, has_stencil)
                lights = self._lights_view(p)
                for draw in p.draws:
                    self._draw(scene, p, draw, target, lights, has_depth, has_stencil, index)
                if p.accum:
                    accumulator.run(p.accum, fbo, fbo.color_attachments[0])
            color, depth, stencil = self._read(fbo, target, width, height, has_depth, has_stencil)
            errors = self._gl_errors + rawgl.drain_errors()
            if errors:
                raise RuntimeError(f"moderngl/{self.driver}: GL error(s) {[hex(e) for e in errors]} while rendering")
        finally:
            self._release_scene()
        if k > 1:
            color, depth, stencil = self._resolve(color, depth, stencil, target)
        info = {"render_ms": (time.perf_counter() - t0) * 1e3,
                "programs_compiled": self._compiled - compiled_before,
                "driver": self.driver,
                "depth_path": "glClipControl" if self.clip_control else "remap",
                **({"lod_levels": lod_levels} if lod_levels else {})}
        return Frame(color=color, depth=depth, stencil=stencil, info=info, debug=self._dump.sections)

    def _driver_lines(self) -> list:
        """The driver's identity and the backend's own choices, the dump's first section."""
        lines = [f"GL_VENDOR: {self.vendor}", f"GL_RENDERER: {self.renderer}", f"GL_VERSION: {self.version}",
                 f"GL_SHADING_LANGUAGE_VERSION: {gldump.gl_string(gldump.GL_SHADING_LANGUAGE_VERSION)}",
                 f"GL_SUBPIXEL_BITS: {self.subpixel_bits}",
                 "depth: " + ("glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE)" if self.clip_control
                              else "z' = 2z - w in the vertex shader (no glClipControl)"),
                 "y: " + ("clip y negated in the vertex shader, glFrontFace(GL_CW), rows read as stored"
                          if self.y_flip == "shader" else "GL's orientation, rows flipped after glReadPixels")]
        if self.PLANTED:
            lines.append(f"PLANTED BUGS in the generated GLSL: {', '.join(self.PLANTED)} (backends/moderngl_backend/planted.py)")
        return lines

    def _queried(self, read, *args):
        """Run a state query for the dump without letting it touch the render's error check: errors
        already pending are kept for that check, the query's own (a driver refusing a query) dropped."""
        self._gl_errors += rawgl.drain_errors()
        try:
            return read(*args)
        finally:
            rawgl.drain_errors()

    @staticmethod
    def _lights_view(p):
        view = np.asarray(p.view, dtype=np.float64)
        out = []
        for light in p.lights:
            if light.type == "directional":
                d = np.asarray(light.direction, dtype=np.float64) @ view[:3, :3]
                norm = np.linalg.norm(d)
                vec = -d / norm if norm > 0 else d
            else:
                q = np.append(np.asarray(light.position, dtype=np.float64), 1.0) @ view
                vec = q[:3] / q[3] if q[3] != 0 else q[:3]
            out.append((light.type, np.asarray(light.color, dtype=np.float64), vec))
        return out

    def _program_key(self, scene, draw, target, lights) -> glsl.ProgramKey:
        """What shapes the draw's generated GLSL (everything numeric is a uniform)."""
        return glsl.ProgramKey(shading=draw.shading,
                               lights=tuple(l[0] for l in lights) if draw.shading != "unlit" else (),
                               depth_mode=target.depth_mode,
                               remap_z=not self.clip_control,
                               flip_y=self.y_flip == "shader",
                               planted=self.PLANTED, bump=draw.bump is not None,
                               envmap=_envmap_kind(draw.envmap),
                               program="" if draw.program is None else draw.program.name,
                               fog=draw.state.fog.mode,
                               alpha_func=draw.state.alpha.func,
                               stages=tuple(stage_key(scene, st) for st in draw.stages))

    def _draw(self, scene, p, draw, target, lights, has_depth, has_stencil=False, pass_index=0) -> None:
        if draw.mesh.vertex_count < 3:
            return
        key = self._program_key(scene, draw, target, lights)
        prog = self._program(key)
        uniforms: dict = {}
        _set = functools.partial(_set_uniform, into=uniforms)
        self._binder.bind_draw(scene, draw, prog, _set)
        _set_shading_uniforms(_set, prog, scene, p, draw, lights)
        _set_fragment_uniforms(_set, prog, draw.state, target)
        vao, indexed = self._vertex_array(prog, key, draw.mesh)
        self._set_fixed_state(draw.state, has_depth, has_stencil)
        mesh = draw.mesh
        call = (f"{'glDrawElements' if indexed else 'glDrawArrays'}({GL_MODE_NAMES[mesh.topology]}, {mesh.vertex_count}"
                f"{', GL_UNSIGNED_INT' if indexed else ''}) with GL program {prog.glo}; {mesh.positions.shape[0]} "
                f"vertices interleaved float32 ({', '.join(f'{n[3:]} {k}f' for n, k in glsl.attributes(key))})")
        self._dump.draw(pass_index, glsl.sources(key), call,
                        self._queried(gldump.draw_state, self.clip_control, prog.glo), uniforms)
        mode = {"triangles": self._mgl.TRIANGLES, "strip": self._mgl.TRIANGLE_STRIP,
                "fan": self._mgl.TRIANGLE_FAN}[mesh.topology]
        vao.render(mode=mode, vertices=mesh.vertex_count)

    def _vertex_array(self, prog, key, mesh):
        """(vertex array, indexed?): the attributes glsl.attributes(key) names, interleaved float32;
        position w = 1 for (N, 3) input, absent normals, colours and coordinates zero (white)."""
        n = mesh.positions.shape[0]
        pos = np.asarray(mesh.positions, dtype=np.float64)
        if pos.shape[1] == 3:
            pos = np.hstack([pos, np.ones((n, 1))])
        given = {"in_position": pos, "in_normal": mesh.normals, "in_color": mesh.colors,
                 "in_uv": mesh.uvs, "in_uvw": mesh.uvw}
        columns, layout, names = [], [], []
        for name, width in glsl.attributes(key):
            value = given[name]
            if value is None:
                value = np.ones((n, width)) if name == "in_color" else np.zeros((n, width))
            columns.append(np.asarray(value, dtype=np.float64))
            layout.append(f"{width}f")
            names.append(name)
        data = np.hstack(columns).astype(np.float32)
        vbo = self._keep(self.ctx.buffer(data.tobytes()))
        ibo = None
        if mesh.indices is not None:
            ibo = self._keep(self.ctx.buffer(np.asarray(mesh.indices, dtype=np.uint32).tobytes()))
        vao = self._keep(self.ctx.vertex_array(prog, [(vbo, " ".join(layout), *names)], index_buffer=ibo,
                                               index_element_size=4, skip_errors=True))
        return vao, ibo is not None

    def _set_fixed_state(self, state, has_depth, has_stencil) -> None:
        """The fixed-function state after the shader: cull, depth test and write, stencil, blend."""
        mgl, ctx = self._mgl, self.ctx
        flags = mgl.NOTHING
        if has_depth and state.depth_test:
            flags |= mgl.DEPTH_TEST
        if state.cull != "none":
            flags |= mgl.CULL_FACE
            ctx.cull_face = state.cull
        ctx.enable_only(flags)
        ctx.front_face = self._front_face   # CCW in NDC is front; 'cw' when y is mirrored
        if has_depth and state.depth_test:
            ctx.depth_func = DEPTH_FUNC[state.depth_func]
            rawgl.glDepthMask(1 if state.depth_write else 0)
        else:
            rawgl.glDepthMask(0)
        fragment_state.apply(state, has_stencil)

    def _read(self, fbo, target, width, height, has_depth, has_stencil):
        rows = slice(None, None, -1) if self.y_flip == "readback" else slice(None)
        if target.color_format == "rgba8":
            raw = np.frombuffer(fbo.read(components=4, dtype="f1"), dtype=np.uint8)
            color = raw.reshape(height, width, 4).astype(np.float32) / np.float32(255.0)
        else:
            raw = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32)
            color = raw.reshape(height, width, 4).copy()
            if target.supersample == 1:        # a float target holds any value; read back clamped
                color = np.clip(color, 0.0, 1.0)
        color = np.ascontiguousarray(color[rows])
        depth = stencil = None
        if has_depth:
            fmt = target.depth_format
            if fmt == "d32f":
                d = np.frombuffer(fbo.read(attachment=-1, components=1, dtype="f4"), dtype=np.float32).astype(np.float64)
            elif fmt == "d16":
                # GL_UNSIGNED_SHORT returns the stored 16-bit value itself.
                u = np.frombuffer(fbo.read(attachment=-1, components=1, dtype="u2"), dtype=np.uint16).astype(np.float64)
                d = u / 65535.0
            else:
                # GL_UNSIGNED_INT scales k / (2^24-1) to 32 bits; recover k exactly (float32
                # read-back would round 24-bit values).
                u = np.frombuffer(fbo.read(attachment=-1, components=1, dtype="u4"), dtype=np.uint32).astype(np.float64)
                kk = np.rint(u * ((2.0 ** 24 - 1) / (2.0 ** 32 - 1)))
                d = kk / (2.0 ** 24 - 1)
            depth = np.ascontiguousarray(d.reshape(height, width)[rows])
        if has_stencil:
            s = np.zeros((height, width), dtype=np.uint8)
            rawgl.glBindFramebuffer(rawgl.GL_FRAMEBUFFER, fbo.glo)
            rawgl.read_pixels(0, 0, width, height, rawgl.GL_STENCIL_INDEX, rawgl.GL_UNSIGNED_BYTE, s)
            stencil = np.ascontiguousarray(s[rows])
        return color, depth, stencil

    @staticmethod
    def _resolve(color, depth, stencil, target):
        """Box-filter the k x k sample grid of each pixel (docs/spec.md, Clipping and the window).

        Colour: the mean of the k^2 stored samples, stored again in the target's format (RGBA8
        rounds to k/255, as a resolve into an RGBA8 surface does). Depth and stencil are not
        filtered: each pixel reports its sample (k//2, k//2), which for odd k is the pixel centre.
        """
        k = target.supersample
        h, w = target.height, target.width
        blocks = color.astype(np.float64).reshape(h, k, w, k, 4)
        mean = blocks.mean(axis=(1, 3))
        if target.color_format == "rgba8":
            resolved = (np.rint(mean * 255.0) / 255.0).astype(np.float32)
        else:
            resolved = np.clip(mean, 0.0, 1.0).astype(np.float32)   # the resolve of the stored values
        c = k // 2
        if depth is not None:
            depth = np.ascontiguousarray(depth.reshape(h, k, w, k)[:, c, :, c])
        if stencil is not None:
            stencil = np.ascontiguousarray(stencil.reshape(h, k, w, k)[:, c, :, c])
        return resolved, depth, stencil


def _envmap_kind(env) -> str:
    if env is None:
        return ""
    return "cube" if env.mapping == "cube" else ("sphere-bump" if env.bump_texture else "sphere")


def _set_shading_uniforms(_set, prog, scene, p, draw, lights) -> None:
    """The uniforms of step 1, shading: matrices, material, lights, bump map, EMBM matrix."""
    # World matrix W = model . N_leaf ... N_root, then W . view, in float64 on the CPU.
    world = np.asarray(draw.model, dtype=np.float64)
    for m in scene.node_matrices(draw):
        world = world @ np.asarray(m, dtype=np.float64)
    modelview = world @ np.asarray(p.view, dtype=np.float64)
    _set(prog, "u_modelview", _mat_bytes(modelview))
    _set(prog, "u_projection", _mat_bytes(p.projection))
    _set(prog, "u_material_color", draw.material.color)
    if draw.shading != "unlit":
        _set(prog, "u_normal_matrix", _mat_bytes(np.linalg.inv(modelview[:3, :3]).T))
        for name, value in (("u_ka", draw.material.ka), ("u_kd", draw.material.kd),
                            ("u_ks", draw.material.ks), ("u_shininess", draw.material.shininess)):
            _set(prog, name, value)
        if lights:
            _set(prog, "u_light_color", np.array([l[1] for l in lights]))
            _set(prog, "u_light_vec", np.array([l[2] for l in lights]))
    if draw.envmap is not None:
        m = np.asarray(draw.envmap.bump_matrix, dtype=np.float64)
        _set(prog, "u_bump_row0", m[0])
        _set(prog, "u_bump_row1", m[1])
    if draw.bump is not None:
        _set_int(prog, "u_height_kind", HEIGHTS.index(draw.bump.height))
        _set_int(prog, "u_surface_kind", SURFACES.index(draw.bump.surface))
        _set(prog, "u_amplitude", draw.bump.amplitude)
        _set(prog, "u_frequency", draw.bump.frequency)
        _set(prog, "u_size", draw.bump.size)


def _set_fragment_uniforms(_set, prog, state, target) -> None:
    """The uniforms of the alpha test, fog and w-buffer depth."""
    fog = state.fog
    if fog.mode != "none":
        for name, value in (("u_fog_color", fog.color), ("u_fog_start", fog.start),
                            ("u_fog_end", fog.end), ("u_fog_density", fog.density)):
            _set(prog, name, value)
    _set(prog, "u_alpha_ref", state.alpha.ref)
    if target.depth_mode == "w":
        _set(prog, "u_w_near", target.w_range[0])
        _set(prog, "u_w_far", target.w_range[1])


def _set_int(prog, name, value: int) -> None:
    """Write an int uniform if the compiler kept it."""
    member = prog.get(name, None)
    if member is not None:
        member.value = int(value)


def _set_uniform(prog, name, value, into: dict) -> None:
    """Write a uniform if the compiler kept it (unused uniforms are optimised away), and note the
    value written in `into` (the GL dump's)."""
    member = prog.get(name, None)
    if member is None:
        return
    data = value if isinstance(value, bytes) else np.asarray(value, dtype=np.float32).tobytes()
    member.write(data)
    into[name] = gldump.uniform_text(data)
