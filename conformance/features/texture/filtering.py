"""§Texture filtering: texture.mipmap (box-reduced levels, level selection, nearest/linear between
levels), texture.anisotropic (the footprint's shorter axis picks the level, samples along the
longer one), texture.ripmap (levels reduced per axis) and texture.sat (the footprint rectangle's
mean from a summed-area table).

The hard cases are the classic ones: a checkerboard or high-frequency stripes on a floor seen at
a grazing angle (strong, anisotropic minification that grows with distance), a given mip chain
whose every level is one flat colour (the picture shows the level chosen at every pixel), and
quads tilted in one direction only (a footprint long along one axis).
"""
from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from conformance.features.strategies import floats
from conformance.features.texture import scenes as S


def _floor_scene(size, fid, case, texels, smp, *, mipmaps="auto", repeat=3.0, pitch=0.12, height=0.35):
    view, proj = S.grazing_camera(height=height, pitch=pitch)
    tex = S.texture("tex", texels, mipmaps=mipmaps)
    return case, S.scene(size, [(S.ground_plane(repeat=repeat), [S.stage(smp)])], [tex], view=view,
                         projection=proj, fid=fid, case=case)


def _surface_scene(size, fid, mesh, texels, smp, mipmaps="auto"):
    tex = S.texture("tex", texels, mipmaps=mipmaps)
    return S.scene(size, [(mesh, [S.stage(smp)])], [tex], projection=S.perspective(), fid=fid)


@st.composite
def _minified(draw, uv_range=(-4.0, 8.0)):
    """(mesh, is the floor): a surface with uv spread over many texels (so levels above 0
    matter), or the floor at a grazing angle; shrinks to the single triangle."""
    if not draw(st.booleans()):
        return draw(S.surfaces(uv_range=uv_range)), False
    repeat = draw(floats(2.0, 12.0))
    return S.ground_plane(repeat=repeat, depth=draw(floats(4.0, 16.0)), lateral=draw(floats(-0.5, 0.5))), True


def _camera(draw):
    return S.grazing_camera(height=draw(floats(0.2, 0.8)), pitch=draw(floats(0.05, 0.5)))


def _texture_for_levels(draw, max_side=16):
    """Random texels with an auto chain, or a given chain of flat colours per level."""
    side = draw(st.sampled_from([s for s in S.SIZES if s >= 4 and s <= max_side]))
    if draw(st.booleans()):
        base, levels = S.level_colours(side)
        return base, levels
    idx = draw(st.lists(st.integers(0, 3), min_size=side * side, max_size=side * side))
    return np.array([S.TEXEL_PALETTE[k] for k in idx], np.uint8).reshape(side, side, 4), "auto"


def _scene_of(draw, size, fid, smp, texels, mipmaps):
    mesh, floor = draw(_minified())
    if floor:
        view, proj = _camera(draw)
        tex = S.texture("tex", texels, mipmaps=mipmaps)
        return S.scene(size, [(mesh, [S.stage(smp)])], [tex], view=view, projection=proj, fid=fid)
    return _surface_scene(size, fid, mesh, texels, smp, mipmaps=mipmaps)


# ---------------------------------------------------------------- mipmap

def mipmap_directed(size):
    fid = "texture.mipmap"
    out = []
    for mip in ("nearest", "linear"):
        for filt in ("nearest", "linear"):
            out.append(_floor_scene(size, fid, f"checker_floor_{filt}_mip_{mip}", S.checker(16), S.sampler(filt=filt, mip=mip)))
        base, levels = S.level_colours(16)
        out.append(_floor_scene(size, fid, f"level_colours_floor_mip_{mip}", base, S.sampler(mip=mip), mipmaps=levels))
    out.append(_floor_scene(size, fid, "stripes_floor_trilinear", S.stripes(16, axis=1), S.sampler(mip="linear")))
    base, levels = S.level_colours(16)
    out.append(_floor_scene(size, fid, "partial_given_chain", base, S.sampler(mip="linear"), mipmaps=levels[:2]))
    return out


