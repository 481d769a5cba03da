"""The texture family's scene builders and strategy pieces: textures (checkerboards, stripes,
random palettes), the two classic surfaces (a quad facing the viewer, a ground plane at a
grazing angle), one textured triangle, and hypothesis strategies that shrink to one small
triangle with a small texture of few distinct texels.

Scene building only, like build.py: the final numbers go into the Scene; nothing here samples.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.scene import Mesh
from conformance.contract.texture import Sampler, Texture, TextureStage
from conformance.features import build as b
from conformance.features.strategies import floats

# Texels a shrunk example is drawn from: black, white and a few saturated colours (8-bit).
TEXEL_PALETTE = ((0, 0, 0, 255), (255, 255, 255, 255), (230, 50, 40, 255), (40, 200, 60, 255),
                 (50, 70, 240, 255), (240, 220, 40, 255), (128, 128, 128, 255), (200, 90, 220, 255))
SIZES = (2, 4, 8, 16)


# ---------------------------------------------------------------- textures

def checker(size, a=(0, 0, 0, 255), c=(255, 255, 255, 255), cell=1):
    """(h, w, 4) uint8 checkerboard of `cell`-texel squares."""
    w, h = (size, size) if np.isscalar(size) else size
    j, i = np.indices((h, w))
    mask = ((i // cell + j // cell) % 2).astype(bool)
    return np.where(mask[..., None], np.array(c, np.uint8), np.array(a, np.uint8))


def stripes(size, axis=0, period=2):
    """High-frequency black/white stripes across `axis` (0: vary along u)."""
    w, h = (size, size) if np.isscalar(size) else size
    j, i = np.indices((h, w))
    on = ((i if axis == 0 else j) % period) < period // 2
    out = np.zeros((h, w, 4), np.uint8)
    out[on] = 255
    out[..., 3] = 255
    return out


def gradient(size):
    """A smooth RGB ramp (u → red, v → green): shows which texel lands where."""
    w, h = (size, size) if np.isscalar(size) else size
    j, i = np.indices((h, w))
    out = np.zeros((h, w, 4), np.uint8)
    out[..., 0] = np.round(255 * (i + 0.5) / w)
    out[..., 1] = np.round(255 * (j + 0.5) / h)
    out[..., 2] = 96
    out[..., 3] = 255
    return out


def level_colours(size):
    """A given mip chain whose every level is one flat colour: the picture shows the level chosen."""
    from conformance.contract.texture import mip_sizes
    chain = mip_sizes((size, size))
    levels = [np.broadcast_to(np.array(TEXEL_PALETTE[(k + 1) % len(TEXEL_PALETTE)], np.uint8), (h, w, 4)).copy()
              for k, (w, h) in enumerate(chain)]
    return levels[0], levels[1:]


def texture(name, texels, mipmaps="none", fmt="rgba8"):
    texels = np.asarray(texels)
    if texels.ndim == 4:
        d, h, w = texels.shape[:3]
        return Texture(name=name, kind="3d", size=(w, h, d), format=fmt, texels=texels, mipmaps=mipmaps)
    h, w = texels.shape[:2]
    return Texture(name=name, size=(w, h), format=fmt, texels=texels, mipmaps=mipmaps)


def sampler(name="tex", *, filt="linear", mip="none", wrap=("repeat", "repeat", "repeat"), aniso=1.0,
            footprint="mip"):
    return Sampler(texture=name, min_filter=filt, mag_filter=filt, mip_filter=mip, wrap=tuple(wrap),
                   max_anisotropy=float(aniso), footprint=footprint)


def stage(smp, *, coords="uv", combine="replace", transform=None):
    return TextureStage(sampler=smp, coords=coords, combine=combine,
                        transform=(np.eye(4) if transform is None else np.asarray(transform)).tolist())


def uv_scale(su, sv, ou=0.0, ov=0.0, sw=1.0):
    """A stage transform u' = su·u + ou, v' = sv·v + ov (row vectors: translation in row 3)."""
    m = np.diag([float(su), float(sv), float(sw), 1.0])
    m[3, :2] = (ou, ov)
    return m


# ---------------------------------------------------------------- surfaces

def facing_quad(uvs=((0, 0), (1, 0), (1, 1), (0, 1)), extent=1.0, z=0.5, colors=None) -> Mesh:
    """A screen-filling (extent 1) quad facing the viewer; uv (0, 0) at the bottom left."""
    e = extent
    pos = [(-e, -e, z), (e, -e, z), (e, e, z), (-e, e, z)]
    return Mesh(positions=pos, uvs=[list(map(float, t)) for t in uvs], indices=[0, 1, 2, 0, 2, 3],
                colors=None if colors is None else [list(c) for c in colors])


def ground_plane(repeat=8.0, depth=12.0, width=3.0, lateral=0.0) -> Mesh:
    """A floor y = 0 from z = 0.5 to `depth`, uv repeating `repeat` times across and along."""
    z0, z1 = 0.5, depth
    pos = [(-width + lateral, 0.0, z0), (width + lateral, 0.0, z0), (width + lateral, 0.0, z1),
           (-width + lateral, 0.0, z1)]
    along = repeat * (z1 - z0) / (2 * width)
    return Mesh(positions=pos, uvs=[[0.0, 0.0], [repeat, 0.0], [repeat, along], [0.0, along]],
                indices=[0, 2, 1, 0, 3, 2])


def grazing_camera(height=0.35, pitch=0.12):
    """View and projection looking along +z over the floor from `height`, tilted down by `pitch`."""
    view = np.asarray(g.translate((0.0, -height, 0.0))) @ g.rotate_x(-pitch)
    return view, g.perspective(1.0, 1.0, 0.1, 40.0)


def scene(size, meshes_stages, textures, *, view=None, projection=None, fid=None, case=None, shading="unlit",
          lights=(), material=None):
    """One draw per (mesh, stages) pair, depth-tested, over the given textures."""
    draws = [b.make_draw(mesh, shading=shading, material=material) for mesh, _ in meshes_stages]
    base = b.make_scene(size, draws, view=view, projection=projection, lights=lights, meta=b.meta(fid, case))
    staged = tuple(replace(d, stages=tuple(stages)) for d, (_, stages) in zip(draws, meshes_stages))
    return base.replace(passes=(replace(base.passes[0], draws=staged),), textures=tuple(textures))


def moved(sc, *, model=None, view=None, projection=None):
    """The one-pass scene with its first draw's model and/or the pass's camera replaced."""
    p = sc.passes[0]
    draws = p.draws
    if model is not None:
        draws = (replace(draws[0], model=np.asarray(model).tolist()),) + draws[1:]
    changes = {"draws": draws}
    if view is not None:
        changes["view"] = np.asarray(view).tolist()
    if projection is not None:
        changes["projection"] = np.asarray(projection).tolist()
    return sc.replace(passes=(replace(p, **changes),) + sc.passes[1:])


# ---------------------------------------------------------------- strategies

@st.composite
def texels(draw, max_side=16, square=False, pow2=False):
    """A small texture from few palette colours; shrinks to 2×2 of black."""
    sides = [s for s in SIZES if s <= max_side]
    w = draw(st.sampled_from(sides))
    h = w if square else draw(st.sampled_from(sides))
    n = draw(st.integers(2, len(TEXEL_PALETTE)))
    idx = draw(st.lists(st.integers(0, n - 1), min_size=w * h, max_size=w * h))
    return np.array([TEXEL_PALETTE[k] for k in idx], np.uint8).reshape(h, w, 4)


def corner_uvs(lo=-2.0, hi=3.0):
    """Per-vertex uv; shrinks towards (0, 0)."""
    return st.tuples(floats(lo, hi), floats(lo, hi))


@st.composite
def textured_triangle(draw, uv_range=(-1.0, 2.0)):
    """One triangle over most of the target, tilted in depth (perspective), random uv per vertex.
    Shrinks to an untilted triangle with uv near the origin."""
    tilt = draw(floats(-1.0, 1.0))
    depth = [2.0 + tilt * k for k in (-0.8, 0.0, 0.8)]
    corners = [(-0.9, -0.9), (0.9, -0.8), (-0.1, 0.9)]
    pos = [(x * z * 0.6, y * z * 0.6, z) for (x, y), z in zip(corners, depth)]
    uvs = [draw(corner_uvs(*uv_range)) for _ in range(3)]
    return Mesh(positions=pos, uvs=[list(t) for t in uvs])


@st.composite
def textured_quad(draw, uv_range=(-1.0, 2.0)):
    """A perspective-tilted quad (two triangles) with a random affine uv map; shrinks to facing."""
    tilt = draw(floats(-1.2, 1.2))
    yaw = draw(floats(-0.8, 0.8))
    corners = [(-0.9, -0.9), (0.9, -0.9), (0.9, 0.9), (-0.9, 0.9)]
    pos = []
    for x, y in corners:
        z = 2.2 + tilt * y + yaw * x
        pos.append((x * z * 0.6, y * z * 0.6, z))
    u0, v0 = draw(corner_uvs(*uv_range))
    su, sv = draw(floats(0.25, 4.0)), draw(floats(0.25, 4.0))
    uvs = [(u0, v0), (u0 + su, v0), (u0 + su, v0 + sv), (u0, v0 + sv)]
    return Mesh(positions=pos, uvs=[list(t) for t in uvs], indices=[0, 1, 2, 0, 2, 3])


def perspective():
    return g.perspective(math.radians(70.0), 1.0, 0.5, 20.0)


def surfaces(uv_range=(-1.0, 2.0)):
    """One triangle (what shrinking ends at) or a tilted quad."""
    return st.one_of(textured_triangle(uv_range), textured_quad(uv_range))
