"""NumbaBackend: a software rasterizer that behaves like a GPU, written from docs/spec.md.

Pipeline per pass: float32 vertex stage (row vectors, W·view composed in float32, normals by
the inverse transpose, lights moved to view space) → primitive assembly → exact homogeneous
clipping (Sutherland–Hodgman, float32) → viewport → 8-bit subpixel snapping → integer edge
functions with the top-left rule → triangles binned into 8×8-sample tiles → tiles rasterized in
parallel (numba prange), each walking its triangles in submission order with incremental edge
stepping → one per-sample fragment function in the spec's order (pipeline.py: shading and
texture stages, alpha, stencil, depth, fog, blend) → RGBA8 / float32 colour. Supersampling
renders k× larger on the ordered grid and box-resolves. A planted bug is one name (bugs.py).

Never imports `reference` nor another backend: only the Scene contract, numpy and numba.
"""
from __future__ import annotations

import time
from dataclasses import MISSING, fields

import numba
import numpy as np

from backends.base import Frame, Unsupported
from conformance.contract.advanced import Bump, Envmap, Lod
from conformance.contract.precision import Precision
from conformance.contract.fragment import Accum, AlphaTest, Blend, Fog, Stencil
from conformance.contract.scene import (CULL_MODES, DEPTH_FUNCS, SHADINGS, TOPOLOGIES, Draw, Light, Material,
                                        Mesh, Node, Pass, RenderState, Scene, Target)

from . import bugs, lod, records
from . import fragment as F
from . import kernels as K
from . import pipeline as P
from . import sampler as S

CAPABILITIES = frozenset({
    "mesh.triangles", "mesh.strip", "mesh.fan", "transform.affine", "transform.view",
    "scenegraph.hierarchy", "projection.orthographic", "projection.perspective", "clip.frustum",
    "raster.coverage", "raster.interpolation", "depth.test", "depth.precision", "light.phong",
    "shade.flat", "shade.gouraud", "shade.phong", "aa.supersample", "robust.degenerate", "robust.extreme",
    "lod.select", "bump.map", "envmap.sphere", "envmap.cube", "envmap.bump", "shader.seed_program",
    "texture.nearest", "texture.bilinear", "texture.wrap", "texture.mipmap", "texture.anisotropic",
    "texture.ripmap", "texture.sat", "texture.volume", "texture.procedural", "texture.combine",
    "fog.linear", "fog.exp", "alpha.test", "blend.alpha", "blend.premultiplied", "blend.sorted",
    "stencil.ops", "shadow.planar", "accum.buffer", "accum.motion_blur", "accum.depth_of_field",
    "compose.textured_fog", "compose.lit_texture", "compose.alpha_cutout", "compose.textured_blend",
    "compose.shadow_on_texture", "compose.multipass_textured", "compose.shading_tricks", "compose.pipeline",
})

# The fields of the Scene contract this renderer understands; any other field (a later
# family's) with a non-default value makes render() raise Unsupported instead of guessing.
_KNOWN_FIELDS = {
    Scene: {"target", "passes", "nodes", "meta", "lod_budget", "textures"},
    Target: {"width", "height", "color_format", "depth_format", "depth_mode", "w_range",
             "stencil_bits", "supersample", "clear_color", "clear_depth", "clear_stencil", "accum_buffer"},
    Pass: {"view", "projection", "lights", "draws", "clear", "accum"},
    Draw: {"mesh", "model", "node", "material", "shading", "state", "stages", "bump", "lod", "envmap",
           "program"},
    Mesh: {"positions", "normals", "colors", "indices", "topology", "uvs", "uvw"},
    Material: {"color", "ka", "kd", "ks", "shininess"},
    RenderState: {"depth_test", "depth_func", "depth_write", "cull", "fog", "alpha", "blend", "stencil"},
    Fog: {"mode", "color", "start", "end", "density"},
    AlphaTest: {"func", "ref"},
    Blend: {"enabled", "src_rgb", "dst_rgb", "src_alpha", "dst_alpha", "equation_rgb", "equation_alpha", "color"},
    Stencil: {"test", "func", "ref", "read_mask", "write_mask", "sfail", "dpfail", "dppass"},
    Accum: {"op", "value"},
    Light: {"type", "color", "direction", "position"},
    Node: {"name", "matrix", "children"},
    Bump: {"height", "amplitude", "frequency", "surface", "size", "texture"},
    Lod: {"levels", "rule", "thresholds", "center", "radius"},
    Envmap: {"texture", "mapping", "bump_texture", "bump_matrix"},
}
_KNOWN_COLOR = ("rgba8", "rgba32f")
_DEPTH_KIND = {"none": 0, "d16": 1, "d24": 2, "d32f": 3}
_DEPTH_SCALE = {1: 65535.0, 2: 16777215.0}

