"""The texture family: mapping, filtering and combination (docs/spec.md, "Texturing"), one module
per § section of the lecture, registered here in catalogue order.

    textures.py   §Textures: nearest, bilinear, wrap, volume, procedural, combine
    filtering.py  §Texture filtering: mipmap, anisotropic, ripmap, sat
    scenes.py     the family's textures, surfaces and strategy pieces

Every strategy shrinks to one textured triangle with a small texture of few distinct texels.
"""
from __future__ import annotations

from conformance.features import Feature
from conformance.features.policies import TEXTURE_POLICY
from conformance.features.texture import filtering, textures

FAMILY = "texture"

# as the core family: a generated example must draw something to say something
MIN_DRAWN_PIXELS = 2

# id, § section, what it tests, policy, directed cases, strategy
FEATURES = tuple(Feature(id=fid, family=FAMILY, section=section, description=description, policy=TEXTURE_POLICY,
                         directed=directed, strategy=strategy, min_drawn_pixels=MIN_DRAWN_PIXELS)
                 for fid, section, description, directed, strategy in (
    ("texture.nearest", "Textures", "nearest texel, texel-centre conventions",
     textures.nearest_directed, textures.nearest_strategy),
    ("texture.bilinear", "Textures", "bilinear interpolation between texels",
     textures.bilinear_directed, textures.bilinear_strategy),
    ("texture.wrap", "Textures", "repeat, clamp to edge, mirrored repeat",
     textures.wrap_directed, textures.wrap_strategy),
    ("texture.mipmap", "Texture filtering",
     "box-reduced levels, level selection, nearest/linear between levels (trilinear)",
     filtering.mipmap_directed, filtering.mipmap_strategy),
    ("texture.anisotropic", "Texture filtering",
     "footprint's shorter axis picks the level; samples along the longer axis; max anisotropy 1–16",
     filtering.anisotropic_directed, filtering.anisotropic_strategy),
    ("texture.ripmap", "Texture filtering", "anisotropically pre-reduced levels",
     filtering.ripmap_directed, filtering.ripmap_strategy),
    ("texture.sat", "Texture filtering", "summed-area-table filtering of the footprint rectangle",
     filtering.sat_directed, filtering.sat_strategy),
    ("texture.volume", "Textures", "3D textures, trilinear in (u, v, w); solid textures from position",
     textures.volume_directed, textures.volume_strategy),
    ("texture.procedural", "Textures", "a texture computed per pixel from its coordinates",
     textures.procedural_directed, textures.procedural_strategy),
    ("texture.combine", "Textures",
     "several textures per pixel: base × detail, light map, add/modulate/decal/replace",
     textures.combine_directed, textures.combine_strategy),
))
