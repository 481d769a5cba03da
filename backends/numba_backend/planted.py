"""Planted-bug variants of the numba backend: each differs from NumbaBackend in exactly one
respect, chosen by a constructor flag of the same compiled kernels. They exist to prove
that the suite detects bugs (detection power: tests/test_planted.py).
"""
from __future__ import annotations

from .backend import NumbaBackend
from .texture import Config as TextureBugs


class BottomRightFill(NumbaBackend):
    """Samples exactly on an edge follow the bottom-right rule instead of top-left."""
    name = "planted-bottom-right"

    def __init__(self, **options):
        super().__init__(fill_rule="bottom-right", **options)


class EdgeCracks(NumbaBackend):
    """No sample exactly on an edge is covered: a crack along every shared edge through pixel centres
    (violates OpenGL: exactly one of the two triangles must produce such a sample)."""
    name = "planted-edge-cracks"

    def __init__(self, **options):
        super().__init__(fill_rule="cracks", **options)


class EdgeDoubleHits(NumbaBackend):
    """Every sample exactly on an edge is covered: both triangles of a shared edge draw it
    (violates OpenGL: exactly one of them must)."""
    name = "planted-edge-double-hits"

    def __init__(self, **options):
        super().__init__(fill_rule="double-hits", **options)


class FirstProvokingVertex(NumbaBackend):
    """Flat shading takes the first vertex of each triangle instead of the last (OpenGL's default
    provoking vertex, GL_LAST_VERTEX_CONVENTION)."""
    name = "planted-first-provoking-vertex"

    def __init__(self, **options):
        super().__init__(provoking_vertex="first", **options)


class AffineInterpolation(NumbaBackend):
    """Attributes interpolated linearly in screen space instead of perspective-correctly."""
    name = "planted-affine-interpolation"

    def __init__(self, **options):
        super().__init__(interpolation="affine", **options)


class TransposedMatrices(NumbaBackend):
    """Every matrix (model, nodes, view, projection) used transposed: column-vector confusion."""
    name = "planted-transposed-matrices"

    def __init__(self, **options):
        super().__init__(transpose_matrices=True, **options)


class DepthFuncOffByOne(NumbaBackend):
    """less acts as lequal, lequal as less, greater as gequal, gequal as greater."""
    name = "planted-depth-func-off-by-one"

    def __init__(self, **options):
        super().__init__(depth_func_off_by_one=True, **options)


class NoPhongRenormalize(NumbaBackend):
    """Phong shading uses the interpolated normal without renormalising it."""
    name = "planted-no-phong-renormalize"

    def __init__(self, **options):
        super().__init__(phong_renormalize=False, **options)


class TruncatedColor(NumbaBackend):
    """RGBA8 output by floor(c·255) instead of round(c·255): one step dark on about half the pixels."""
    name = "planted-truncated-color"

    def __init__(self, **options):
        super().__init__(color_rounding="truncate", **options)


class ModelViewNormals(NumbaBackend):
    """Normals transformed by the model-view matrix itself, not its inverse transpose."""
    name = "planted-modelview-normals"

    def __init__(self, **options):
        super().__init__(normal_matrix="modelview", **options)


class PerspectiveDepth(NumbaBackend):
    """z/w interpolated perspective-correctly (like an attribute) instead of linearly in window space."""
    name = "planted-perspective-depth"

    def __init__(self, **options):
        super().__init__(depth_interpolation="perspective", **options)


class CoverageEpsilon(NumbaBackend):
    """Samples up to 1/64 pixel outside an edge count as covered (a rasterizer's sloppy edge test)."""
    name = "planted-coverage-epsilon"

    def __init__(self, **options):
        super().__init__(coverage_epsilon=1.0 / 64.0, **options)


class UngatedSpecular(NumbaBackend):
    """The specular term is not switched off where N·L ≤ 0 (the lecture's sample shader)."""
    name = "planted-ungated-specular"

    def __init__(self, **options):
        super().__init__(specular_gate=False, **options)


class SpecularTimesMaterial(NumbaBackend):
    """The specular term is multiplied by the material colour (a highlight takes the surface's colour)."""
    name = "planted-specular-times-material"

    def __init__(self, **options):
        super().__init__(specular_color="material", **options)

