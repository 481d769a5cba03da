"""The fragment family: per-pixel operations and multipass — fog, the alpha test, blending,
the stencil buffer, planar shadows, supersampling and the accumulation buffer — one module per
§ section of the lecture (docs/lecture.md), registered here in catalogue order.

Scenes are small (a backdrop and one to four surfaces per pass); strategies shrink to one or
two primitives per pass. Multipass scenes say per pass which buffers are cleared and which are
kept, and the accumulation ops after each pass (docs/spec.md, "Per-fragment operations").
"""
from __future__ import annotations

from conformance.features import Feature
from conformance.features.fragment import accum, alpha, antialias, fog, shadows, stencil, transparency
from conformance.features.policies import FOG_POLICY, FRAGMENT_POLICY

FAMILY = "fragment"
MIN_DRAWN_PIXELS = 2

# id, § section(s), what it tests, policy, directed cases, strategy
FEATURES = tuple(Feature(id=fid, family=FAMILY, section=section, description=description, policy=policy,
                         directed=directed, strategy=strategy, min_drawn_pixels=MIN_DRAWN_PIXELS)
                 for fid, section, description, policy, directed, strategy in (
    ("fog.linear", "Fog", "linear fog factor from the eye distance |z_view|, clamped; alpha not fogged",
     FOG_POLICY, fog.linear_directed, fog.linear_strategy),
    ("fog.exp", "Fog", "exponential fog e^(−D·z) and exp² e^(−(D·z)²)",
     FOG_POLICY, fog.exp_directed, fog.exp_strategy),
    ("alpha.test", "Programmable pipeline figure", "alpha compare functions against the reference value, before the depth test",
     FRAGMENT_POLICY, alpha.alpha_directed, alpha.alpha_strategy),
    ("blend.alpha", "Transparency", "straight-alpha blending with OpenGL's factors and equations, RGBA8 and float targets",
     FRAGMENT_POLICY, transparency.alpha_directed, transparency.alpha_strategy),
    ("blend.premultiplied", "Transparency", "premultiplied [Rα, Gα, Bα, α] colour with (ONE, ONE_MINUS_SRC_ALPHA)",
     FRAGMENT_POLICY, transparency.premultiplied_directed, transparency.premultiplied_strategy),
    ("blend.sorted", "Transparency", "semi-transparent faces sorted back to front (and what unsorted order draws)",
     FRAGMENT_POLICY, transparency.sorted_directed, transparency.sorted_strategy),
    ("stencil.ops", "Stencils",
     "stencil functions, every operation (saturating and wrapping), read and write masks, clears, kept between passes",
     FRAGMENT_POLICY, stencil.ops_directed, stencil.ops_strategy),
    ("shadow.planar", "Cast shadows",
     "the lecture's two-pass planar shadow with the stencil, point and directional light, opaque and semi-transparent",
     FRAGMENT_POLICY, shadows.planar_directed, shadows.planar_strategy),
    ("aa.supersample", "Anti-aliasing", "k×k ordered-grid supersampling and its box resolve",
     FRAGMENT_POLICY, antialias.supersample_directed, antialias.supersample_strategy),
    ("accum.buffer", "Multipass, Accumulation buffer", "weighted accumulation of passes (accum, load, mult, add, return)",
     FRAGMENT_POLICY, accum.buffer_directed, accum.buffer_strategy),
    ("accum.motion_blur", "Accumulation buffer", "a moving object drawn at several instants and averaged",
     FRAGMENT_POLICY, accum.motion_blur_directed, accum.motion_blur_strategy),
    ("accum.depth_of_field", "Accumulation buffer", "jittered views around a focal plane, averaged",
     FRAGMENT_POLICY, accum.depth_of_field_directed, accum.depth_of_field_strategy),
))
