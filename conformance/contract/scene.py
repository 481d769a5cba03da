"""The Scene contract: plain data every renderer draws, validated on construction.

A scene holds final numbers (matrices, colours, vertices), never code. Renderers receive
it and nothing else, which is what keeps the reference and the backends independent.
Semantics are written up in docs/spec.md; this module only checks shape and range, through the
field checks of validation.py that texture.py, fragment.py and advanced.py share.

Errors name the field's path, e.g.
``passes[0].draws[2].mesh.indices: index 17 out of range for 12 vertices``.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from . import advanced
from . import fragment as _fragment
from . import texture as _texture
from .fragment import Accum, AlphaTest, Blend, Fog, Stencil
from .validation import IDENTITY, MAX_ABS_COORD, SceneError  # noqa: F401  (public names of this module)
from .validation import array as _array, boolean as _bool, choice as _choice, integer as _int
from .validation import number as _float, short as _short, tuple_of as _tuple_of

FORMAT = "conformance-scene/1"

COLOR_FORMATS = ("rgba8", "rgba32f")
DEPTH_FORMATS = ("none", "d16", "d24", "d32f")
DEPTH_MODES = ("z", "w")
TOPOLOGIES = ("triangles", "strip", "fan")
SHADINGS = ("unlit", "flat", "gouraud", "phong")
DEPTH_FUNCS = ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")
CULL_MODES = ("none", "back", "front")
LIGHT_TYPES = ("directional", "point")
CLEARABLE = ("color", "depth", "stencil")

MAX_TARGET_SIDE = 4096      # larger than any test needs; keeps a typo from allocating gigabytes
MAX_SUPERSAMPLE = 8
MAX_VERTICES = 1 << 20


def _row_width(rows):
    """3 or 4: the column count of a position table (4 when it cannot be told; _array then says why)."""
    shape = np.shape(rows) if isinstance(rows, np.ndarray) else None
    if shape is not None and len(shape) == 2:
        return 3 if shape[1] == 3 else 4
    try:
        return 3 if len(rows[0]) == 3 else 4
    except (TypeError, IndexError, KeyError):
        return 4


# ---------------------------------------------------------------- the contract

@dataclass(frozen=True, eq=False)
class Target:
    """The framebuffer: size, formats and clear values.

    depth_mode 'w' stores (w - w_range[0]) / (w_range[1] - w_range[0]), w interpolated
    perspective-correctly; 'z' stores z_ndc interpolated linearly in screen space.
    """
    width: int = 64
    height: int = 64
    color_format: str = "rgba8"
    depth_format: str = "d24"
    depth_mode: str = "z"
    w_range: tuple | None = None
    stencil_bits: int = 0
    supersample: int = 1
    clear_color: Any = (0.0, 0.0, 0.0, 1.0)
    clear_depth: float = 1.0
    clear_stencil: int = 0
    accum_buffer: bool = False

    def _validate(self, path):
        s = object.__setattr__
        s(self, "width", _int(f"{path}.width", self.width, 1, MAX_TARGET_SIDE))
        s(self, "height", _int(f"{path}.height", self.height, 1, MAX_TARGET_SIDE))
        _choice(f"{path}.color_format", self.color_format, COLOR_FORMATS)
        _choice(f"{path}.depth_format", self.depth_format, DEPTH_FORMATS)
        _choice(f"{path}.depth_mode", self.depth_mode, DEPTH_MODES)
        if self.depth_mode == "w":
            if self.w_range is None:
                raise SceneError(f"{path}.w_range", "required when depth_mode is 'w'")
            near, far = (_float(f"{path}.w_range[{i}]", v) for i, v in
                         enumerate(_tuple_of(f"{path}.w_range", self.w_range, (int, float))))
            if not 0 <= near < far:
                raise SceneError(f"{path}.w_range", f"need 0 <= near < far, got [{near}, {far}]")
            s(self, "w_range", (near, far))
        elif self.w_range is not None:
            raise SceneError(f"{path}.w_range", "only allowed when depth_mode is 'w'")
        if self.stencil_bits not in (0, 8) or isinstance(self.stencil_bits, bool):
            raise SceneError(f"{path}.stencil_bits", f"{self.stencil_bits!r} is not one of 0, 8")
        s(self, "supersample", _int(f"{path}.supersample", self.supersample, 1, MAX_SUPERSAMPLE))
        if (self.width * self.supersample > MAX_TARGET_SIDE
                or self.height * self.supersample > MAX_TARGET_SIDE):
            raise SceneError(f"{path}.supersample", f"{self.supersample}x of {self.width}x{self.height} "
                             f"exceeds {MAX_TARGET_SIDE} samples per side")
        s(self, "clear_color", _array(f"{path}.clear_color", self.clear_color, shape=(4,)))
        if (self.clear_color < 0).any() or (self.clear_color > 1).any():
            raise SceneError(f"{path}.clear_color", "components must lie in [0, 1]")
        s(self, "clear_depth", _float(f"{path}.clear_depth", self.clear_depth, 0.0, 1.0))
        s(self, "clear_stencil", _int(f"{path}.clear_stencil", self.clear_stencil, 0, 255))
        s(self, "accum_buffer", _bool(f"{path}.accum_buffer", self.accum_buffer))


@dataclass(frozen=True, eq=False)
class Light:
    """A light in world space (renderers move it to view space with the pass's view matrix).

    directional: `direction` is the way the light travels (the shader's L = -direction);
    point: `position`. No attenuation, as in the lecture's model.
    """
    type: str = "directional"
    color: Any = (1.0, 1.0, 1.0)
    direction: Any = (0.0, 0.0, 1.0)
    position: Any = (0.0, 0.0, 0.0)

    def _validate(self, path):
        _choice(f"{path}.type", self.type, LIGHT_TYPES)
        object.__setattr__(self, "color", _array(f"{path}.color", self.color, shape=(3,)))
        if (self.color < 0).any():
            raise SceneError(f"{path}.color", "components must be >= 0")
        object.__setattr__(self, "direction", _array(f"{path}.direction", self.direction, shape=(3,)))
        object.__setattr__(self, "position", _array(f"{path}.position", self.position, shape=(3,)))
        if self.type == "directional" and not np.linalg.norm(self.direction) > 1e-12:
            raise SceneError(f"{path}.direction", "a directional light needs a non-zero direction")


@dataclass(frozen=True, eq=False)
class Material:
    """The lecture's Phong material: own colour C (RGBA, alpha carried through), k_a, k_d, k_s, h."""
    color: Any = (1.0, 1.0, 1.0, 1.0)
    ka: float = 0.2
    kd: float = 0.8
    ks: float = 0.0
    shininess: float = 16.0

    def _validate(self, path):
        object.__setattr__(self, "color", _array(f"{path}.color", self.color, shape=(4,)))
        if (self.color < 0).any() or (self.color > 1).any():
            raise SceneError(f"{path}.color", "components must lie in [0, 1]")
        for name in ("ka", "kd", "ks"):
            object.__setattr__(self, name, _float(f"{path}.{name}", getattr(self, name), 0.0, 16.0))
        object.__setattr__(self, "shininess", _float(f"{path}.shininess", self.shininess, 0.0, 1024.0))


@dataclass(frozen=True, eq=False)
class Mesh:
    """Vertex table plus optional index table (the lecture's V_i and F_j).

    positions (N,3) are points with w = 1; (N,4) are homogeneous and drawn as given.
    colors (N,4) multiply the material colour; normals (N,3) are needed for lit shading.
    indices, if given, select the vertex sequence that `topology` then assembles.
    """
    positions: Any = ()
    normals: Any = None
    colors: Any = None
    indices: Any = None
    topology: str = "triangles"
    uvs: Any = None
    uvw: Any = None

    def _validate(self, path):
        s = object.__setattr__
        width = _row_width(self.positions)
        positions = self.positions
        if not isinstance(positions, np.ndarray) and not isinstance(positions, str) and hasattr(
                positions, "__len__") and len(positions) == 0:
            positions = np.zeros((0, 4))     # an empty mesh is valid and draws nothing
        s(self, "positions", _array(f"{path}.positions", positions, shape=(None, width)))
        n = self.positions.shape[0]
        if n > MAX_VERTICES:
            raise SceneError(f"{path}.positions", f"{n} vertices exceeds {MAX_VERTICES}")
        if self.normals is not None:
            s(self, "normals", _array(f"{path}.normals", self.normals, shape=(None, 3)))
            if self.normals.shape[0] != n:
                raise SceneError(f"{path}.normals", f"{self.normals.shape[0]} normals for {n} vertices")
        if self.colors is not None:
            s(self, "colors", _array(f"{path}.colors", self.colors, shape=(None, 4)))
            if self.colors.shape[0] != n:
                raise SceneError(f"{path}.colors", f"{self.colors.shape[0]} colours for {n} vertices")
            if (self.colors < 0).any() or (self.colors > 1).any():
                raise SceneError(f"{path}.colors", "components must lie in [0, 1]")
        _choice(f"{path}.topology", self.topology, TOPOLOGIES)
        for name, arr in _texture.validate_mesh_coords(path, self).items():
            s(self, name, arr)
        if self.indices is not None:
            raw = np.asarray(self.indices, dtype=object).ravel() if not isinstance(self.indices, np.ndarray) else self.indices.ravel()
            for i, v in enumerate(raw):
                if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                    raise SceneError(f"{path}.indices[{i}]", f"expected an integer index, got {_short(v)}")
            s(self, "indices", _array(f"{path}.indices", self.indices, shape=(None,), dtype=np.int64))
            bad = (self.indices < 0) | (self.indices >= n)
            if bad.any():
                i = int(np.argmax(bad))
                raise SceneError(f"{path}.indices", f"index {int(self.indices[i])} at position {i} "
                                 f"out of range for {n} vertices")
        count = self.vertex_count
        if self.topology == "triangles" and count % 3:
            raise SceneError(f"{path}.indices" if self.indices is not None else f"{path}.positions",
                             f"{count} vertices do not form whole triangles (need a multiple of 3)")

    @property
    def vertex_count(self) -> int:
        """Length of the assembled vertex sequence (indices if present, else positions)."""
        return int(self.indices.shape[0] if self.indices is not None else self.positions.shape[0])

    @property
    def triangle_count(self) -> int:
        """Triangles primitive assembly makes of this mesh (degenerate ones included)."""
        n = self.vertex_count
        return n // 3 if self.topology == "triangles" else max(0, n - 2)

    def sequence(self) -> np.ndarray:
        """The vertex sequence fed to primitive assembly: indices, or 0..N-1."""
        return self.indices if self.indices is not None else np.arange(self.positions.shape[0])


@dataclass(frozen=True, eq=False)
class RenderState:
    """Per-draw fixed-function state: depth test and culling; fog, alpha test, blending and
    stencil (contract/fragment.py), all off by default."""
    depth_test: bool = True
    depth_func: str = "less"
    depth_write: bool = True
    cull: str = "none"
    fog: Fog = field(default_factory=Fog)
    alpha: AlphaTest = field(default_factory=AlphaTest)
    blend: Blend = field(default_factory=Blend)
    stencil: Stencil = field(default_factory=Stencil)

    def _validate(self, path):
        object.__setattr__(self, "depth_test", _bool(f"{path}.depth_test", self.depth_test))
        _choice(f"{path}.depth_func", self.depth_func, DEPTH_FUNCS)
        object.__setattr__(self, "depth_write", _bool(f"{path}.depth_write", self.depth_write))
        _choice(f"{path}.cull", self.cull, CULL_MODES)
        _fragment.validate_state(self, path)


@dataclass(frozen=True, eq=False)
class Draw:
    """One draw call: a mesh, where it sits, how it is lit and what state it uses.

    World matrix = model · (chain of `node` path, leaf first, root last).
    """
    mesh: Mesh = field(default_factory=Mesh)
    model: Any = IDENTITY
    node: tuple = ()
    material: Material = field(default_factory=Material)
    shading: str = "unlit"
    state: RenderState = field(default_factory=RenderState)
    stages: tuple = ()
    bump: Any = None               # advanced.Bump: bump mapping of a parametric surface
    lod: Any = None                # advanced.Lod: prepared levels of detail
    envmap: Any = None             # advanced.Envmap: environment mapping
    program: Any = None            # advanced.Program: the lecture's shader program

    def _validate(self, path):
        if not isinstance(self.mesh, Mesh):
            raise SceneError(f"{path}.mesh", "expected a mesh")
        self.mesh._validate(f"{path}.mesh")
        object.__setattr__(self, "model", _array(f"{path}.model", self.model, shape=(4, 4)))
        object.__setattr__(self, "node", _tuple_of(f"{path}.node", self.node, str))
        self.material._validate(f"{path}.material")
        _choice(f"{path}.shading", self.shading, SHADINGS)
        if self.shading != "unlit" and self.mesh.normals is None:
            raise SceneError(f"{path}.mesh.normals", f"required for {self.shading!r} shading")
        self.state._validate(f"{path}.state")
        advanced.validate_draw(self, path)


@dataclass(frozen=True, eq=False)
class Pass:
    """A camera, its lights and its draws in submission order; `clear` lists buffers reset first,
    `accum` the accumulation-buffer ops run after the draws."""
    view: Any = IDENTITY
    projection: Any = IDENTITY
    lights: tuple = ()
    draws: tuple = ()
    clear: tuple = CLEARABLE
    accum: tuple = ()

    def _validate(self, path):
        object.__setattr__(self, "view", _array(f"{path}.view", self.view, shape=(4, 4)))
        object.__setattr__(self, "projection", _array(f"{path}.projection", self.projection, shape=(4, 4)))
        object.__setattr__(self, "lights", _tuple_of(f"{path}.lights", self.lights, Light))
        if len(self.lights) > 8:
            raise SceneError(f"{path}.lights", f"{len(self.lights)} lights exceeds 8")
        for i, light in enumerate(self.lights):
            light._validate(f"{path}.lights[{i}]")
        object.__setattr__(self, "draws", _tuple_of(f"{path}.draws", self.draws, Draw))
        for i, draw in enumerate(self.draws):
            draw._validate(f"{path}.draws[{i}]")
        clear = _tuple_of(f"{path}.clear", self.clear, str)
        for i, name in enumerate(clear):
            _choice(f"{path}.clear[{i}]", name, CLEARABLE)
        object.__setattr__(self, "clear", clear)
        object.__setattr__(self, "accum", _fragment.validate_accum(self.accum, f"{path}.accum"))


@dataclass(frozen=True, eq=False)
class Node:
    """A scene-graph node: a matrix relative to its parent and the names of its children."""
    name: str = ""
    matrix: Any = IDENTITY
    children: tuple = ()

    def _validate(self, path):
        if not isinstance(self.name, str) or not self.name:
            raise SceneError(f"{path}.name", "a node needs a non-empty name")
        object.__setattr__(self, "matrix", _array(f"{path}.matrix", self.matrix, shape=(4, 4)))
        object.__setattr__(self, "children", _tuple_of(f"{path}.children", self.children, str))


@dataclass(frozen=True, eq=False)
class Scene:
    """The whole input of a render. `meta` is free text (feature, note) and not hashed."""
    target: Target = field(default_factory=Target)
    passes: tuple = ()
    nodes: tuple = ()
    meta: dict = field(default_factory=dict)
    textures: tuple = ()
    lod_budget: Any = None         # triangles the levels of detail may draw in all (advanced.py)

    def __post_init__(self):
        if not isinstance(self.target, Target):
            raise SceneError("target", "expected a target")
        self.target._validate("target")
        object.__setattr__(self, "textures", _tuple_of("textures", self.textures, _texture.Texture))
        textures = _texture.validate_textures(self.textures)
        object.__setattr__(self, "nodes", _tuple_of("nodes", self.nodes, Node))
        names = {}
        for i, node in enumerate(self.nodes):
            node._validate(f"nodes[{i}]")
            if node.name in names:
                raise SceneError(f"nodes[{i}].name", f"duplicate node name {node.name!r}")
            names[node.name] = node
        for i, node in enumerate(self.nodes):
            for j, child in enumerate(node.children):
                if child not in names:
                    raise SceneError(f"nodes[{i}].children[{j}]", f"unknown node {child!r}")
        object.__setattr__(self, "passes", _tuple_of("passes", self.passes, Pass))
        if not self.passes:
            raise SceneError("passes", "a scene needs at least one pass")
        for i, p in enumerate(self.passes):
            p._validate(f"passes[{i}]")
            for j, d in enumerate(p.draws):
                self._check_node_path(f"passes[{i}].draws[{j}].node", d.node, names)
                object.__setattr__(d, "stages", _texture.validate_stages(
                    f"passes[{i}].draws[{j}].stages", d.stages, d.mesh, textures))
                advanced.validate_envmap(d, f"passes[{i}].draws[{j}]", textures)
                advanced.validate_program(d, p, f"passes[{i}].draws[{j}]", textures)
                advanced.validate_bump_texture(d, f"passes[{i}].draws[{j}]", textures)
        _fragment.check_buffers(self.target, self.passes)
        if not isinstance(self.meta, dict):
            raise SceneError("meta", "expected an object")
        object.__setattr__(self, "lod_budget", advanced.validate_budget(self.lod_budget))

    @staticmethod
    def _check_node_path(path, node_path, names):
        for k, name in enumerate(node_path):
            if name not in names:
                raise SceneError(f"{path}[{k}]", f"unknown node {name!r}")
            if k and name not in names[node_path[k - 1]].children:
                raise SceneError(f"{path}[{k}]", f"{name!r} is not a child of {node_path[k - 1]!r}")

    # ------------------------------------------------------------ lookups

    def triangle_count(self) -> int:
        return sum(d.mesh.triangle_count for p in self.passes for d in p.draws)

    def texture(self, name: str):
        """The scene texture called `name` (validation guarantees every sampler's exists)."""
        return next(t for t in self.textures if t.name == name)

    def node(self, name: str) -> Node:
        return next(n for n in self.nodes if n.name == name)

    def node_matrices(self, draw: Draw) -> list:
        """The draw's node path as matrices, leaf first, root last (renderers multiply them)."""
        return [self.node(name).matrix for name in reversed(draw.node)]

    # ------------------------------------------------------------ serialisation

    def to_dict(self) -> dict:
        return {"format": FORMAT, **_to_plain(self)}

    def to_json(self, indent: int | None = 1) -> str:
        """JSON text; with an indent, rows of numbers stay on one line so a person can edit it."""
        if indent is None:
            return json.dumps(self.to_dict(), separators=(",", ":"))
        return _readable_json(self.to_dict(), indent)

    def content_hash(self) -> str:
        """sha256 of the canonical JSON, without `meta`: equal scenes hash equal."""
        plain = self.to_dict()
        plain.pop("meta", None)
        canon = json.dumps(plain, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(canon.encode()).hexdigest()

    def __eq__(self, other):
        return isinstance(other, Scene) and self.content_hash() == other.content_hash()

    def __hash__(self):
        return hash(self.content_hash())

    @classmethod
    def from_dict(cls, data: Any) -> "Scene":
        if not isinstance(data, dict):
            raise SceneError("", f"a scene must be a JSON object, got {type(data).__name__}")
        fmt = data.get("format", FORMAT)
        if fmt != FORMAT:
            raise SceneError("format", f"{fmt!r} is not {FORMAT!r}")
        body = {k: v for k, v in data.items() if k != "format"}
        return _from_plain(cls, body, "")

    @classmethod
    def from_json(cls, text: str) -> "Scene":
        _texture.refuse_oversized(text)
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SceneError("", f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}") from None
        return cls.from_dict(data)

    def replace(self, **changes) -> "Scene":
        return replace(self, **changes)


def load_scene(path) -> Scene:
    """Read a scene file; errors are SceneError with the file name in front of the field path."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(str(path), f"cannot read: {exc.strerror if isinstance(exc, OSError) else exc}") from None
    try:
        return Scene.from_json(text)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc.path}" if exc.path else str(path), exc.detail) from None


# ---------------------------------------------------------------- plain <-> dataclass

def _readable_json(value, indent, depth=0) -> str:
    pad, inner = " " * (indent * depth), " " * (indent * (depth + 1))
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {_readable_json(v, indent, depth + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(value, list) and value and not all(isinstance(v, (int, float, str, bool)) or v is None
                                                     for v in value):
        flat_rows = all(isinstance(v, list) and all(not isinstance(x, (list, dict)) for x in v) for v in value)
        if flat_rows and len(value) <= 4 and sum(len(v) for v in value) <= 16:
            return json.dumps(value)          # a 4x4 matrix on one line reads best
        items = [inner + _readable_json(v, indent, depth + 1) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(value)


_NESTED = {  # field name -> (dataclass, is a list)
    "target": (Target, False), "passes": (Pass, True), "nodes": (Node, True),
    "lights": (Light, True), "draws": (Draw, True), "mesh": (Mesh, False),
    "material": (Material, False), "state": (RenderState, False),
    "bump": (advanced.Bump, False), "lod": (advanced.Lod, False), "levels": (Mesh, True),
    "envmap": (advanced.Envmap, False), "program": (advanced.Program, False),
    "fog": (Fog, False), "alpha": (AlphaTest, False), "blend": (Blend, False),
    "stencil": (Stencil, False), "accum": (Accum, True),
    "textures": (_texture.Texture, True), "stages": (_texture.TextureStage, True), "sampler": (_texture.Sampler, False),
}

# Fields added after conformance-scene/1 first shipped: left out of the JSON (and so of the
# content hash) while they hold their default, so older files and hashes stay valid.
_OPTIONAL = {"textures": (), "stages": (), "uvs": None, "uvw": None, **advanced.OPTIONAL}


def _to_plain(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if hasattr(obj, "__dataclass_fields__"):
        return {f.name: _to_plain(getattr(obj, f.name)) for f in fields(obj)
                if not (f.name in _OPTIONAL and _is_default(getattr(obj, f.name), _OPTIONAL[f.name]))}
    if isinstance(obj, (tuple, list)):
        return [_to_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def _is_default(value, default):
    return value is None if default is None else (isinstance(value, tuple) and len(value) == 0)


def _from_plain(cls, data, path):
    if not isinstance(data, dict):
        raise SceneError(path or cls.__name__.lower(), f"expected an object, got {_short(data)}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        where = f"{path}.{unknown[0]}" if path else unknown[0]
        raise SceneError(where, f"unknown field (known: {', '.join(sorted(known))})")
    kwargs = {}
    for name, value in data.items():
        sub = f"{path}.{name}" if path else name
        if name in advanced.OPTIONAL and value is None:
            pass
        elif name in _NESTED and cls is not Scene or (cls is Scene and name in ("target", "passes", "nodes", "textures")):
            kind, many = _NESTED[name]
            if many:
                if not isinstance(value, list):
                    raise SceneError(sub, f"expected a list, got {_short(value)}")
                value = tuple(_from_plain(kind, v, f"{sub}[{i}]") for i, v in enumerate(value))
            else:
                value = _from_plain(kind, value, sub)
        elif name in ("node", "clear", "children", "size", "wrap", "thresholds") and isinstance(value, list):
            value = tuple(value)
        kwargs[name] = value
    if cls is Scene:
        return Scene(**kwargs)
    return cls(**kwargs)

