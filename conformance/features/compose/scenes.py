"""The composition family's scene builders and strategy pieces: small textures (2×2 up to 8×8,
with and without holes in their alpha), surfaces that carry every attribute a family reads
(uvs, normals, colours), the state of each family as a hypothesis strategy, and one draw that
takes state from all of them at once.

Directed cases use the identity view and projection: a surface's eye distance is the z written
in the scene, every pixel's texel is a matter of counting, and a person can work out a pixel by
hand (tests/test_compose_family.py does, and holds a real OpenGL driver to it). Strategies shrink
towards one triangle with one 2×2 texture in one pass, so a failure reads as "this texel, this
fog, this test" and not as a busy picture.

Scene building only, like build.py: the final numbers go into the Scene; nothing here samples,
fogs or blends.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.contract.fragment import AlphaTest, Blend, Fog, Stencil
from conformance.contract.scene import Material, Mesh, Pass, Scene, Target
from conformance.contract.texture import Sampler, Texture, TextureStage
from conformance.features import build as b
from conformance.features.strategies import floats

FAMILY = "compose"
OVER = Blend(enabled=True, src_rgb="src_alpha", dst_rgb="one_minus_src_alpha",
             src_alpha="one", dst_alpha="one_minus_src_alpha")
WHITE = (1.0, 1.0, 1.0, 1.0)                   # build.WHITE is a 0.95 grey; here white is white
FACING = (0.0, 0.0, -1.0)                      # a normal towards the viewer (who looks along +z)
HEADLIGHT = b.directional((0.0, 0.0, 1.0))     # straight along the view: N·L = 1 on a facing surface
COMBINES = ("modulate", "add", "decal", "replace")
# Texels a shrunk example is drawn from (8-bit RGBA): opaque colours, and alphas 0, ½ and 1 for
# the alpha test and blending to read.
OPAQUE_TEXELS = ((0, 0, 0, 255), (255, 255, 255, 255), (200, 40, 40, 255), (40, 200, 60, 255),
                 (40, 60, 220, 255), (220, 200, 40, 255))
ALPHAS = (255, 0, 128)


def texels2(bottom_left, bottom_right, top_left, top_right):
    """A 2×2 texel array by where each texel lands on a facing quad with uv (0, 0) bottom left."""
    return np.array([[bottom_left, bottom_right], [top_left, top_right]], np.int64)


# the directed cases' textures: a base of four colours, a light map of four greys, foliage
# (opaque leaves, holes of alpha 0)
BASE = texels2((200, 40, 40, 255), (40, 200, 40, 255), (40, 40, 200, 255), (200, 200, 40, 255))
LIGHT_MAP = texels2((255, 255, 255, 255), (128, 128, 128, 255), (64, 64, 64, 255), (192, 192, 192, 255))
FOLIAGE = texels2((40, 160, 40, 255), (0, 0, 0, 0), (0, 0, 0, 0), (40, 160, 40, 255))


# ---------------------------------------------------------------- builders

def texture(name, texels, mipmaps="none") -> Texture:
    """A 2d rgba8 texture from an (h, w, 4) array of integers 0..255."""
    arr = np.asarray(texels, dtype=np.int64)
    return Texture(name=name, size=(arr.shape[1], arr.shape[0]), texels=arr.tolist(), mipmaps=mipmaps)


def stage(name, combine="replace", *, filt="nearest", mip="none", wrap="repeat", transform=None,
          coords="uv") -> TextureStage:
    return TextureStage(sampler=Sampler(texture=name, min_filter=filt, mag_filter=filt, mip_filter=mip,
                                        wrap=(wrap, wrap, wrap)),
                        coords=coords, combine=combine,
                        transform=(np.eye(4) if transform is None else np.asarray(transform)).tolist())


def uv_scale(s) -> np.ndarray:
    return np.diag([float(s), float(s), 1.0, 1.0])


def quad(x0, y0, x1, y1, z0, z1=None, *, color=(1.0, 1.0, 1.0, 1.0), uv=(0.0, 0.0, 1.0, 1.0)) -> Mesh:
    """An axis-aligned quad in NDC, facing the viewer, with uvs (u0, v0) bottom left to (u1, v1)
    top right and normals towards the viewer; z runs from z0 (bottom) to z1 (top): a floor seen
    from above under the identity projection."""
    z1 = z0 if z1 is None else z1
    u0, v0, u1, v1 = uv
    return Mesh(positions=[(x0, y0, z0), (x1, y0, z0), (x1, y1, z1), (x0, y1, z1)],
                uvs=[(u0, v0), (u1, v0), (u1, v1), (u0, v1)], normals=[FACING] * 4,
                colors=[tuple(color)] * 4, indices=[0, 1, 2, 0, 2, 3])


def triangle(corners, z, *, color=(1.0, 1.0, 1.0, 1.0), uvs=((0.0, 0.0), (1.0, 0.0), (0.5, 1.0))) -> Mesh:
    return Mesh(positions=[(x, y, z) for x, y in corners], uvs=[tuple(t) for t in uvs],
                normals=[FACING] * 3, colors=[tuple(color)] * 3)


def backdrop(z, color) -> Mesh:
    """One triangle covering the whole target at depth z (a backdrop that costs one triangle)."""
    return triangle([(-1.0, -1.0), (3.0, -1.0), (-1.0, 3.0)], z, color=color, uvs=((0, 0), (2, 0), (0, 2)))


def draw(mesh, stages=(), *, shading="unlit", material=None, **state):
    """A draw of `mesh` with texture stages and any RenderState fields (fog=, alpha=, blend=, …;
    None leaves a field off)."""
    state = {k: v for k, v in state.items() if v is not None}
    return replace(b.make_draw(mesh, shading=shading, material=material, **state), stages=tuple(stages))


def lit(mesh, stages=(), *, color=(1.0, 1.0, 1.0, 1.0), ka=0.2, kd=0.6, ks=0.0, shading="gouraud", **state):
    """A lit draw (no highlight by default: the headlight on a facing surface gives C·(ka + kd))."""
    return draw(mesh, stages, shading=shading, material=Material(color=tuple(color), ka=ka, kd=kd, ks=ks), **state)


def scene(size, fid, case, passes, textures=(), **target) -> Scene:
    """A scene of `passes` (a list of Pass, or of draws for one pass) over `textures`."""
    if passes and not isinstance(passes[0], Pass):
        passes = [b.make_pass(passes, lights=(HEADLIGHT,))]
    return Scene(target=Target(width=size, height=size, **target), passes=tuple(passes),
                 textures=tuple(textures), meta=b.meta(fid, case))


def linear_fog(color=(0.5, 0.5, 0.5), start=0.0, end=1.0) -> Fog:
    return Fog(mode="linear", color=tuple(color), start=start, end=end)


# ---------------------------------------------------------------- strategies: one family each

@st.composite
def texels(draw_, *, alpha=False, max_side=4):
    """A small rgba8 texel array; shrinks to 2×2 of opaque black (alpha: holes and halves too)."""
    side = draw_(st.sampled_from([s for s in (2, 4, 8) if s <= max_side]))
    idx = draw_(st.lists(st.integers(0, len(OPAQUE_TEXELS) - 1), min_size=side * side, max_size=side * side))
    arr = np.array([OPAQUE_TEXELS[k] for k in idx], np.int64).reshape(side, side, 4)
    if alpha:
        arr[..., 3] = np.array(draw_(st.lists(st.sampled_from(ALPHAS), min_size=side * side,
                                              max_size=side * side))).reshape(side, side)
    return arr


@st.composite
def surface(draw_, *, z=(0.2, 0.8), extent=0.9):
    """A triangle (what shrinking ends at) or a quad, facing the viewer, z drawn per surface and
    tilted bottom to top (a floor), uvs over [0, 1]² scaled by a drawn repeat."""
    z0, z1 = draw_(floats(*z)), draw_(floats(*z))
    x0, y0 = draw_(floats(-extent, 0.0)), draw_(floats(-extent, 0.0))
    x1, y1 = x0 + draw_(floats(0.6, extent)), y0 + draw_(floats(0.6, extent))
    rep = draw_(st.sampled_from((1.0, 2.0, 0.5)))
    colour = draw_(st.sampled_from(b.PALETTE[:6] + ((1.0, 1.0, 1.0, 1.0),)))
    if draw_(st.booleans()):
        m = quad(x0, y0, x1, y1, z0, z1, color=colour, uv=(0.0, 0.0, rep, rep))
    else:
        m = Mesh(positions=[(x0, y0, z0), (x1, y0, z0), ((x0 + x1) / 2, y1, z1)],
                 uvs=[(0.0, 0.0), (rep, 0.0), (rep / 2, rep)], normals=[FACING] * 3, colors=[colour] * 3)
    return m


@st.composite
def stages_and_textures(draw_, prefix, *, alpha=False, at_least=1, at_most=2):
    """1–2 texture stages with their textures (names prefixed), each a drawn combine and filter."""
    stages, textures = [], []
    for k in range(draw_(st.integers(at_least, at_most))):
        name = f"{prefix}{k}"
        textures.append(texture(name, draw_(texels(alpha=alpha))))
        op = draw_(st.sampled_from(("replace",) + COMBINES if k == 0 else ("modulate",) + COMBINES))
        stages.append(stage(name, op, filt=draw_(st.sampled_from(("nearest", "linear"))),
                            wrap=draw_(st.sampled_from(("repeat", "clamp", "mirror"))),
                            transform=uv_scale(draw_(st.sampled_from((1.0, 2.0, 3.0))))))
    return stages, textures


@st.composite
def fog(draw_):
    mode = draw_(st.sampled_from(("linear", "exp", "exp2")))
    color = (draw_(floats(0.0, 1.0)), draw_(floats(0.0, 1.0)), draw_(floats(0.0, 1.0)))
    if mode == "linear":
        start = draw_(floats(-0.5, 0.6))
        return Fog(mode="linear", color=color, start=start, end=start + draw_(floats(0.3, 1.5)))
    return Fog(mode=mode, color=color, density=draw_(floats(0.0, 3.0)))


def alpha_test():
    return st.builds(AlphaTest, func=st.sampled_from(("greater", "gequal", "less", "notequal")),
                     ref=st.sampled_from((0.25, 0.5, 0.75)))


def blend():
    return st.sampled_from((OVER, Blend(enabled=True, src_rgb="one", dst_rgb="one"),
                            Blend(enabled=True, src_rgb="dst_color", dst_rgb="zero"),
                            Blend(enabled=True, src_rgb="one_minus_dst_alpha", dst_rgb="src_alpha")))


def stencil():
    return st.builds(Stencil, test=st.just(True), func=st.sampled_from(("always", "equal", "notequal")),
                     ref=st.integers(0, 2), dppass=st.sampled_from(("keep", "incr", "replace", "invert")),
                     dpfail=st.sampled_from(("keep", "zero")), sfail=st.sampled_from(("keep", "decr")))


def maybe(strategy, forced):
    """The state a family contributes: `strategy` when forced, nothing when forbidden (False), else
    either (shrinking to nothing)."""
    if forced is True:
        return strategy
    if forced is False:
        return st.none()
    return st.one_of(st.none(), strategy)


# ---------------------------------------------------------------- one draw, every family

@st.composite
def mixed_draw(draw_, prefix, *, lit_=None, fog_=None, alpha_=None, blend_=None, stencil_=None,
               alpha_texels=None, stages=(1, 2), mesh=None):
    """(Draw, textures): a surface with texture stages (texture), lighting (core), and fog, the
    alpha test, blending and the stencil (fragment), each forced on (True), off (False) or drawn
    (None). Shrinks to one unlit triangle with one 2×2 replace stage and no fragment state."""
    m = mesh if mesh is not None else draw_(surface())
    holes = draw_(st.booleans()) if alpha_texels is None else alpha_texels
    stage_list, textures = draw_(stages_and_textures(prefix, alpha=holes, at_least=stages[0], at_most=stages[1]))
    state = {}
    for key, strategy, forced in (("fog", fog(), fog_), ("alpha", alpha_test(), alpha_),
                                  ("blend", blend(), blend_), ("stencil", stencil(), stencil_)):
        value = draw_(maybe(strategy, forced))
        if value is not None:
            state[key] = value
    lighting = draw_(maybe(st.sampled_from(("gouraud", "phong", "flat")), lit_))
    if lighting:
        ks = draw_(st.sampled_from((0.0, 0.5)))
        return lit(m, stage_list, color=WHITE, ks=ks, shading=lighting, **state), textures
    return draw(m, stage_list, **state), textures

