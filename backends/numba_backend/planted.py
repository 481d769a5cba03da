"""Planted-bug variants of the numba backend: each differs from NumbaBackend in exactly one
respect, the bug it names (BUG, one of bugs.BUGS: one bit of the same compiled kernels). They
exist to prove that the suite detects bugs (detection power: tests/test_planted.py).
`NumbaBackend(bug=NAME)` is the same variant without a class.
"""
from __future__ import annotations

from .backend import NumbaBackend


class BottomRightFill(NumbaBackend):
    """Samples exactly on an edge follow the bottom-right rule instead of top-left."""
    name = "planted-bottom-right"

    BUG = "bottom-right-fill"


class EdgeCracks(NumbaBackend):
    """No sample exactly on an edge is covered: a crack along every shared edge through pixel centres
    (violates OpenGL: exactly one of the two triangles must produce such a sample)."""
    name = "planted-edge-cracks"

    BUG = "edge-cracks"


class EdgeDoubleHits(NumbaBackend):
    """Every sample exactly on an edge is covered: both triangles of a shared edge draw it
    (violates OpenGL: exactly one of them must)."""
    name = "planted-edge-double-hits"

    BUG = "edge-double-hits"


class FirstProvokingVertex(NumbaBackend):
    """Flat shading takes the first vertex of each triangle instead of the last (OpenGL's default
    provoking vertex, GL_LAST_VERTEX_CONVENTION)."""
    name = "planted-first-provoking-vertex"

    BUG = "first-provoking-vertex"


class AffineInterpolation(NumbaBackend):
    """Attributes interpolated linearly in screen space instead of perspective-correctly."""
    name = "planted-affine-interpolation"

    BUG = "affine-interpolation"


class TransposedMatrices(NumbaBackend):
    """Every matrix (model, nodes, view, projection) used transposed: column-vector confusion."""
    name = "planted-transposed-matrices"

    BUG = "transposed-matrices"


class DepthFuncOffByOne(NumbaBackend):
    """less acts as lequal, lequal as less, greater as gequal, gequal as greater."""
    name = "planted-depth-func-off-by-one"

    BUG = "depth-func-off-by-one"


class NoPhongRenormalize(NumbaBackend):
    """Phong shading uses the interpolated normal without renormalising it."""
    name = "planted-no-phong-renormalize"

    BUG = "no-phong-renormalize"


class TruncatedColor(NumbaBackend):
    """RGBA8 output by floor(c·255) instead of round(c·255): one step dark on about half the pixels."""
    name = "planted-truncated-color"

    BUG = "truncated-color"


class ModelViewNormals(NumbaBackend):
    """Normals transformed by the model-view matrix itself, not its inverse transpose."""
    name = "planted-modelview-normals"

    BUG = "modelview-normals"


class PerspectiveDepth(NumbaBackend):
    """z/w interpolated perspective-correctly (like an attribute) instead of linearly in window space."""
    name = "planted-perspective-depth"

    BUG = "perspective-depth"


class CoverageEpsilon(NumbaBackend):
    """Samples up to 1/64 pixel outside an edge count as covered (a rasterizer's sloppy edge test)."""
    name = "planted-coverage-epsilon"

    BUG = "coverage-epsilon"


class UngatedSpecular(NumbaBackend):
    """The specular term is not switched off where N·L ≤ 0 (the lecture's sample shader)."""
    name = "planted-ungated-specular"

    BUG = "ungated-specular"


class SpecularTimesMaterial(NumbaBackend):
    """The specular term is multiplied by the material colour (a highlight takes the surface's colour)."""
    name = "planted-specular-times-material"

    BUG = "specular-times-material"

# ---------------------------------------------------------------- advanced and texture families

class BumpDvSignFlipped(NumbaBackend):
    """Bump mapping with the sign of ∂b/∂v flipped (the v tangent taken the wrong way round)."""
    name = "planted-bump-dv-sign"

    BUG = "bump-dv-sign"


class LodThresholdReversed(NumbaBackend):
    """Level-of-detail thresholds compared the wrong way (near objects get the coarse levels)."""
    name = "planted-lod-reversed"

    BUG = "lod-reversed"


class CubeFacesSwapped(NumbaBackend):
    """Cube-map faces +x and −x exchanged (a face table with two rows swapped)."""
    name = "planted-cube-faces-swapped"

    BUG = "cube-faces-swapped"


class WorldSpaceReflection(NumbaBackend):
    """The environment map indexed by the reflection computed in world space, not eye space."""
    name = "planted-world-space-reflection"

    BUG = "world-space-reflection"


