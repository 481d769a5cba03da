"""The texture part of the Scene contract: textures, samplers and the stages that apply them.

Plain data, validated on construction like the rest of the scene (docs/spec.md, "Texturing").

- ``Texture``: a named image — ``2d`` (texels ``(h, w, 4)``), ``3d`` (``(d, h, w, 4)``) or
  ``cube`` (``(6, s, s, 4)``, faces +x −x +y −y +z −z) — in ``rgba8`` (integers 0..255) or
  ``rgba32f`` (finite floats); ``texels[j][i]`` is the texel whose centre is
  ``((i + ½)/w, (j + ½)/h)``, so row 0 lies at v = 0. ``mipmaps`` is ``"none"``, ``"auto"`` (every
  renderer box-reduces the chain itself) or the given levels 1..n, each halving every axis
  (``max(1, n // 2)``). A texture with a ``pattern`` (``checker``, ``sine``, ``rings``) has no
  texels: it is procedural, evaluated per pixel from its coordinates (``frequency`` per axis,
  between ``colors[0]`` and ``colors[1]``).
- ``Sampler``: which texture, min/mag/mip filters, wrap per axis (s, t, r), the largest
  anisotropy, and the ``footprint`` method: ``mip`` (mipmaps, anisotropic when max_anisotropy > 1),
  ``ripmap`` (levels reduced separately per axis from level 0 by every renderer; mip_filter then
  picks or blends ripmap levels) or ``sat`` (summed-area table of level 0; filters unused).
- ``TextureStage``: a sampler, the coordinate source (``uv``/``uvw`` from the mesh, ``object``/
  ``eye`` position for solid textures) moved by ``transform`` (row vector, like every matrix
  here), and how the texel combines with the colour so far (``modulate``, ``add``, ``decal``,
  ``replace``). A draw's stages apply in order: base × detail and light maps are two stages.

Sizes are checked before texel arrays are built, so a hostile file declaring 10⁹ texels is
refused without allocating them.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .validation import IDENTITY, SceneError, array, choice, integer, number, tuple_of

TEXTURE_KINDS = ("2d", "3d", "cube")
TEXEL_FORMATS = ("rgba8", "rgba32f")
MIPMAP_MODES = ("none", "auto")
PATTERNS = ("none", "checker", "sine", "rings")
FILTERS = ("nearest", "linear")
MIP_FILTERS = ("none", "nearest", "linear")
WRAPS = ("repeat", "clamp", "mirror")
FOOTPRINTS = ("mip", "ripmap", "sat")
COORD_SOURCES = ("uv", "uvw", "object", "eye")
COMBINE_OPS = ("modulate", "add", "decal", "replace")

MAX_TEXTURE_SIDE = 4096          # GL_MAX_TEXTURE_SIZE of the drivers we test is at least this
MAX_TEXELS = 1 << 22             # per texture, all faces and slices: 64 MiB as float32 RGBA
MAX_ANISOTROPY = 16.0            # EXT_texture_filter_anisotropic's common maximum
MAX_TEXTURES = 16
MAX_STAGES = 4                   # GL 1.3 guarantees 2 units; every driver we test has 8 or more
FLOAT_TEXEL_LIMIT = 65504.0      # largest half float: any float texel beyond it is a typo


def _dims(kind):
    return 3 if kind == "3d" else 2


# A scene text longer than this is scanned for texture sizes over the limits before it is parsed:
# parsing a 300 MB file of texels takes seconds, only for Texture._validate to refuse its size.
PRESCAN_CHARS = 1 << 20
_SIZE = re.compile(r'"size"\s*:\s*\[\s*(\d+)\s*,\s*(\d+)\s*(?:,\s*(\d+)\s*)?\]')


def refuse_oversized(text: str) -> None:
    """SceneError for a long scene text that declares a texture `size` over MAX_TEXTURE_SIDE or
    MAX_TEXELS (cube faces aside: _validate counts them), before any texel is parsed."""
    if len(text) <= PRESCAN_CHARS:
        return
    for match in _SIZE.finditer(text):
        sides = [int(v) for v in match.groups() if v is not None]
        where = f"the size {sides} at character {match.start()}"
        if max(sides) > MAX_TEXTURE_SIDE:
            raise SceneError("textures", f"{where}: {max(sides)} is outside [1, {MAX_TEXTURE_SIDE}] "
                             f"(refused before parsing the texels)")
        if int(np.prod(sides)) > MAX_TEXELS:
            raise SceneError("textures", f"{where}: {int(np.prod(sides))} texels exceeds {MAX_TEXELS} "
                             f"(refused before parsing the texels)")


def mip_sizes(size) -> list:
    """Sizes of the full chain from `size` down to all ones: each axis halves, floor, at least 1."""
    size = tuple(int(s) for s in size)
    chain = [size]
    while any(s > 1 for s in chain[-1]):
        chain.append(tuple(max(1, s // 2) for s in chain[-1]))
    return chain


def texel_shape(kind, size) -> tuple:
    """The array shape of one level of `size` (w, h[, d]) for a texture of `kind`."""
    if kind == "3d":
        w, h, d = size
        return (d, h, w, 4)
    w, h = size
    return (6, h, w, 4) if kind == "cube" else (h, w, 4)


@dataclass(frozen=True, eq=False)
class Texture:
    """A named texture (see the module docstring for the layout of `texels`)."""
    name: str = ""
    kind: str = "2d"
    size: Any = (1, 1)
    format: str = "rgba8"
    texels: Any = None
    mipmaps: Any = "none"
    pattern: str = "none"
    frequency: Any = (1.0, 1.0, 1.0)
    colors: Any = ((0.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0))

    def _validate(self, path):
        s = object.__setattr__
        if not isinstance(self.name, str) or not self.name:
            raise SceneError(f"{path}.name", "a texture needs a non-empty name")
        choice(f"{path}.kind", self.kind, TEXTURE_KINDS)
        choice(f"{path}.format", self.format, TEXEL_FORMATS)
        choice(f"{path}.pattern", self.pattern, PATTERNS)
        dims = _dims(self.kind)
        size = tuple_of(f"{path}.size", self.size, (int, np.integer, float))
        if len(size) != dims:
            raise SceneError(f"{path}.size", f"a {self.kind} texture needs {dims} sizes, got {len(size)}")
        size = tuple(integer(f"{path}.size[{i}]", v, 1, MAX_TEXTURE_SIDE) for i, v in enumerate(size))
        if self.kind == "cube" and size[0] != size[1]:
            raise SceneError(f"{path}.size", f"cube faces must be square, got {size[0]}x{size[1]}")
        count = int(np.prod(size)) * (6 if self.kind == "cube" else 1)
        if count > MAX_TEXELS:
            raise SceneError(f"{path}.size", f"{count} texels exceeds {MAX_TEXELS}")
        s(self, "size", size)
        s(self, "frequency", array(f"{path}.frequency", self.frequency, shape=(3,), limit=1e4))
        s(self, "colors", array(f"{path}.colors", self.colors, shape=(2, 4)))
        if (self.colors < 0).any() or (self.colors > 1).any():
            raise SceneError(f"{path}.colors", "components must lie in [0, 1]")
        if self.pattern != "none":
            if self.kind == "cube":
                raise SceneError(f"{path}.pattern", "a cube texture cannot be procedural")
            if self.texels is not None:
                raise SceneError(f"{path}.texels", f"a procedural ({self.pattern}) texture has no texels")
            if not (isinstance(self.mipmaps, str) and self.mipmaps == "none"):
                raise SceneError(f"{path}.mipmaps", "a procedural texture has no mipmaps")
            return
        if self.texels is None:
            raise SceneError(f"{path}.texels", "required unless the texture has a pattern")
        s(self, "texels", self._level(f"{path}.texels", self.texels, size))
        if isinstance(self.mipmaps, str):
            choice(f"{path}.mipmaps", self.mipmaps, MIPMAP_MODES)
            return
        levels = tuple_of(f"{path}.mipmaps", self.mipmaps, object)
        chain = mip_sizes(size)
        if len(levels) > len(chain) - 1:
            raise SceneError(f"{path}.mipmaps", f"{len(levels)} levels given, a {size} chain has {len(chain) - 1}")
        s(self, "mipmaps", tuple(self._level(f"{path}.mipmaps[{i}]", level, chain[i + 1])
                                 for i, level in enumerate(levels)))

    def _level(self, path, value, size):
        shape = texel_shape(self.kind, size)
        if not isinstance(value, np.ndarray):
            declared = np.shape(value) if _regular(value) else None
            if declared != shape:
                why = " (each level halves every axis)" if ".mipmaps" in path else ""
                raise SceneError(path, f"expected texels of shape {shape} for size {size}{why}, "
                                 f"got {declared or 'a ragged list'}")
        if self.format == "rgba8":
            arr = array(path, value, shape=shape, finite=False)
            if not np.array_equal(arr, np.round(arr)) or (arr < 0).any() or (arr > 255).any():
                raise SceneError(path, "rgba8 texels must be integers in [0, 255]")
            arr = arr.astype(np.uint8)
        else:
            arr = array(path, value, shape=shape, limit=FLOAT_TEXEL_LIMIT).astype(np.float32)
        arr.setflags(write=False)
        return arr

    # ------------------------------------------------------------ views renderers use

    @property
    def procedural(self) -> bool:
        return self.pattern != "none"

    def base(self) -> np.ndarray:
        """Level 0 as float64 in [0, 1] for rgba8 (value / 255), as stored for rgba32f."""
        return _as_float(self.texels, self.format)

    def given_levels(self) -> list:
        """Level 0 and the given levels 1..n as float64 (empty chain beyond level 0 if not given)."""
        extra = () if isinstance(self.mipmaps, str) else self.mipmaps
        return [self.base()] + [_as_float(level, self.format) for level in extra]


def _regular(value) -> bool:
    try:
        np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        return False
    return True


def _as_float(arr, fmt):
    return arr.astype(np.float64) / 255.0 if fmt == "rgba8" else arr.astype(np.float64)


@dataclass(frozen=True, eq=False)
class Sampler:
    """How a texture is read: filters, wrap per axis (s, t, r), anisotropy and footprint method."""
    texture: str = ""
    min_filter: str = "linear"
    mag_filter: str = "linear"
    mip_filter: str = "none"
    wrap: Any = ("repeat", "repeat", "repeat")
    max_anisotropy: float = 1.0
    footprint: str = "mip"

    def _validate(self, path):
        if not isinstance(self.texture, str) or not self.texture:
            raise SceneError(f"{path}.texture", "a sampler must name a texture")
        choice(f"{path}.min_filter", self.min_filter, FILTERS)
        choice(f"{path}.mag_filter", self.mag_filter, FILTERS)
        choice(f"{path}.mip_filter", self.mip_filter, MIP_FILTERS)
        wrap = tuple_of(f"{path}.wrap", self.wrap, str)
        if len(wrap) != 3:
            raise SceneError(f"{path}.wrap", f"expected 3 wrap modes (s, t, r), got {len(wrap)}")
        for i, mode in enumerate(wrap):
            choice(f"{path}.wrap[{i}]", mode, WRAPS)
        object.__setattr__(self, "wrap", wrap)
        object.__setattr__(self, "max_anisotropy",
                           number(f"{path}.max_anisotropy", self.max_anisotropy, 1.0, MAX_ANISOTROPY))
        choice(f"{path}.footprint", self.footprint, FOOTPRINTS)


@dataclass(frozen=True, eq=False)
class TextureStage:
    """One texture applied to a draw: sampler, coordinate source and transform, combine op."""
    sampler: Sampler = field(default_factory=Sampler)
    coords: str = "uv"
    transform: Any = IDENTITY
    combine: str = "modulate"

    def _validate(self, path, mesh, textures):
        if not isinstance(self.sampler, Sampler):
            raise SceneError(f"{path}.sampler", "expected a sampler")
        self.sampler._validate(f"{path}.sampler")
        choice(f"{path}.coords", self.coords, COORD_SOURCES)
        object.__setattr__(self, "transform", array(f"{path}.transform", self.transform, shape=(4, 4)))
        choice(f"{path}.combine", self.combine, COMBINE_OPS)
        texture = textures.get(self.sampler.texture)
        if texture is None:
            known = ", ".join(sorted(textures)) or "none defined"
            raise SceneError(f"{path}.sampler.texture", f"unknown texture {self.sampler.texture!r} (textures: {known})")
        if self.coords == "uv" and mesh.uvs is None:
            raise SceneError(f"{path}.coords", "'uv' needs mesh.uvs")
        if self.coords == "uvw" and mesh.uvw is None:
            raise SceneError(f"{path}.coords", "'uvw' needs mesh.uvw")
        if self.coords in ("object", "eye") and mesh.positions.shape[1] != 3:
            raise SceneError(f"{path}.coords", f"{self.coords!r} positions need (N, 3) mesh positions")
        if self.coords == "uv" and texture.kind != "2d":
            raise SceneError(f"{path}.coords", f"a {texture.kind} texture needs 3 coordinates, not 'uv'")
        needs_mips = self.sampler.mip_filter != "none" or self.sampler.footprint != "mip"
        if needs_mips and texture.procedural:
            raise SceneError(f"{path}.sampler", "a procedural texture is evaluated, not filtered: "
                             "use mip_filter 'none' and footprint 'mip'")
        if self.sampler.mip_filter != "none" and self.sampler.footprint == "mip" and texture.mipmaps == "none":
            raise SceneError(f"{path}.sampler.mip_filter", f"texture {texture.name!r} has no mipmaps")
        if self.sampler.footprint != "mip" and texture.kind != "2d":
            raise SceneError(f"{path}.sampler.footprint", f"{self.sampler.footprint} needs a 2d texture")
        wrap = self.sampler.wrap
        if self.sampler.footprint == "sat" and (wrap[0] == "clamp") != (wrap[1] == "clamp"):
            raise SceneError(f"{path}.sampler.wrap", "a summed-area table clamps both s and t or neither")

    def coord_count(self) -> int:
        """2 for uv, 3 otherwise (before the transform; renderers keep what the texture needs)."""
        return 2 if self.coords == "uv" else 3


def validate_mesh_coords(path, mesh):
    """Check mesh.uvs (N, 2) and mesh.uvw (N, 3) against the vertex count; returns the arrays."""
    n = mesh.positions.shape[0]
    out = {}
    for name, width in (("uvs", 2), ("uvw", 3)):
        value = getattr(mesh, name)
        if value is None:
            out[name] = None
            continue
        arr = array(f"{path}.{name}", value, shape=(None, width), limit=1e6)
        if arr.shape[0] != n:
            raise SceneError(f"{path}.{name}", f"{arr.shape[0]} rows for {n} vertices")
        out[name] = arr
    return out


def validate_textures(textures) -> dict:
    """Validate the scene's texture list; returns name -> Texture."""
    items = tuple_of("textures", textures, Texture)
    if len(items) > MAX_TEXTURES:
        raise SceneError("textures", f"{len(items)} textures exceeds {MAX_TEXTURES}")
    named = {}
    for i, texture in enumerate(items):
        texture._validate(f"textures[{i}]")
        if texture.name in named:
            raise SceneError(f"textures[{i}].name", f"duplicate texture name {texture.name!r}")
        named[texture.name] = texture
    return named


def validate_stages(path, stages, mesh, textures):
    """Validate a draw's texture stages against its mesh and the scene's textures."""
    items = tuple_of(path, stages, TextureStage)
    if len(items) > MAX_STAGES:
        raise SceneError(path, f"{len(items)} stages exceeds {MAX_STAGES}")
    for i, stage in enumerate(items):
        stage._validate(f"{path}[{i}]", mesh, textures)
    return items


__all__ = [
    "Texture", "Sampler", "TextureStage", "mip_sizes", "texel_shape",
    "TEXTURE_KINDS", "TEXEL_FORMATS", "MIPMAP_MODES", "PATTERNS", "FILTERS", "MIP_FILTERS",
    "WRAPS", "FOOTPRINTS", "COORD_SOURCES", "COMBINE_OPS", "MAX_TEXELS", "MAX_ANISOTROPY",
]
