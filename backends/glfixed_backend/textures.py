"""Texture units as fixed function drives them (OpenGL 2.1 §3.8 Texturing, §2.12.4 Generating
Texture Coordinates): glTexImage2D/3D with the scene's texels (row 0 is t = 0, GL's upload
order), given levels or glGenerateMipmap, glTexParameter filters, wrap and anisotropy,
glTexEnv per unit, glTexGen for object/eye-linear solid textures and for environment maps
(GL_SPHERE_MAP, GL_REFLECTION_MAP), and the texture matrix for a stage's transform.

Nothing here filters or combines a texel: the driver does. A stage's transform is loaded as
GL_TEXTURE with its last column made (0, 0, 0, 1): the spec keeps the first components of
`(c, 0…, 1) · transform` without a projective divide, GL divides by q, which is then 1 exactly.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from OpenGL import GL

ANISOTROPY = 0x84FE          # GL_TEXTURE_MAX_ANISOTROPY(_EXT)
WRAP = {"repeat": GL.GL_REPEAT, "clamp": GL.GL_CLAMP_TO_EDGE, "mirror": GL.GL_MIRRORED_REPEAT}
MIN_FILTER = {("nearest", "none"): GL.GL_NEAREST, ("linear", "none"): GL.GL_LINEAR,
              ("nearest", "nearest"): GL.GL_NEAREST_MIPMAP_NEAREST,
              ("linear", "nearest"): GL.GL_LINEAR_MIPMAP_NEAREST,
              ("nearest", "linear"): GL.GL_NEAREST_MIPMAP_LINEAR,
              ("linear", "linear"): GL.GL_LINEAR_MIPMAP_LINEAR}
MAG_FILTER = {"nearest": GL.GL_NEAREST, "linear": GL.GL_LINEAR}
# the classic environments (OpenGL 2.1 §3.8.13, RGBA textures); unit 0 uses these
TEX_ENV = {"modulate": GL.GL_MODULATE, "add": GL.GL_ADD, "decal": GL.GL_DECAL, "replace": GL.GL_REPLACE}
# GL_COMBINE (the same section) for the later units' modulate and add: base × detail, light maps
COMBINE = {"modulate": (GL.GL_MODULATE, GL.GL_MODULATE), "add": (GL.GL_ADD, GL.GL_MODULATE)}
TARGET = {"2d": GL.GL_TEXTURE_2D, "3d": GL.GL_TEXTURE_3D, "cube": GL.GL_TEXTURE_CUBE_MAP}
GEN = ((GL.GL_S, GL.GL_TEXTURE_GEN_S), (GL.GL_T, GL.GL_TEXTURE_GEN_T),
       (GL.GL_R, GL.GL_TEXTURE_GEN_R), (GL.GL_Q, GL.GL_TEXTURE_GEN_Q))
IDENTITY_PLANES = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0))
# eye space is the spec's view space mirrored in z (lighting.py): r = -z_eye is the spec's z
EYE_PLANES = ((1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, -1.0, 0.0), (0.0, 0.0, 0.0, 1.0))


def _format(tex):
    return (GL.GL_RGBA8, GL.GL_UNSIGNED_BYTE, np.uint8) if tex.format == "rgba8" else \
        (GL.GL_RGBA32F, GL.GL_FLOAT, np.float32)


def _image(target, level, tex, texels) -> None:
    internal, kind, dtype = _format(tex)
    data = np.ascontiguousarray(texels, dtype=dtype)
    if target == GL.GL_TEXTURE_3D:
        d, h, w = data.shape[:3]
        GL.glTexImage3D(target, level, internal, w, h, d, 0, GL.GL_RGBA, kind, data)
    else:
        h, w = data.shape[:2]
        GL.glTexImage2D(target, level, internal, w, h, 0, GL.GL_RGBA, kind, data)


def upload(tex, generate: bool = True) -> tuple:
    """A texture object holding `tex`'s level 0 and its given levels (or, for `auto`, the
    driver's glGenerateMipmap chain); returns (GL target, name)."""
    target = TARGET[tex.kind]
    name = int(GL.glGenTextures(1))
    GL.glBindTexture(target, name)
    GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
    levels = [tex.texels] + ([] if isinstance(tex.mipmaps, str) else list(tex.mipmaps))
    for level, texels in enumerate(levels):
        if tex.kind == "cube":                     # face by face, +x −x +y −y +z −z
            for face in range(6):
                _image(GL.GL_TEXTURE_CUBE_MAP_POSITIVE_X + face, level, tex, texels[face])
        else:
            _image(target, level, tex, texels)
    if tex.mipmaps == "auto" and generate:
        GL.glGenerateMipmap(target)
    else:
        GL.glTexParameteri(target, GL.GL_TEXTURE_MAX_LEVEL, len(levels) - 1)
    return target, name