# ---------------------------------------------------------------- texturing (texture.Config)

class AffineTextureCoords(NumbaBackend):
    """Texture coordinates interpolated linearly in screen space, not perspective-correctly."""
    name = "planted-affine-uv"

    def __init__(self, **options):
        super().__init__(texture_bugs=TextureBugs(affine=1), **options)


class MipLevelOffByOne(NumbaBackend):
    """Every mip lookup reads one level coarser than the LOD selects."""
    name = "planted-mip-level-off-by-one"

    def __init__(self, **options):
        super().__init__(texture_bugs=TextureBugs(level_offset=1), **options)


class NearestBetweenLevels(NumbaBackend):
    """mip_filter 'linear' acts as 'nearest': no blend between the two nearest levels."""
    name = "planted-nearest-between-levels"

    def __init__(self, **options):
        super().__init__(texture_bugs=TextureBugs(mip_nearest=1), **options)


class ClampForRepeat(NumbaBackend):
    """Repeat wrapping clamps to the edge instead."""
    name = "planted-clamp-for-repeat"

    def __init__(self, **options):
        super().__init__(texture_bugs=TextureBugs(repeat_as_clamp=1), **options)


class AnisotropyIgnored(NumbaBackend):
    """max_anisotropy ignored: isotropic lookups at the footprint's longer axis."""
    name = "planted-anisotropy-ignored"

    def __init__(self, **options):
        super().__init__(texture_bugs=TextureBugs(no_anisotropy=1), **options)


class TextureColorBias(NumbaBackend):
    """One 8-bit step added to every textured pixel (a biased texture unit)."""
    name = "planted-texture-color-bias"

    def __init__(self, **options):
        super().__init__(texture_bugs=TextureBugs(bias_steps=1), **options)


class FogInverted(NumbaBackend):
    """The fog factor applied the wrong way round: C = (1 − f)·C_s + f·C_f."""
    name = "planted-fog-inverted"

    def __init__(self, **options):
        super().__init__(fog_inverted=True, **options)


class PremultipliedAsStraight(NumbaBackend):
    """A source factor ONE on RGB is taken as SRC_ALPHA: premultiplied colour blended as straight alpha."""
    name = "planted-premultiplied-as-straight"

    def __init__(self, **options):
        super().__init__(premultiplied_as_straight=True, **options)


class StencilIncrWraps(NumbaBackend):
    """The saturating stencil increment wraps 255 → 0 like incr_wrap."""
    name = "planted-stencil-incr-wraps"

    def __init__(self, **options):
        super().__init__(stencil_incr_wraps=True, **options)


class StencilDepthOffIsFail(NumbaBackend):
    """With the depth test off the stencil takes its dpfail op, not dppass: the semi-transparent
    planar shadow's 'clear the bit on first write' never happens, so shadows double."""
    name = "planted-shadows-doubled"

    def __init__(self, **options):
        super().__init__(stencil_depth_off_is_fail=True, **options)


class SupersampleHalfSampleOff(NumbaBackend):
    """Supersampled targets sample at (i + a/k) instead of (i + (a + ½)/k): the grid is off by
    half a sample (k = 1 is untouched)."""
    name = "planted-supersample-half-sample-off"

    def __init__(self, **options):
        super().__init__(sample_shift=0.5, **options)


PLANTED = (BottomRightFill, EdgeCracks, EdgeDoubleHits, FirstProvokingVertex, AffineInterpolation,
           TransposedMatrices, DepthFuncOffByOne, NoPhongRenormalize, TruncatedColor, ModelViewNormals,
           PerspectiveDepth, CoverageEpsilon, UngatedSpecular, SpecularTimesMaterial, FogInverted,
           PremultipliedAsStraight, StencilIncrWraps, StencilDepthOffIsFail, SupersampleHalfSampleOff,
           AffineTextureCoords, MipLevelOffByOne, NearestBetweenLevels, ClampForRepeat, AnisotropyIgnored,
           TextureColorBias)

__all__ = [cls.__name__ for cls in PLANTED] + ["PLANTED"]
