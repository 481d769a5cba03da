"""The one texture binder: GL objects for every texture a draw reads — its texture stages,
environment maps (sphere and cube), bump height textures and the lecture's program — as
textures, sampler objects, ripmap atlases and summed-area tables, and the uniforms that
texture_glsl.py's and glsl.py's code reads.

`auto` mip chains are made by the driver (glGenerateMipmap through moderngl's build_mipmaps);
given levels are uploaded level by level over the allocated chain (a cube face by face), with
GL_TEXTURE_MAX_LEVEL at the last given one. Filters, wrap modes (mirrored repeat included, which moderngl's samplers do
not expose) and anisotropy go on a GL sampler object with glSamplerParameteri. Ripmap levels and
summed-area tables are computed here on the CPU, as an application would precompute them.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from conformance.contract.texture import Sampler

from . import rawgl
from .texture_glsl import MAX_RIP_LEVELS, StageKey

GL_TEXTURE_MAG_FILTER, GL_TEXTURE_MIN_FILTER = 0x2800, 0x2801
GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R = 0x2802, 0x2803, 0x8072
GL_TEXTURE_MAX_ANISOTROPY = 0x84FE
GL_NEAREST, GL_LINEAR = 0x2600, 0x2601
GL_MIN = {("nearest", "none"): 0x2600, ("linear", "none"): 0x2601,
          ("nearest", "nearest"): 0x2700, ("linear", "nearest"): 0x2701,
          ("nearest", "linear"): 0x2702, ("linear", "linear"): 0x2703}
GL_WRAP = {"repeat": 0x2901, "clamp": 0x812F, "mirror": 0x8370}
GL_TEXTURE_CUBE_MAP, GL_TEXTURE_CUBE_MAP_POSITIVE_X, GL_RGBA = 0x8513, 0x8515, 0x1908
# the advanced family's fixed lookups (docs/spec.md): level 0, bilinear, clamped to the edge
# (environment maps, bump textures); the program's trilinear sampler, clamped to the edge
EDGE_BILINEAR = Sampler(min_filter="linear", mag_filter="linear", mip_filter="none", wrap=("clamp",) * 3)
EDGE_TRILINEAR = Sampler(min_filter="linear", mag_filter="linear", mip_filter="linear", wrap=("clamp",) * 3)


def stage_key(scene, stage) -> StageKey:
    tex = scene.texture(stage.sampler.texture)
    s = stage.sampler
    return StageKey(kind=tex.kind, coords=stage.coords, pattern=tex.pattern, footprint=s.footprint,
                    combine=stage.combine, mip_filter=s.mip_filter, min_filter=s.min_filter,
                    mag_filter=s.mag_filter, wrap=tuple(s.wrap))


def _float_texels(arr, fmt):
    return arr.astype(np.float32) / np.float32(255.0) if fmt == "rgba8" else arr.astype(np.float32)


def _halve(level, axis):
    n = level.shape[axis]
    if n == 1:
        return level
    m = n // 2
    return 0.5 * (np.take(level, np.arange(0, 2 * m, 2), axis=axis) + np.take(level, np.arange(1, 2 * m, 2), axis=axis))


def _ripmap_atlas(tex):
    """One float texture with level (a, b) at (Σ widths of a' < a, Σ heights of b' < b)."""
    base = tex.texels.astype(np.float64) / (255.0 if tex.format == "rgba8" else 1.0)
    w, h = tex.size
    na, nb = int(math.log2(w)) + 1, int(math.log2(h)) + 1
    ox = np.concatenate([[0], np.cumsum([max(1, w >> a) for a in range(na)])]).astype(np.int64)
    oy = np.concatenate([[0], np.cumsum([max(1, h >> b) for b in range(nb)])]).astype(np.int64)
    atlas = np.zeros((int(oy[-1]), int(ox[-1]), 4), np.float32)
    col = base
    for a in range(na):
        if a:
            col = _store(_halve(col, 1), tex.format)
        lvl = col
        for b in range(nb):
            if b:
                lvl = _store(_halve(lvl, 0), tex.format)
            atlas[oy[b]:oy[b] + lvl.shape[0], ox[a]:ox[a] + lvl.shape[1]] = lvl
    return atlas, ox[:-1], oy[:-1], (na, nb)


def _store(level, fmt):
    return np.floor(level * 255.0 + 0.5) / 255.0 if fmt == "rgba8" else level.astype(np.float32).astype(np.float64)


def _sat(tex, wrap):
    """Running sums in units of 1/255 for rgba8 (exact integers in float32 up to 2^24)."""
    base = tex.texels.astype(np.float64) * (1.0 if tex.format == "rgba8" else 255.0)
    if wrap[0] == "mirror":
        base = np.concatenate([base, base[:, ::-1]], axis=1)
    if wrap[1] == "mirror":
        base = np.concatenate([base, base[::-1]], axis=0)
    table = np.zeros((base.shape[0] + 1, base.shape[1] + 1, 4))
    table[1:, 1:] = np.cumsum(np.cumsum(base, axis=0), axis=1)
    return table.astype(np.float32)


class TextureBinder:
    """Every texture a draw reads, bound through one path: texture stages, environment maps
    (sphere and cube), bump height textures and the program. Per scene, one GL texture per
    (texture, how it is stored) and a GL sampler object per use; the owner releases them."""

    def __init__(self, ctx, keep, planted=(), swap_cube_faces=False):
        self.ctx, self.keep, self.planted = ctx, keep, planted
        self.swap_cube_faces = swap_cube_faces     # planted: cube faces +x and -x exchanged
        self._textures = {}

    def bind_draw(self, scene, draw, prog, set_uniform) -> None:
        """Bind every texture of `draw` to its own unit and set the uniforms that read it."""
        unit = 0
        for i, stage in enumerate(draw.stages):
            tex = scene.texture(stage.sampler.texture)
            set_uniform(prog, f"u_tex_transform{i}",
                        np.asarray(stage.transform, dtype=np.float64).astype(np.float32).T.tobytes())
            if tex.procedural:
                set_uniform(prog, f"u_tex_freq{i}", tex.frequency)
                set_uniform(prog, f"u_tex_color0_{i}", tex.colors[0])
                set_uniform(prog, f"u_tex_color1_{i}", tex.colors[1])
                continue
            extra = self.bind(prog, f"u_tex{i}", tex, stage.sampler, unit)
            unit += 1
            if stage.sampler.footprint == "ripmap":
                _int_uniform(prog, f"u_rip_size{i}", tex.size)
                _int_uniform(prog, f"u_rip_count{i}", extra["count"])
                _int_uniform(prog, f"u_rip_ox{i}", _padded(extra["ox"]))
                _int_uniform(prog, f"u_rip_oy{i}", _padded(extra["oy"]))
            elif stage.sampler.footprint == "sat":
                _int_uniform(prog, f"u_sat_size{i}", tex.size)
        for uniform, tex, sampler in fixed_uses(scene, draw):
            self.bind(prog, uniform, tex, sampler, unit)
            unit += 1

    def bind(self, prog, uniform, tex, sampler, unit) -> dict:
        """Texture `tex` read through `sampler` on texture unit `unit`, named by `uniform`."""
        if tex.kind == "cube":     # a face is read clamped to its edges (docs/spec.md, "Texturing")
            sampler = replace(sampler, wrap=("clamp", "clamp", sampler.wrap[2]))
        obj, extra = self._texture(tex, sampler)
        obj.use(location=unit)
        self._sampler(sampler, sampler.footprint != "mip").use(location=unit)
        _int_uniform(prog, uniform, [unit])
        return extra

    def _texture(self, tex, sampler):
        mips = sampler.mip_filter != "none" and sampler.footprint == "mip"
        key = (tex.name, sampler.footprint, tuple(sampler.wrap) if sampler.footprint == "sat" else None, mips)
        if key in self._textures:
            return self._textures[key]
        extra = {}
        if sampler.footprint == "ripmap":
            atlas, ox, oy, count = _ripmap_atlas(tex)
            obj = self.ctx.texture(atlas.shape[1::-1], 4, np.ascontiguousarray(atlas).tobytes(), dtype="f4")
            extra = {"ox": ox, "oy": oy, "count": count}
        elif sampler.footprint == "sat":
            table = _sat(tex, sampler.wrap)
            obj = self.ctx.texture(table.shape[1::-1], 4, np.ascontiguousarray(table).tobytes(), dtype="f4")
        else:
            obj = self._upload(tex, mips)
        self.keep(obj)
        self._textures[key] = (obj, extra)
        return obj, extra

    def _faces(self, texels):
        return texels[[1, 0, 2, 3, 4, 5]] if self.swap_cube_faces else texels

    def _upload(self, tex, mips: bool):
        """Level 0 as given (row 0 at t = 0, as glTexImage takes it); with `mips`, the driver's
        chain (glGenerateMipmap) or the given levels over it, GL_TEXTURE_MAX_LEVEL at the last."""
        texels = self._faces(tex.texels) if tex.kind == "cube" else tex.texels
        make = {"2d": self.ctx.texture, "3d": self.ctx.texture3d, "cube": self.ctx.texture_cube}[tex.kind]
        obj = make(tuple(tex.size), 4, _texel_bytes(texels, tex.format), dtype=_dtype(tex.format))
        if not mips:
            return obj
        if isinstance(tex.mipmaps, str):          # none or auto: the driver reduces the chain
            obj.build_mipmaps()
            return obj
        obj.build_mipmaps(0, len(tex.mipmaps))
        for level, texels in enumerate(tex.mipmaps, start=1):
            if tex.kind == "cube":
                _write_cube_level(obj, self._faces(texels), level, tex.format)
            else:
                obj.write(_texel_bytes(texels, tex.format), level=level)
        return obj

    def _sampler(self, sampler, manual):
        """A GL sampler object; manual lookups (ripmap, SAT) read texels with texelFetch."""
        obj = self.keep(self.ctx.sampler())
        p = rawgl.glSamplerParameteri
        if manual:
            p(obj._glo, GL_TEXTURE_MIN_FILTER, GL_NEAREST)
            p(obj._glo, GL_TEXTURE_MAG_FILTER, GL_NEAREST)
            return obj
        mip = sampler.mip_filter
        if "nearest-mip" in self.planted and mip == "linear":
            mip = "nearest"
        p(obj._glo, GL_TEXTURE_MIN_FILTER, GL_MIN[(sampler.min_filter, mip)])
        p(obj._glo, GL_TEXTURE_MAG_FILTER, GL_MIN[(sampler.mag_filter, "none")])
        for pname, mode in zip((GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R), sampler.wrap):
            if "clamp-for-repeat" in self.planted and mode == "repeat":
                mode = "clamp"
            p(obj._glo, pname, GL_WRAP[mode])
        aniso = 1.0 if "no-anisotropy" in self.planted else float(sampler.max_anisotropy)
        rawgl.glSamplerParameterf(obj._glo, GL_TEXTURE_MAX_ANISOTROPY, aniso)
        return obj


def fixed_uses(scene, draw) -> list:
    """(uniform, texture, sampler) of the textures a draw reads outside its stages, each with
    the sampler docs/spec.md gives it: environment maps and bump textures level 0, bilinear,
    clamped to the edge; the program trilinear, clamped to the edge."""
    uses = []
    if draw.envmap is not None:
        uses.append(("u_env", scene.texture(draw.envmap.texture), EDGE_BILINEAR))
        if draw.envmap.bump_texture:
            uses.append(("u_env_bump", scene.texture(draw.envmap.bump_texture), EDGE_BILINEAR))
    if draw.bump is not None and draw.bump.texture is not None:
        uses.append(("u_height", scene.texture(draw.bump.texture), EDGE_BILINEAR))
    if draw.program is not None:
        uses.append(("u_tex", scene.texture(draw.program.texture), EDGE_TRILINEAR))
    return uses


def _dtype(fmt):
    return "f1" if fmt == "rgba8" else "f4"


def _texel_bytes(texels, fmt) -> bytes:
    arr = np.asarray(texels)
    return np.ascontiguousarray(arr.astype(np.uint8) if fmt == "rgba8" else arr.astype(np.float32)).tobytes()


def _write_cube_level(obj, faces, level, fmt) -> None:
    """Given level `level` of a cube texture, face by face (moderngl writes level 0 only)."""
    size = faces.shape[1]
    gltype = rawgl.GL_UNSIGNED_BYTE if fmt == "rgba8" else rawgl.GL_FLOAT
    rawgl.glBindTexture(GL_TEXTURE_CUBE_MAP, obj.glo)
    rawgl.glPixelStorei(rawgl.GL_UNPACK_ALIGNMENT, 1)
    for face in range(6):
        data = _texel_bytes(faces[face], fmt)
        rawgl.glTexSubImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + face, level, 0, 0, size, size,
                              GL_RGBA, gltype, data)


def _padded(values):
    out = np.zeros(MAX_RIP_LEVELS, np.int32)
    out[:len(values)] = values
    return out


def _int_uniform(prog, name, values):
    member = prog.get(name, None)
    if member is not None:
        member.write(np.asarray(values, dtype=np.int32).tobytes())
