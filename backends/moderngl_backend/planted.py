"""Planted-bug variants of the moderngl backend: each changes one line of the generated GLSL
(glsl.PLANTED) and nothing else, so a real driver (llvmpipe here) runs the bug. They exist to
prove that the suite catches these bugs on a GPU's pipeline too, not only in numba's.

A coverage error (samples slightly outside an edge covered) has no variant here: coverage is the
driver's fixed-function rasterizer, which a shader cannot widen (it can only discard).
"""
from __future__ import annotations

from .backend import ModernglBackend


class TruncatedColorGL(ModernglBackend):
    """The fragment shader writes floor(c·255)/255: RGBA8 truncated instead of rounded."""
    name = "planted-gl-truncated-color"
    PLANTED = ("truncate-color",)


class ModelViewNormalsGL(ModernglBackend):
    """Normals transformed by mat3(modelview) instead of the inverse transpose."""
    name = "planted-gl-modelview-normals"
    PLANTED = ("modelview-normals",)


class PerspectiveDepthGL(ModernglBackend):
    """gl_FragDepth from z/w passed as a smooth (perspective-correct) varying."""
    name = "planted-gl-perspective-depth"
    PLANTED = ("perspective-depth",)


class UngatedSpecularGL(ModernglBackend):
    """The specular term is not switched off where N·L ≤ 0."""
    name = "planted-gl-ungated-specular"
    PLANTED = ("ungated-specular",)


class SpecularTimesMaterialGL(ModernglBackend):
    """The specular term is multiplied by the material colour."""
    name = "planted-gl-specular-times-material"
    PLANTED = ("specular-times-material",)


class FogInvertedGL(ModernglBackend):
    """The generated fog applies 1 − f instead of f."""
    name = "planted-gl-fog-inverted"
    PLANTED = ("fog-inverted",)


class AffineUvGL(ModernglBackend):
    """Texture coordinates passed `noperspective`: interpolated linearly in screen space."""
    name = "planted-gl-affine-uv"
    PLANTED = ("affine-uv",)


class LodPlusOneGL(ModernglBackend):
    """texture(s, p, 1.0): every lookup one mip level coarser than GL computes."""
    name = "planted-gl-lod-plus-one"
    PLANTED = ("lod-plus-one",)


class NearestMipGL(ModernglBackend):
    """LINEAR_MIPMAP_NEAREST where LINEAR_MIPMAP_LINEAR is asked: no blend between levels."""
    name = "planted-gl-nearest-mip"
    PLANTED = ("nearest-mip",)


class ClampForRepeatGL(ModernglBackend):
    """GL_CLAMP_TO_EDGE where GL_REPEAT is asked."""
    name = "planted-gl-clamp-for-repeat"
    PLANTED = ("clamp-for-repeat",)


class NoAnisotropyGL(ModernglBackend):
    """GL_TEXTURE_MAX_ANISOTROPY left at 1 whatever the sampler asks."""
    name = "planted-gl-no-anisotropy"
    PLANTED = ("no-anisotropy",)


class TextureBiasGL(ModernglBackend):
    """One 8-bit step added to every textured fragment."""
    name = "planted-gl-texture-bias"
    PLANTED = ("texture-bias",)



class BumpDvSignGL(ModernglBackend):
    """The bump map's ∂b/∂v is taken with its sign flipped in the fragment shader."""
    name = "planted-gl-bump-dv-sign"
    PLANTED = ("bump-dv-sign",)


class LodReversedGL(ModernglBackend):
    """The application's LoD thresholds compared the wrong way (near objects drawn coarse)."""
    name = "planted-gl-lod-reversed"
    LOD_WRONG_WAY = True


class SeedExponent16GL(ModernglBackend):
    """The lecture's vertex shader with pow(…, 16.0) instead of 8."""
    name = "planted-gl-seed-exponent-16"
    PLANTED = ("seed-exponent-16",)


class CubeFacesSwappedGL(ModernglBackend):
    """The cube map's +x and −x faces uploaded exchanged (the application's face table wrong)."""
    name = "planted-gl-cube-faces-swapped"
    SWAP_CUBE_FACES = True


# Cross-stage bugs: each shows only where a texture stage meets a later step of the fragment
# order (the alpha test, fog); a scene of one family draws the same pixels with or without it.

class FogBeforeTextureGL(ModernglBackend):
    """Fog applied to the shaded colour before the texture stages instead of after the tests."""
    name = "planted-gl-fog-before-texture"
    PLANTED = ("fog-before-texture",)


class StageClampLateGL(ModernglBackend):
    """The last texture stage's combine left unclamped: the alpha test and fog read values above 1
    (clamped only by the colour write)."""
    name = "planted-gl-stage-clamp-late"
    PLANTED = ("stage-clamp-late",)


class AlphaBeforeTextureGL(ModernglBackend):
    """The alpha test reads the shaded colour's alpha, before the texture stages changed it."""
    name = "planted-gl-alpha-before-texture"
    PLANTED = ("alpha-before-texture",)


PLANTED = (TruncatedColorGL, ModelViewNormalsGL, PerspectiveDepthGL, UngatedSpecularGL, SpecularTimesMaterialGL,
           FogInvertedGL, AffineUvGL, LodPlusOneGL, NearestMipGL, ClampForRepeatGL, NoAnisotropyGL, TextureBiasGL,
           BumpDvSignGL, LodReversedGL, SeedExponent16GL, CubeFacesSwappedGL,
           FogBeforeTextureGL, StageClampLateGL, AlphaBeforeTextureGL)

__all__ = [cls.__name__ for cls in PLANTED] + ["PLANTED"]
