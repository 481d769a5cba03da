"""Planted bugs: the glfixed backend with one fixed-function call changed, to prove the suite
catches a wrong setting of GL state as surely as a wrong shader (tests/test_glfixed_backend.py).

| variant | the one change | fails |
|---|---|---|
| `DirectionalLightAsPoint` | a directional light's GL_POSITION gets w = 1: GL places a point light at −direction | shade.gouraud, shade.flat (directional lights) |
| `LinearFogAsExp` | glFogi(GL_FOG_MODE) gets GL_EXP for linear fog | fog.linear (fog.exp passes) |
| `DecalAsModulate` | glTexEnvi(GL_TEXTURE_ENV_MODE) gets GL_MODULATE for decal | texture.combine |
| `FirstProvokingVertex` | glProvokingVertex(GL_FIRST_VERTEX_CONVENTION) | shade.flat's provoking-vertex cases (k_s = 0) |
"""
from __future__ import annotations

from OpenGL import GL

from . import fragment, textures
from .backend import GlfixedBackend


class DirectionalLightAsPoint(GlfixedBackend):
    DIRECTIONAL_W = 1.0
    PLANTED = "directional lights placed with w = 1"


class LinearFogAsExp(GlfixedBackend):
    FOG_MODES = {**fragment.FOG_MODE, "linear": GL.GL_EXP}
    PLANTED = "linear fog drawn as GL_EXP"


class DecalAsModulate(GlfixedBackend):
    TEX_ENV = {**textures.TEX_ENV, "decal": GL.GL_MODULATE}
    PLANTED = "decal drawn as GL_MODULATE"


class FirstProvokingVertex(GlfixedBackend):
    PROVOKING = GL.GL_FIRST_VERTEX_CONVENTION
    PLANTED = "flat shading from the first vertex"