F32 = np.float32
PARALLEL_MIN_SAMPLES = 1 << 16   # tile-triangle pairs × 64 samples below which one thread rasterizes


def _is_default(obj, f) -> bool:
    value = getattr(obj, f.name)
    if f.default is not MISSING:
        default = f.default
    elif f.default_factory is not MISSING:
        default = f.default_factory()
    else:
        return False
    if value is default:
        return True
    try:
        return bool(np.all(np.asarray(value, dtype=object) == np.asarray(default, dtype=object))) \
            and np.shape(value) == np.shape(default)
    except Exception:
        return False


_UNKNOWN_FIELDS = {}     # type -> its fields outside _KNOWN_FIELDS (dataclasses.fields is slow per call)


def _check_supported(obj, path):
    kind = type(obj)
    if kind not in _UNKNOWN_FIELDS:
        known = _KNOWN_FIELDS.get(kind)
        if known is None:
            raise Unsupported(f"{path}: {kind.__name__} is not part of the core pipeline")
        _UNKNOWN_FIELDS[kind] = tuple(f for f in fields(obj) if f.name not in known)
    for f in _UNKNOWN_FIELDS[kind]:
        if not _is_default(obj, f):
            raise Unsupported(f"{path}.{f.name}: not implemented by the numba backend")


def _check_scene(scene):
    """Unsupported for any field, anywhere in the scene, that this renderer does not know."""
    _check_supported(scene, "scene")
    _check_supported(scene.target, "target")
    for n, node in enumerate(scene.nodes):
        _check_supported(node, f"nodes[{n}]")
    for pi, p in enumerate(scene.passes):
        _check_supported(p, f"passes[{pi}]")
        for li, light in enumerate(p.lights):
            _check_supported(light, f"passes[{pi}].lights[{li}]")
        for di, d in enumerate(p.draws):
            base = f"passes[{pi}].draws[{di}]"
            for obj, path in ((d, base), (d.mesh, base + ".mesh"), (d.material, base + ".material"),
                              (d.state, base + ".state")):
                _check_supported(obj, path)
            if d.bump is not None:
                _check_supported(d.bump, base + ".bump")
            for name in ("fog", "alpha", "blend", "stencil"):
                _check_supported(getattr(d.state, name), f"{base}.state.{name}")
        for ai, op in enumerate(p.accum):
            _check_supported(op, f"passes[{pi}].accum[{ai}]")


# how a sample exactly on an edge is decided (kernels.assemble's `fill`): 0 is the top-left rule,
# the others are planted bugs ("cracks" and "double-hits" also violate OpenGL: shared edges drawn
# not once)
FILL_RULES = {"bottom-right-fill": 1, "edge-cracks": 2, "edge-double-hits": 3}