def set_sampler(target, sampler) -> None:
    if target == GL.GL_TEXTURE_CUBE_MAP:           # a face is read clamped to its edges (docs/spec.md)
        sampler = replace(sampler, wrap=("clamp", "clamp", sampler.wrap[2]))
        GL.glDisable(GL.GL_TEXTURE_CUBE_MAP_SEAMLESS)
    GL.glTexParameteri(target, GL.GL_TEXTURE_MIN_FILTER, MIN_FILTER[(sampler.min_filter, sampler.mip_filter)])
    GL.glTexParameteri(target, GL.GL_TEXTURE_MAG_FILTER, MAG_FILTER[sampler.mag_filter])
    for pname, mode in zip((GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T, GL.GL_TEXTURE_WRAP_R), sampler.wrap):
        GL.glTexParameteri(target, pname, WRAP[mode])
    GL.glTexParameterf(target, ANISOTROPY, float(sampler.max_anisotropy))


def set_env(unit: int, combine: str, env_map=TEX_ENV) -> None:
    """glTexEnv of a unit: the classic mode on unit 0; GL_COMBINE (previous ⊗ texture) for a
    later unit's modulate and add, the classic decal and replace otherwise."""
    if unit == 0 or combine not in COMBINE or env_map is not TEX_ENV:
        GL.glTexEnvi(GL.GL_TEXTURE_ENV, GL.GL_TEXTURE_ENV_MODE, env_map[combine])
        return
    rgb, alpha = COMBINE[combine]
    GL.glTexEnvi(GL.GL_TEXTURE_ENV, GL.GL_TEXTURE_ENV_MODE, GL.GL_COMBINE)
    GL.glTexEnvi(GL.GL_TEXTURE_ENV, GL.GL_COMBINE_RGB, rgb)
    GL.glTexEnvi(GL.GL_TEXTURE_ENV, GL.GL_COMBINE_ALPHA, alpha)
    for src, operand, arg in ((GL.GL_SRC0_RGB, GL.GL_OPERAND0_RGB, GL.GL_PREVIOUS),
                              (GL.GL_SRC1_RGB, GL.GL_OPERAND1_RGB, GL.GL_TEXTURE)):
        GL.glTexEnvi(GL.GL_TEXTURE_ENV, src, arg)
        GL.glTexEnvi(GL.GL_TEXTURE_ENV, operand, GL.GL_SRC_COLOR)
    for src, operand, arg in ((GL.GL_SRC0_ALPHA, GL.GL_OPERAND0_ALPHA, GL.GL_PREVIOUS),
                              (GL.GL_SRC1_ALPHA, GL.GL_OPERAND1_ALPHA, GL.GL_TEXTURE)):
        GL.glTexEnvi(GL.GL_TEXTURE_ENV, src, arg)
        GL.glTexEnvi(GL.GL_TEXTURE_ENV, operand, GL.GL_SRC_ALPHA)
    GL.glTexEnvf(GL.GL_TEXTURE_ENV, GL.GL_RGB_SCALE, 1.0)
    GL.glTexEnvf(GL.GL_TEXTURE_ENV, GL.GL_ALPHA_SCALE, 1.0)


def texgen(mode, planes=None, axes=4) -> None:
    """glTexGen on the first `axes` of s, t, r, q: a linear mode with its planes (object planes
    as given; eye planes are taken through the inverse model-view at the call, so the caller
    sets identity first) or a reflection mode (GL_SPHERE_MAP, GL_REFLECTION_MAP)."""
    for i, (coord, enable) in enumerate(GEN[:axes]):
        GL.glTexGeni(coord, GL.GL_TEXTURE_GEN_MODE, mode)
        if mode == GL.GL_OBJECT_LINEAR:
            GL.glTexGenfv(coord, GL.GL_OBJECT_PLANE, planes[i])
        elif mode == GL.GL_EYE_LINEAR:
            GL.glTexGenfv(coord, GL.GL_EYE_PLANE, planes[i])
        GL.glEnable(enable)


def texture_matrix(transform) -> None:
    m = np.array(transform, dtype=np.float64)
    m[:, 3] = (0.0, 0.0, 0.0, 1.0)           # q = 1: the spec keeps components, no divide
    GL.glMatrixMode(GL.GL_TEXTURE)
    GL.glLoadMatrixd(np.ascontiguousarray(m))
    GL.glMatrixMode(GL.GL_MODELVIEW)


def reset_unit(unit: int) -> None:
    """A unit back to GL's defaults: no target enabled, no texgen, identity texture matrix."""
    GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
    GL.glClientActiveTexture(GL.GL_TEXTURE0 + unit)
    for target in TARGET.values():
        GL.glDisable(target)
    for _, enable in GEN:
        GL.glDisable(enable)
    GL.glDisableClientState(GL.GL_TEXTURE_COORD_ARRAY)
    GL.glMatrixMode(GL.GL_TEXTURE)
    GL.glLoadIdentity()
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glTexEnvi(GL.GL_TEXTURE_ENV, GL.GL_TEXTURE_ENV_MODE, GL.GL_MODULATE)
