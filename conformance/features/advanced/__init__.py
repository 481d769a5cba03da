"""The advanced family: bump mapping, environment mapping, the lecture's shader program and
level of detail — one module per § section of the lecture (docs/lecture.md), registered here in
catalogue order. Strategies draw one or two objects, so a shrunk example is one or two
primitives (a bump-mapped patch of two triangles, a level of one triangle).
"""
from __future__ import annotations

from conformance.features import Feature
from conformance.features.advanced import bump, envmap, lod, shader
from conformance.features.policies import GEOMETRY_POLICY, INTERPOLATION_POLICY, LIT_POLICY

FAMILY = "advanced"
MIN_DRAWN_PIXELS = 2

FEATURES = tuple(Feature(id=fid, family=FAMILY, section=section, description=description, policy=policy,
                         directed=directed, strategy=strategy, min_drawn_pixels=MIN_DRAWN_PIXELS)
                 for fid, section, description, policy, directed, strategy in (
    ("bump.map", "Bump mapping",
     "normal perturbed by ∂b/∂u, ∂b/∂v of a height function along the surface tangents",
     LIT_POLICY, bump.directed, bump.strategy),
    ("envmap.sphere", "Environment mapping", "sphere-mapped reflection of the eye-space reflection vector",
     INTERPOLATION_POLICY, envmap.sphere_directed, envmap.sphere_strategy),
    ("envmap.cube", "Environment mapping", "cube-mapped reflection, face selection and orientation (GL §8.13)",
     INTERPOLATION_POLICY, envmap.cube_directed, envmap.cube_strategy),
    ("envmap.bump", "Environment mapping",
     "environment-map bump mapping: sphere-map coordinates offset by a 2×2 matrix times [du, dv]",
     INTERPOLATION_POLICY, envmap.bump_directed, envmap.bump_strategy),
    ("shader.seed_program", "Example program",
     "the lecture's vertex shader (view-space Phong, exponent 8) and pixel shader (texture · diffuse + specular)",
     LIT_POLICY, shader.directed, shader.strategy),
    ("lod.select", "Level of detail",
     "distance/size-driven choice among prepared levels; a global triangle budget",
     GEOMETRY_POLICY, lod.directed, lod.strategy),
))
