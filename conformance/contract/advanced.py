"""The advanced family's scene fields (docs/spec.md, "Bump mapping" and "Level of detail"):
plain data, validated on construction like the rest of the contract, all defaulted so that
scene files written before them still load and hash as they did.

* `Bump` (a draw's `bump`): the draw is a parametric surface S(u, v) (plane, sphere, torus),
  each vertex carrying its (u, v) in `mesh.uvs`; a closed-form height b(u, v) perturbs the shading normal by
  its partial derivatives (the lecture's N' = N − (∂b/∂u·U + ∂b/∂v·V)/|N|).
* `Lod` (a draw's `lod`): coarser prepared levels of the draw's mesh and the rule that picks
  one (distance or projected size against thresholds); `Scene.lod_budget` caps the triangles
  of the whole scene.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import validation as check

ENV_MAPPINGS = ("sphere", "cube")
HEIGHTS = ("sines", "ridges", "texture")  # A·sin(2π fu u)·sin(2π fv v),  A·sin(2π (fu u + fv v)),
                                          # A·(red of the bilinear interpolant of `texture`)
SURFACES = ("plane", "sphere", "torus")
LOD_RULES = ("distance", "size")
MAX_LOD_LEVELS = 8
MAX_FREQUENCY = 16.0
MAX_UV = 16.0
MAX_LOD_BUDGET = 1 << 24
MAX_ENV_SIDE = 256           # environment maps are looked up at level 0; keeps the kernels' inputs small
# Fields left out of a scene's JSON while they hold their default (None), so that every
# scene written before them keeps its text and its content hash (scene._OPTIONAL).
OPTIONAL = {"bump": None, "lod": None, "lod_budget": None, "envmap": None, "program": None}
PROGRAMS = ("seed",)


@dataclass(frozen=True, eq=False)
class Bump:
    """Bump mapping of a parametric surface (docs/spec.md, "Bump mapping").

    The mesh's `uvs` are each vertex's surface parameters; height: the closed-form b(u, v), with
    amplitude A and frequency (fu, fv); surface: which S(u, v) the mesh approximates, with
    size: plane (half-width, half-height), sphere (radius, unused), torus (R, r).
    """
    height: str = "sines"
    amplitude: float = 0.05
    frequency: Any = (2.0, 2.0)
    surface: str = "plane"
    size: Any = (1.0, 1.0)
    texture: Any = None

    def _validate(self, path):
        check.choice(f"{path}.height", self.height, HEIGHTS)
        if (self.height == "texture") != (self.texture is not None):
            raise check.SceneError(f"{path}.texture", "a height texture is named exactly when height is 'texture'")
        check.choice(f"{path}.surface", self.surface, SURFACES)
        object.__setattr__(self, "amplitude", check.number(f"{path}.amplitude", self.amplitude, 0.0, 1.0))
        freq = check.array(f"{path}.frequency", self.frequency, shape=(2,), limit=MAX_FREQUENCY)
        if (freq < 0).any():
            raise check.SceneError(f"{path}.frequency", "components must be >= 0")
        object.__setattr__(self, "frequency", freq)
        size = check.array(f"{path}.size", self.size, shape=(2,), limit=1e3)
        if not (size > 0).all():
            raise check.SceneError(f"{path}.size", "components must be > 0")
        object.__setattr__(self, "size", size)


@dataclass(frozen=True, eq=False)
class Lod:
    """Prepared levels of detail of a draw (docs/spec.md, "Level of detail").

    levels: the coarser meshes, level 1, 2, … (the draw's own mesh is level 0, the finest);
    rule 'distance': level = how many thresholds the distance |c_view| of `center` exceeds;
    rule 'size': level = how many thresholds the projected radius (pixels) falls below.
    thresholds: strictly increasing, one per coarser level; radius: view-space units.
    """
    levels: tuple = ()
    rule: str = "distance"
    thresholds: tuple = ()
    center: Any = (0.0, 0.0, 0.0)
    radius: float = 1.0

    def _validate(self, path, lit: bool, mesh_type):
        """mesh_type: the class of the draw's own mesh (scene.Mesh): each level is one too."""
        levels = check.tuple_of(f"{path}.levels", self.levels, mesh_type)
        if not 1 <= len(levels) <= MAX_LOD_LEVELS:
            raise check.SceneError(f"{path}.levels", f"{len(levels)} levels is outside [1, {MAX_LOD_LEVELS}]")
        for i, m in enumerate(levels):
            m._validate(f"{path}.levels[{i}]")
            if lit and m.normals is None:
                raise check.SceneError(f"{path}.levels[{i}].normals", "required for lit shading")
        object.__setattr__(self, "levels", levels)
        check.choice(f"{path}.rule", self.rule, LOD_RULES)
        raw = check.tuple_of(f"{path}.thresholds", self.thresholds, (int, float))
        th = tuple(check.number(f"{path}.thresholds[{i}]", t, 0.0, 1e12) for i, t in enumerate(raw))
        if len(th) != len(levels):
            raise check.SceneError(f"{path}.thresholds", f"{len(th)} thresholds for {len(levels)} coarser levels")
        if any(b <= a for a, b in zip(th, th[1:])):
            raise check.SceneError(f"{path}.thresholds", f"must increase strictly, got {list(th)}")
        object.__setattr__(self, "thresholds", th)
        object.__setattr__(self, "center", check.array(f"{path}.center", self.center, shape=(3,)))
        object.__setattr__(self, "radius", check.number(f"{path}.radius", self.radius, 0.0, 1e12))


@dataclass(frozen=True, eq=False)
class Envmap:
    """Environment mapping (docs/spec.md, "Environment mapping"): the fragment's colour is
    C · env(R), R the eye-space reflection, looked up in `texture` (a 2d sphere map or a cube
    texture of Scene.textures) with bilinear filtering, clamped to the edge, level 0.

    bump_texture (envmap.bump, sphere maps only): a 2d texture read at mesh.uvs whose red and green
    give (du, dv) = 2·texel − 1; the sphere-map coordinates move by bump_matrix · (du, dv).
    """
    texture: str = ""
    mapping: str = "sphere"
    bump_texture: Any = None
    bump_matrix: Any = ((1.0, 0.0), (0.0, 1.0))

    def _validate(self, path):
        if not isinstance(self.texture, str) or not self.texture:
            raise check.SceneError(f"{path}.texture", "an environment map must name a texture")
        check.choice(f"{path}.mapping", self.mapping, ENV_MAPPINGS)
        if self.bump_texture is not None:
            if not isinstance(self.bump_texture, str) or not self.bump_texture:
                raise check.SceneError(f"{path}.bump_texture", f"expected a texture name, got {check.short(self.bump_texture)}")
            if self.mapping != "sphere":
                raise check.SceneError(f"{path}.bump_texture", "environment-map bump mapping offsets sphere-map coordinates")
        object.__setattr__(self, "bump_matrix", check.array(f"{path}.bump_matrix", self.bump_matrix,
                                                         shape=(2, 2), limit=16.0))


@dataclass(frozen=True, eq=False)
class Program:
    """A shader program in place of the fixed-function shading (docs/spec.md, "The lecture's
    program"): `seed` is the lecture's example — per-vertex view-space Phong with exponent 8,
    then texture(uv) · diffuse + specular per pixel, `texture` sampled trilinearly."""
    name: str = "seed"
    texture: str = ""

    def _validate(self, path):
        check.choice(f"{path}.name", self.name, PROGRAMS)
        if not isinstance(self.texture, str) or not self.texture:
            raise check.SceneError(f"{path}.texture", "the program samples a texture: name one")


def validate_program(draw, pas, path: str, textures: dict) -> None:
    """A draw's program against the scene's textures and its pass's lights."""
    if draw.program is None:
        return
    tex = textures.get(draw.program.texture)
    if tex is None or tex.kind != "2d" or tex.procedural:
        raise check.SceneError(f"{path}.program.texture", f"{draw.program.texture!r} is not a 2d texture with texels "
                           f"(textures: {', '.join(sorted(textures)) or 'none defined'})")
    if max(tex.size) > MAX_ENV_SIDE:
        raise check.SceneError(f"{path}.program.texture", f"texture larger than {MAX_ENV_SIDE} texels")
    if not pas.lights or pas.lights[0].type != "directional":
        raise check.SceneError(f"{path}.program", "the lecture's program lights by the pass's first light, "
                           "which must be directional")


def validate_bump_texture(draw, path: str, textures: dict) -> None:
    """A bump map's height texture against the scene's textures."""
    if draw.bump is None or draw.bump.texture is None:
        return
    tex = textures.get(draw.bump.texture)
    if tex is None or tex.kind != "2d" or tex.procedural or max(tex.size) > MAX_ENV_SIDE:
        raise check.SceneError(f"{path}.bump.texture", f"{draw.bump.texture!r} is not a 2d texture with texels of at "
                           f"most {MAX_ENV_SIDE} per side (textures: {', '.join(sorted(textures)) or 'none defined'})")


def validate_envmap(draw, path: str, textures: dict) -> None:
    """A draw's envmap against the scene's textures (called once those are known)."""
    if draw.envmap is None:
        return
    env = draw.envmap
    want = "2d" if env.mapping == "sphere" else "cube"
    for field_name, name, kind in (("texture", env.texture, want), ("bump_texture", env.bump_texture, "2d")):
        if name is None:
            continue
        tex = textures.get(name)
        if tex is None:
            raise check.SceneError(f"{path}.envmap.{field_name}", f"unknown texture {name!r} "
                               f"(textures: {', '.join(sorted(textures)) or 'none defined'})")
        if tex.kind != kind or tex.procedural:
            raise check.SceneError(f"{path}.envmap.{field_name}", f"texture {name!r} is not a {kind} texture with texels")
        if max(tex.size) > MAX_ENV_SIDE:
            raise check.SceneError(f"{path}.envmap.{field_name}", f"texture {name!r} is larger than {MAX_ENV_SIDE} texels")


def validate_draw(draw, path: str) -> None:
    """The advanced fields of one draw: their own checks and how they combine with the rest."""
    if draw.bump is not None:
        if not isinstance(draw.bump, Bump):
            raise check.SceneError(f"{path}.bump", f"expected a bump object, got {check.short(draw.bump)}")
        if draw.shading != "phong":
            raise check.SceneError(f"{path}.bump", f"needs 'phong' shading (per-sample normals), got {draw.shading!r}")
        if draw.mesh.uvs is None:
            raise check.SceneError(f"{path}.mesh.uvs", "required for a bump map: the (u, v) of each vertex")
        if np.abs(draw.mesh.uvs).max(initial=0.0) > MAX_UV:
            raise check.SceneError(f"{path}.mesh.uvs", f"a bump map's (u, v) must lie within ±{MAX_UV:g}")
        draw.bump._validate(f"{path}.bump")
    if draw.lod is not None:
        if not isinstance(draw.lod, Lod):
            raise check.SceneError(f"{path}.lod", f"expected a lod object, got {check.short(draw.lod)}")
        if draw.bump is not None:
            raise check.SceneError(f"{path}.lod", "a draw has levels of detail or a bump map, not both")
        draw.lod._validate(f"{path}.lod", draw.shading != "unlit", type(draw.mesh))
        _check_level_coords(draw, path)
    if draw.program is not None:
        if not isinstance(draw.program, Program):
            raise check.SceneError(f"{path}.program", f"expected a program object, got {check.short(draw.program)}")
        draw.program._validate(f"{path}.program")
        if draw.shading != "gouraud":
            raise check.SceneError(f"{path}.program", f"the lecture's program lights vertices: needs 'gouraud' "
                               f"shading, got {draw.shading!r}")
        if draw.mesh.uvs is None:
            raise check.SceneError(f"{path}.mesh.uvs", "required by the program's texture lookup")
        if draw.bump is not None or draw.lod is not None or draw.envmap is not None or draw.stages:
            raise check.SceneError(f"{path}.program", "a programmed draw has no bump map, levels, environment map "
                               "or texture stages")
    if draw.envmap is not None:
        if not isinstance(draw.envmap, Envmap):
            raise check.SceneError(f"{path}.envmap", f"expected an envmap object, got {check.short(draw.envmap)}")
        if draw.shading != "phong":
            raise check.SceneError(f"{path}.envmap", f"needs 'phong' shading (per-sample normals), got {draw.shading!r}")
        if draw.bump is not None or draw.lod is not None or draw.stages:
            raise check.SceneError(f"{path}.envmap", "an environment-mapped draw has no bump map, levels or texture stages")
        draw.envmap._validate(f"{path}.envmap")
        if draw.envmap.bump_texture is not None and draw.mesh.uvs is None:
            raise check.SceneError(f"{path}.mesh.uvs", "required for environment-map bump mapping")


def _check_level_coords(draw, path: str) -> None:
    """Every level of a textured draw carries the coordinates its texture stages read (a level is
    drawn in place of the mesh, with the draw's stages)."""
    for k, stage in enumerate(draw.stages):
        name = {"uv": "uvs", "uvw": "uvw"}.get(getattr(stage, "coords", None))
        for i, level in enumerate(draw.lod.levels if name else ()):
            if getattr(level, name) is None:
                raise check.SceneError(f"{path}.lod.levels[{i}].{name}",
                                       f"required by stages[{k}] (coords {stage.coords!r})")


def validate_budget(value) -> Any:
    """Scene.lod_budget: None (no budget) or a triangle count."""
    if value is None:
        return None
    return check.integer("lod_budget", value, 0, MAX_LOD_BUDGET)

