"""The composition family: every family meets every other in one draw and across passes, in the
spec's one order (docs/spec.md, "Per-fragment operations and multipass": shading → texture stages
→ alpha test → stencil test → depth test → stencil op and depth write → fog → blend → colour
write; supersampling and the accumulation buffer around it) — one module per § section of the
lecture (docs/lecture.md), registered here in catalogue order.

    pipeline.py      §Pipeline: compose.textured_fog, compose.pipeline (every family's state at once)
    shading.py       §Shading × §Textures: compose.lit_texture
    transparency.py  §Transparency, §Programmable pipeline figure: compose.alpha_cutout, compose.textured_blend
    shadows.py       §Cast shadows: compose.shadow_on_texture
    multipass.py     §Accumulation buffer, §Anti-aliasing: compose.multipass_textured
    tricks.py        §Bump mapping, §Environment mapping, §Example program, §Level of detail: compose.shading_tricks
    scenes.py        the family's textures, surfaces and one strategy per family's state

Strategies shrink to one pass of at most two triangles with 2×2 textures (the two-pass ones —
shadows, motion blur — to at most two triangles per pass); every drawn scene has a draw that
combines the texture family's state with another family's.
"""
from __future__ import annotations

from conformance.features import Feature
from conformance.features.compose import multipass, pipeline, shading, shadows, transparency, tricks
from conformance.features.policies import COMPOSE_POLICY

FAMILY = "compose"
MIN_DRAWN_PIXELS = 2

# id, § section(s), what it tests, directed cases, strategy
FEATURES = tuple(Feature(id=fid, family=FAMILY, section=section, description=description, policy=COMPOSE_POLICY,
                         directed=directed, strategy=strategy, min_drawn_pixels=MIN_DRAWN_PIXELS)
                 for fid, section, description, directed, strategy in (
    ("compose.textured_fog", "Pipeline, Fog",
     "texture stages then fog: fog reads the textured (and lit) colour, light map × base on a fogged floor",
     pipeline.textured_fog_directed, pipeline.textured_fog_strategy),
    ("compose.lit_texture", "Shading, Textures",
     "stages combine with the lit colour, each result clamped before the next: decals, light maps, add",
     shading.directed, shading.strategy),
    ("compose.alpha_cutout", "Programmable pipeline figure, Textures",
     "the alpha test reads the textured alpha (foliage), before depth, unchanged by fog",
     transparency.cutout_directed, transparency.cutout_strategy),
    ("compose.textured_blend", "Transparency, Textures",
     "blending reads the textured and fogged colour and alpha: windows in front of a fogged scene",
     transparency.blend_directed, transparency.blend_strategy),
    ("compose.shadow_on_texture", "Cast shadows, Textures",
     "the two-pass planar stencil shadow on a textured, lit floor, opaque and semi-transparent",
     shadows.directed, shadows.strategy),
    ("compose.multipass_textured", "Accumulation buffer, Anti-aliasing, Textures",
     "textured objects in motion blur and depth of field; supersampled textured scenes",
     multipass.directed, multipass.strategy),
    ("compose.shading_tricks", "Bump mapping, Environment mapping, Example program, Level of detail, Fog",
     "bump + texture + fog, environment map + blend, the program minifying its texture, textured levels of detail",
     tricks.directed, tricks.strategy),
    ("compose.pipeline", "Pipeline",
     "one strategy drawing the state of every family into one draw and across passes",
     pipeline.pipeline_directed, pipeline.pipeline_strategy),
))