class SeedExponent16(NumbaBackend):
    """The lecture's program with specular exponent 16 instead of 8."""
    name = "planted-seed-exponent-16"

    BUG = "seed-exponent-16"


class AffineTextureCoords(NumbaBackend):
    """Texture coordinates interpolated linearly in screen space, not perspective-correctly."""
    name = "planted-affine-uv"

    BUG = "affine-uv"


class MipLevelOffByOne(NumbaBackend):
    """Every mip lookup reads one level coarser than the LOD selects."""
    name = "planted-mip-level-off-by-one"

    BUG = "mip-level-off-by-one"


class NearestBetweenLevels(NumbaBackend):
    """mip_filter 'linear' acts as 'nearest': no blend between the two nearest levels."""
    name = "planted-nearest-between-levels"

    BUG = "nearest-between-levels"


class ClampForRepeat(NumbaBackend):
    """Repeat wrapping clamps to the edge instead."""
    name = "planted-clamp-for-repeat"

    BUG = "clamp-for-repeat"


class AnisotropyIgnored(NumbaBackend):
    """max_anisotropy ignored: isotropic lookups at the footprint's longer axis."""
    name = "planted-anisotropy-ignored"

    BUG = "anisotropy-ignored"


class TextureColorBias(NumbaBackend):
    """One 8-bit step added to every textured pixel (a biased texture unit)."""
    name = "planted-texture-color-bias"

    BUG = "texture-color-bias"


class FogInverted(NumbaBackend):
    """The fog factor applied the wrong way round: C = (1 − f)·C_s + f·C_f."""
    name = "planted-fog-inverted"

    BUG = "fog-inverted"


class PremultipliedAsStraight(NumbaBackend):
    """A source factor ONE on RGB is taken as SRC_ALPHA: premultiplied colour blended as straight alpha."""
    name = "planted-premultiplied-as-straight"

    BUG = "premultiplied-as-straight"


class StencilIncrWraps(NumbaBackend):
    """The saturating stencil increment wraps 255 → 0 like incr_wrap."""
    name = "planted-stencil-incr-wraps"

    BUG = "stencil-incr-wraps"


class StencilDepthOffIsFail(NumbaBackend):
    """With the depth test off the stencil takes its dpfail op, not dppass: the semi-transparent
    planar shadow's 'clear the bit on first write' never happens, so shadows double."""
    name = "planted-shadows-doubled"

    BUG = "stencil-depth-off-is-fail"


class SupersampleHalfSampleOff(NumbaBackend):
    """Supersampled targets sample at (i + a/k) instead of (i + (a + ½)/k): the grid is off by
    half a sample (k = 1 is untouched)."""
    name = "planted-supersample-half-sample-off"

    BUG = "supersample-half-sample-off"


# ---------------------------------------------------------------- where stages meet

class FogBeforeTexture(NumbaBackend):
    """Fog applied to the shaded colour before the texture stages, not after them: a replace
    stage hides the fog, a modulate stage multiplies the fog colour by the texel."""
    name = "planted-fog-before-texture"
    BUG = "fog-before-texture"


class CombineClampedLate(NumbaBackend):
    """The last texture stage's result is not clamped to [0, 1] before fog and blending read
    it (only the colour write clamps): an add stage over 1 fogs or blends from beyond white."""
    name = "planted-combine-clamped-late"
    BUG = "combine-unclamped"


class AlphaTestBeforeTexture(NumbaBackend):
    """The alpha test reads the shaded alpha, before the texture stages replace or modulate it."""
    name = "planted-alpha-test-before-texture"
    BUG = "alpha-before-texture"


PLANTED = (BottomRightFill, EdgeCracks, EdgeDoubleHits, FirstProvokingVertex, AffineInterpolation,
           TransposedMatrices, DepthFuncOffByOne, NoPhongRenormalize, TruncatedColor, ModelViewNormals,
           PerspectiveDepth, CoverageEpsilon, UngatedSpecular, SpecularTimesMaterial, FogInverted,
           PremultipliedAsStraight, StencilIncrWraps, StencilDepthOffIsFail, SupersampleHalfSampleOff,
           AffineTextureCoords, MipLevelOffByOne, NearestBetweenLevels, ClampForRepeat, AnisotropyIgnored,
           TextureColorBias,
           BumpDvSignFlipped, LodThresholdReversed, CubeFacesSwapped, WorldSpaceReflection,
           SeedExponent16, FogBeforeTexture, CombineClampedLate, AlphaTestBeforeTexture)

__all__ = [cls.__name__ for cls in PLANTED] + ["PLANTED"]