def mipmap_strategy(size):
    @st.composite
    def scenes(draw):
        texels, mipmaps = _texture_for_levels(draw)
        smp = S.sampler(filt=draw(st.sampled_from(("nearest", "linear"))), mip=draw(st.sampled_from(("nearest", "linear"))))
        return _scene_of(draw, size, "texture.mipmap", smp, texels, mipmaps)
    return scenes()


# ---------------------------------------------------------------- anisotropic

def anisotropic_directed(size):
    fid = "texture.anisotropic"
    out = []
    for aniso in (2, 4, 16):
        out.append(_floor_scene(size, fid, f"checker_floor_x{aniso}", S.checker(16), S.sampler(mip="linear", aniso=aniso)))
    out.append(_floor_scene(size, fid, "stripes_across_x8", S.stripes(16, axis=0), S.sampler(mip="linear", aniso=8)))
    out.append(_floor_scene(size, fid, "stripes_along_x8", S.stripes(16, axis=1), S.sampler(mip="linear", aniso=8)))
    base, levels = S.level_colours(16)
    out.append(_floor_scene(size, fid, "level_colours_x4", base, S.sampler(mip="linear", aniso=4), mipmaps=levels))
    return out


def anisotropic_strategy(size):
    @st.composite
    def scenes(draw):
        texels, mipmaps = _texture_for_levels(draw)
        smp = S.sampler(filt="linear", mip=draw(st.sampled_from(("nearest", "linear"))),
                        aniso=draw(st.sampled_from((2.0, 4.0, 8.0, 16.0))))
        return _scene_of(draw, size, "texture.anisotropic", smp, texels, mipmaps)
    return scenes()


# ---------------------------------------------------------------- ripmap

def ripmap_directed(size):
    fid = "texture.ripmap"
    out = []
    for mip in ("nearest", "linear"):
        out.append(_floor_scene(size, fid, f"checker_floor_mip_{mip}", S.checker(16),
                                S.sampler(mip=mip, footprint="ripmap"), mipmaps="none"))
    out.append(_floor_scene(size, fid, "stripes_across", S.stripes(16, axis=0),
                            S.sampler(mip="linear", footprint="ripmap"), mipmaps="none"))
    out.append(_floor_scene(size, fid, "gradient_non_square", S.gradient((16, 4)),
                            S.sampler(mip="linear", footprint="ripmap"), mipmaps="none"))
    return out


def ripmap_strategy(size):
    @st.composite
    def scenes(draw):
        texels = draw(S.texels(max_side=16))
        smp = S.sampler(filt=draw(st.sampled_from(("nearest", "linear"))),
                        mip=draw(st.sampled_from(("nearest", "linear"))), footprint="ripmap",
                        wrap=(draw(st.sampled_from(("repeat", "clamp", "mirror"))),) * 2 + ("repeat",))
        return _scene_of(draw, size, "texture.ripmap", smp, texels, "none")
    return scenes()


# ---------------------------------------------------------------- summed-area tables

def sat_directed(size):
    fid = "texture.sat"
    out = []
    for wrap in ("repeat", "clamp", "mirror"):
        out.append(_floor_scene(size, fid, f"checker_floor_{wrap}", S.checker(16),
                                S.sampler(footprint="sat", wrap=(wrap, wrap, "repeat")), mipmaps="none"))
    out.append(_floor_scene(size, fid, "stripes_across", S.stripes(16, axis=0), S.sampler(footprint="sat"),
                            mipmaps="none"))
    quad = S.facing_quad(uvs=((0, 0), (4, 0), (4, 1), (0, 1)))
    out.append(("squeezed_quad", S.scene(size, [(quad, [S.stage(S.sampler(footprint="sat"))])],
                                         [S.texture("tex", S.gradient(16))], fid=fid, case="squeezed_quad")))
    return out


def sat_strategy(size):
    @st.composite
    def scenes(draw):
        texels = draw(S.texels(max_side=16))
        wrap = draw(st.sampled_from(("repeat", "clamp", "mirror")))
        smp = S.sampler(footprint="sat", wrap=(wrap, wrap, "repeat"))
        return _scene_of(draw, size, "texture.sat", smp, texels, "none")
    return scenes()