class NumbaBackend:
    """The numba software rasterizer (see the module docstring).

    `bug` (or a planted class's BUG, planted.py) names one planted bug of bugs.BUGS: one bit
    of the same compiled kernels' `plant`, so a variant costs no extra compile.
    """

    name = "numba"
    CAPABILITIES = CAPABILITIES     # declared without an instance, for `conformance list`
    BUG = None
    _warmed = False

    def __init__(self, *, bug: str | None = None, warm_up: bool = True, **options):
        self.plant = bugs.bits(bug if bug is not None else self.BUG)
        self._func_map = list(range(len(DEPTH_FUNCS)))
        if self.has("depth-func-off-by-one"):
            # each ordering compare replaced by its strict/non-strict neighbour
            for a, b in (("less", "lequal"), ("lequal", "less"),
                         ("greater", "gequal"), ("gequal", "greater")):
                self._func_map[DEPTH_FUNCS.index(a)] = DEPTH_FUNCS.index(b)
        self._options = dict(options)
        self.compile_seconds = 0.0
        if warm_up and not NumbaBackend._warmed:
            t0 = time.perf_counter()
            self.render(_warm_up_scene())
            NumbaBackend._warmed = True
            self.compile_seconds = time.perf_counter() - t0

    def has(self, bug: str) -> bool:
        """Whether this variant plants `bug` (a name of bugs.BUGS)."""
        return bool(self.plant & bugs.BIT[bug])

    # ------------------------------------------------------------ protocol

    def describe(self) -> dict:
        return {"driver": "numba", "renderer": "numba software rasterizer",
                "version": numba.__version__}

    def capabilities(self) -> frozenset:
        return CAPABILITIES

    def precision(self) -> Precision:
        # shading_ulps: float32 lighting and perspective interpolation are ~1e-6 relative,
        # far below one 8-bit step, but they can tip a value that sits on a rounding boundary,
        # and a supersampled RGBA8 target rounds twice (per sample, then after the resolve),
        # which is up to half a step more: 1 step. Measured against a float64 evaluation of
        # the same snapped triangles: never more than 1 step apart.
        # depth_ulps: depth is interpolated in float32 (z0 + l1·dz1 + l2·dz2, or 1/Σ l_i/w_i
        # for a w-buffer) from float32 z/w per vertex. On triangles whose vertices sit exactly
        # on the subpixel grid (so snapping plays no part) the stored value differed from the
        # quantised exact depth by at most 3 steps of d24 in z mode and 4 in w mode (2^-24
        # units for d32f: 3), d16 by at most 1. Snapping's own effect on depth belongs to
        # subpixel_bits, not to this number.
        return Precision(subpixel_bits=K.SUBPIXEL_BITS, vertex_mantissa_bits=24, color_bits=8,
                         shading_ulps=1.0, depth_ulps=4.0, derivative="quad",
                         depth_formats=("d16", "d24", "d32f"),
                         # texture lookups are float32 end to end: LOD, coordinates and blend
                         # weights all carry far more than 12 fractional bits at the texture
                         # sizes the contract allows; 12 is declared to keep margin for float32
                         # coordinates of large repeat counts
                         lod_bits=12, uv_subtexel_bits=12, filter_weight_bits=12)

    def close(self) -> None:
        pass

    # ------------------------------------------------------------ rendering

    def _mat(self, m) -> np.ndarray:
        a = np.asarray(m, dtype=F32)
        return np.ascontiguousarray(a.T if self.has("transposed-matrices") else a)

    def render(self, scene: Scene) -> Frame:
        t_start = time.perf_counter()
        _check_scene(scene)
        scene, lod_levels = lod.resolve(scene, self.has("lod-reversed"))
        tg = scene.target
        if tg.color_format not in _KNOWN_COLOR:
            raise Unsupported(f"target.color_format: {tg.color_format!r}")
        k = tg.supersample
        ws, hs = tg.width * k, tg.height * k
        depth_kind = _DEPTH_KIND[tg.depth_format]
        w_near, w_far = (tg.w_range if tg.w_range is not None else (0.0, 1.0))
        cfg = P.Raster(ws, hs, 1 if tg.color_format == "rgba8" else 0, depth_kind, 0 if tg.depth_mode == "z" else 1,
                       float(F32(w_near)), float(F32(w_far) - F32(w_near)), _DEPTH_SCALE.get(depth_kind, 1.0),
                       self.plant)
        clear_c, clear_d = self._clear_values(tg, cfg)
        buf = P.Buffers(np.empty((hs, ws, 4), F32), np.full((hs, ws) if depth_kind else (1, 1), clear_d, np.float64),
                        np.full((hs, ws) if tg.stencil_bits else (1, 1), tg.clear_stencil, np.uint8))
        buf.color[...] = clear_c
        acc = np.zeros((hs, ws, 4), F32) if tg.accum_buffer else None
        textures = S.Textures(scene, self.plant)
        seconds = np.zeros(4)     # geometry, raster, triangles, samples inside them
        for p in scene.passes:
            if "color" in p.clear:
                buf.color[...] = clear_c
            if "depth" in p.clear and depth_kind:
                buf.depth[...] = clear_d
            if "stencil" in p.clear and tg.stencil_bits:
                buf.stencil[...] = tg.clear_stencil
            self._pass(scene, p, textures, buf, cfg, seconds)
            if p.accum:
                F.accumulate([(a.op, a.value) for a in p.accum], buf.color, acc, cfg.color8)
        frame = self._read_back(tg, buf.color, buf.depth, buf.stencil, cfg.color8, depth_kind, k)
        # covered_samples: samples inside the rasterized triangles (Σ snapped areas, before any
        # depth test), what a renderer without early depth rejection shades (bench/)
        frame.info = {"triangles_rasterized": int(seconds[2]), "covered_samples": float(seconds[3]),
                      **({"lod_levels": lod_levels} if lod_levels else {}),
                      "seconds": {"geometry": float(seconds[0]), "raster": float(seconds[1]),
                                  "total": time.perf_counter() - t_start}}
        return frame

    def _clear_values(self, tg, cfg):
        clear_c = np.asarray(tg.clear_color, dtype=F32)
        if cfg.color8:
            clear_c = _round_half_up(clear_c.astype(np.float64) * 255.0).astype(F32)
        return clear_c, self._quantise_depth(tg.clear_depth, cfg.depth_kind)

    def _pass(self, scene, p, textures, buf, cfg, seconds):
        """One pass's draws: records and geometry (python, float32), then the tiled raster."""
        t0 = time.perf_counter()
        view = self._mat(p.view)
        proj = self._mat(p.projection)
        if self.has("supersample-half-sample-off") and scene.target.supersample > 1:
            proj = proj @ _window_shift(0.5, cfg.ws, cfg.hs)
        lights = self._lights(p.lights, view)
        nvar = K.NVAR + 3 * max((len(d.stages) for d in p.draws), default=0)
        draws = np.zeros(max(len(p.draws), 1), records.DRAW)
        parts = []
        for di, d in enumerate(p.draws):
            records.fill(draws[di], scene, d, cfg.depth_kind, self._func_map, textures)
            out = self._geometry(scene, p, d, view, proj, draws[di], lights, cfg, nvar)
            if out is not None and out[0].shape[0]:
                parts.append((di, out))
        t1 = time.perf_counter()
        seconds[0] += t1 - t0
        if not parts:
            return
        cols = [np.concatenate([o[c] for _, o in parts]) for c in range(10)]
        tris = P.Tris(*cols, np.concatenate([np.full(o[0].shape[0], di, np.int64) for di, o in parts]))
        ntx = (cfg.ws + K.TILE - 1) // K.TILE
        start, idx = K.bin_triangles(tris.bbox, ntx, (cfg.hs + K.TILE - 1) // K.TILE)
        # small passes run on one thread: waking the pool costs more than it saves, and on
        # a busy machine a parallel region can wait a whole scheduler slice for a worker
        threads = numba.get_num_threads()
        if idx.shape[0] * K.TILE * K.TILE < PARALLEL_MIN_SAMPLES:
            numba.set_num_threads(1)
        try:
            P.rasterize(tris, start, idx, draws, lights, textures.bank(), buf, cfg, numba.get_num_threads())
        finally:
            numba.set_num_threads(threads)
        seconds[1] += time.perf_counter() - t1
        seconds[2] += tris.draw.shape[0]
        seconds[3] += float(tris.area.sum()) / (2.0 * K.SUBPIXEL * K.SUBPIXEL)

    # ------------------------------------------------------------ stages (python side)

    @staticmethod
    def _quantise_depth(value, kind) -> float:
        value = min(max(float(value), 0.0), 1.0)
        if kind == 3:
            return float(F32(value))
        if kind in _DEPTH_SCALE:
            return float(_round_half_up(value * _DEPTH_SCALE[kind]))
        return 0.0

    def _lights(self, lights, view) -> np.ndarray:
        out = np.zeros((len(lights), 8), F32)
        v3 = view[:3, :3]
        for i, light in enumerate(lights):
            out[i, 1:4] = np.asarray(light.color, dtype=F32)
            if light.type == "directional":
                dv = np.asarray(light.direction, dtype=F32) @ v3
                out[i, 4:7] = -_normalize32(dv)
            else:
                out[i, 0] = 1.0
                ph = np.append(np.asarray(light.position, dtype=F32), F32(1.0)) @ view
                w = ph[3]
                out[i, 4:7] = ph[:3] / w if (w != 0 and w != 1) else ph[:3]
        return out

    def _seed_vertex(self, pos, wv, normals, m, lights) -> np.ndarray:
        """The lecture's vertex shader in float32 (docs/spec.md, "The lecture's program"):
        Diff (RGB, alpha 1) and Spec (RGB) per vertex, each clamped as a vertex shader's colours."""
        p = (pos @ wv)[:, :3]
        n = np.asarray(normals, dtype=F32) @ wv[:3, :3]          # (float3x3)WorldView, as written
        n = n / np.sqrt(np.sum(n * n, axis=1, keepdims=True, dtype=F32))
        L = lights[0, 4:7]
        I = lights[0, 1:4]
        nl = n @ L
        r = F32(2.0) * nl[:, None] * n - L[None]
        r = r / np.sqrt(np.sum(r * r, axis=1, keepdims=True, dtype=F32))
        v = -p / np.sqrt(np.sum(p * p, axis=1, keepdims=True, dtype=F32))
        rv = np.maximum(np.sum(r * v, axis=1), F32(0.0))
        exponent = F32(16.0 if self.has("seed-exponent-16") else 8.0)   # the lecture's 8 (16: planted)
        diff = np.ones((pos.shape[0], 4), F32)
        diff[:, :3] = np.clip(I * F32(m.ka) + I * F32(m.kd) * np.maximum(nl, F32(0.0))[:, None], 0, 1)
        return diff, np.clip(I * F32(m.ks) * (rv ** exponent)[:, None], 0, 1)

    def _normal_matrix(self, wv, d):
        """The normal matrix (the inverse transpose of W·view; planted: W·view itself)."""
        if SHADINGS.index(d.shading) == 0:
            return np.eye(3, dtype=F32)
        if self.has("modelview-normals"):
            return np.ascontiguousarray(wv[:3, :3], dtype=F32)
        try:
            nmat = np.ascontiguousarray(np.linalg.inv(wv[:3, :3]).T, dtype=F32)
        except np.linalg.LinAlgError:       # undefined lighting; stay finite
            return np.zeros((3, 3), F32)
        return nmat if np.isfinite(nmat).all() else np.zeros((3, 3), F32)

    def _geometry(self, scene, pas, d, view, proj, rec, lights, cfg, nvar):
        """A draw's vertex stage and assembly: assemble()'s triangles (None: nothing to draw)."""
        mesh = d.mesh
        n = mesh.positions.shape[0]
        if n == 0 or mesh.vertex_count < 3:
            return None
        pos = np.asarray(mesh.positions, dtype=F32)
        if pos.shape[1] == 3:
            pos = np.concatenate([pos, np.ones((n, 1), F32)], axis=1)
        pos = np.ascontiguousarray(pos)
        world = self._mat(d.model)
        for m in scene.node_matrices(d):        # leaf first, root last
            world = world @ self._mat(m)
        wv = np.ascontiguousarray(world @ view, dtype=F32)
        nmat = self._normal_matrix(wv, d)
        nrm = (np.ascontiguousarray(mesh.normals, dtype=F32) if SHADINGS.index(d.shading) != 0
               else np.zeros((n, 3), F32))
        col = (np.ascontiguousarray(mesh.colors, dtype=F32) if mesh.colors is not None
               else np.ones((n, 4), F32))
        uv = np.zeros((n, 2), F32) if mesh.uvs is None else np.ascontiguousarray(mesh.uvs, dtype=F32)
        rec["bump"][7:16] = nmat.reshape(9)
        clip = np.empty((n, 4), F32)
        var = np.empty((n, nvar), F32)
        args = (rec["material"], lights, int(rec["shading"]))
        with np.errstate(all="ignore"):
            K.vertex_stage((pos, nrm, col, uv), wv, proj, nmat, *args, clip, var, self.plant)
            if d.program is not None:
                var[:, K.V_COLOR:K.V_COLOR + 4], var[:, K.V_SPEC:K.V_SPEC + 3] = self._seed_vertex(
                    pos, wv, mesh.normals, d.material, lights)
            if d.envmap is not None and self.has("world-space-reflection"):
                # planted: normal and eye vector in world space (the eye at its world position)
                eye = np.linalg.inv(view.astype(np.float64))[3, :3]
                wv_world = np.ascontiguousarray((world.astype(np.float64) @ g_translate(-eye)).astype(F32))
                n_world = np.ascontiguousarray(np.linalg.inv(world[:3, :3].astype(np.float64)).T.astype(F32))
                world_var = np.empty_like(var)
                K.vertex_stage((pos, nrm, col, uv), wv_world, proj, n_world, *args, np.empty_like(clip), world_var,
                               self.plant)
                var[:, K.V_NORMAL:K.V_EYE] = world_var[:, K.V_NORMAL:K.V_EYE]
        for s, stage in enumerate(d.stages):
            var[:, K.V_STAGE + 3 * s:K.V_STAGE + 3 * s + 3] = records.stage_coords(scene, pas, d, stage)
        seq = np.ascontiguousarray(mesh.sequence(), dtype=np.int64)
        return K.assemble(seq, TOPOLOGIES.index(mesh.topology), clip, var, cfg.ws, cfg.hs,
                          CULL_MODES.index(d.state.cull), FILL_RULES.get(self._fill_bug(), 0),
                          1.0 / 64.0 if self.has("coverage-epsilon") else 0.0,
                          1 if self.has("first-provoking-vertex") else 0)

    def _fill_bug(self):
        return next((name for name in FILL_RULES if self.has(name)), None)

    @staticmethod
    def _read_back(tg, color, depth, stencil_s, color8, depth_kind, k) -> Frame:
        h, w = tg.height, tg.width
        if k == 1:
            # rgba8 stores integers 0..255: a table look-up each gives (c / 255.0).astype(F32)
            if color8:
                c = np.empty_like(color)
                K.rgba8_to_float(color, _RGBA8_TO_F32, c)
            else:
                c = color                                # the clip below makes a new array
        else:
            c = color.astype(np.float64).reshape(h, k, w, k, 4).mean(axis=(1, 3))
            # the resolve writes RGBA8 again
            c = (_round_half_up(c) / 255.0).astype(F32) if color8 else c.astype(F32)
        if not color8:
            c = np.clip(c, F32(0.0), F32(1.0))      # a float target may hold values beyond [0, 1]
        dep = None
        if depth_kind:
            dv = depth / _DEPTH_SCALE[depth_kind] if depth_kind in _DEPTH_SCALE else depth.copy()
            dep = dv.reshape(h, k, w, k).mean(axis=(1, 3)) if k > 1 else dv
            dep = np.ascontiguousarray(dep, dtype=np.float64)
        stencil = None
        if tg.stencil_bits:    # each pixel's centre sample (supersampled stencil is not judged)
            stencil = np.ascontiguousarray(stencil_s[k // 2::k, k // 2::k])
        return Frame(color=np.ascontiguousarray(c), depth=dep, stencil=stencil)


def g_translate(t) -> np.ndarray:
    """The row-vector translation matrix (translation in the fourth row)."""
    m = np.eye(4)
    m[3, :3] = t
    return m


_RGBA8_TO_F32 = (np.arange(256) / 255.0).astype(F32)     # what (c / 255.0).astype(F32) gives


def _window_shift(samples, ws, hs):
    """Clip-space matrix moving the image by `samples` samples right and down (planted bug)."""
    m = np.eye(4, dtype=F32)
    m[3, 0] = F32(2.0 * samples / ws)
    m[3, 1] = F32(-2.0 * samples / hs)
    return m


def _round_half_up(x):
    """Nearest integer, ties up (as the kernels), without floor(x + 0.5)'s double rounding."""
    x = np.asarray(x, dtype=np.float64)
    f = np.floor(x)
    return np.where(x - f >= 0.5, f + 1.0, f)


def _normalize32(v) -> np.ndarray:
    v = np.asarray(v, dtype=F32)
    m = np.abs(v).max()
    if not (m > 0) or not np.isfinite(m):
        return np.zeros(3, F32)
    v = v / m
    return (v / np.sqrt(np.sum(v * v, dtype=F32))).astype(F32)


def _warm_up_scene() -> Scene:
    """A tiny scene that reaches every kernel (compiled once per process, cached on disk)."""
    tri = Mesh(positions=[[-0.5, -0.5, 0.5], [0.5, -0.5, 0.5], [0.0, 0.5, 0.5]],
               normals=[[0, 0, 1]] * 3, topology="triangles")
    lit = Draw(mesh=tri, shading="phong", material=Material(ks=0.5))
    return Scene(target=Target(width=4, height=4),
                 passes=(Pass(draws=(lit,), lights=(Light(),)),))
