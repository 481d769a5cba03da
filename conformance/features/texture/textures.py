"""§Textures: texture.nearest, texture.bilinear, texture.wrap (mapping within the bitmap),
texture.volume (3D and solid textures), texture.procedural (computed per pixel) and
texture.combine (several textures per pixel: base × detail, light maps, the combine ops).

Directed cases pin texel-centre conventions (one texel per pixel, half-texel shifts),
magnification of tiny textures, the classic checkerboard on a grazing plane, each wrap mode
over a uv range of several periods; the strategies draw random texels and random uv maps on one
triangle or a tilted quad.
"""
from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.scene import Material, Mesh
from conformance.contract.texture import PATTERNS, Texture, WRAPS
from conformance.features import build as b
from conformance.features.strategies import floats
from conformance.features.texture import scenes as S


def _one(size, fid, case, mesh, texels, smp, *, mipmaps="none", view=None, projection=None, combine="replace",
         transform=None, coords="uv"):
    tex = S.texture("tex", texels, mipmaps=mipmaps)
    return case, S.scene(size, [(mesh, [S.stage(smp, combine=combine, transform=transform, coords=coords)])],
                         [tex], view=view, projection=projection, fid=fid, case=case)


# ---------------------------------------------------------------- nearest, bilinear

def _filter_directed(fid, filt):
    def directed(size):
        out = []
        n = size
        # one texel per pixel, texel centres on pixel centres: the image is the texture itself
        out.append(_one(size, fid, "one_texel_per_pixel", S.facing_quad(), S.gradient(n), S.sampler(filt=filt)))
        # the same shifted by a quarter texel: nearest keeps the texel, linear blends neighbours
        q = 0.25 / n
        out.append(_one(size, fid, "quarter_texel_shift",
                        S.facing_quad(uvs=((q, q), (1 + q, q), (1 + q, 1 + q), (q, 1 + q))),
                        S.checker(n), S.sampler(filt=filt)))
        # magnification: a 2x2 and a 4x4 texture over the whole target
        out.append(_one(size, fid, "magnify_2x2", S.facing_quad(), S.checker(2, (230, 50, 40, 255)),
                        S.sampler(filt=filt)))
        out.append(_one(size, fid, "magnify_4x4_palette", S.facing_quad(),
                        np.array(S.TEXEL_PALETTE * 2, np.uint8).reshape(4, 4, 4), S.sampler(filt=filt)))
        # perspective: the checkerboard floor (perspective-correct uv, minification far away)
        view, proj = S.grazing_camera()
        out.append(_one(size, fid, "checker_floor", S.ground_plane(repeat=4.0), S.checker(8),
                        S.sampler(filt=filt), view=view, projection=proj))
        out.append(_one(size, fid, "tilted_quad_gradient",
                        Mesh(positions=[(-0.6, -0.6, 1.0), (1.8, -1.8, 3.0), (1.8, 1.8, 3.0), (-0.6, 0.6, 1.0)],
                             uvs=[[0, 0], [1, 0], [1, 1], [0, 1]], indices=[0, 1, 2, 0, 2, 3]),
                        S.gradient(8), S.sampler(filt=filt), projection=S.perspective()))
        return out
    return directed


def _filter_strategy(fid, filt):
    def strategy(size):
        @st.composite
        def scenes(draw):
            tex = draw(S.texels())
            mesh = draw(S.surfaces())
            wrap = draw(st.sampled_from(WRAPS))
            smp = S.sampler(filt=filt, wrap=(wrap, wrap, "repeat"))
            return _one(size, fid, None, mesh, tex, smp, projection=S.perspective())[1]
        return scenes()
    return strategy


nearest_directed = _filter_directed("texture.nearest", "nearest")
nearest_strategy = _filter_strategy("texture.nearest", "nearest")
bilinear_directed = _filter_directed("texture.bilinear", "linear")
bilinear_strategy = _filter_strategy("texture.bilinear", "linear")


# ---------------------------------------------------------------- wrap

def wrap_directed(size):
    fid = "texture.wrap"
    out = []
    uvs = ((-1.5, -1.5), (2.5, -1.5), (2.5, 2.5), (-1.5, 2.5))
    for s_mode in WRAPS:
        for t_mode in WRAPS:
            for filt in ("nearest", "linear"):
                out.append(_one(size, fid, f"{s_mode}_{t_mode}_{filt}", S.facing_quad(uvs=uvs), S.gradient(4),
                                S.sampler(filt=filt, wrap=(s_mode, t_mode, "repeat"))))
    view, proj = S.grazing_camera()
    for mode in WRAPS:
        out.append(_one(size, fid, f"floor_{mode}", S.ground_plane(repeat=3.0, depth=6.0), S.gradient(4),
                        S.sampler(filt="linear", wrap=(mode, mode, "repeat")), view=view, projection=proj))
    return out


def wrap_strategy(size):
    @st.composite
    def scenes(draw):
        tex = draw(S.texels(max_side=8))
        mesh = draw(S.surfaces(uv_range=(-3.0, 4.0)))
        wrap = (draw(st.sampled_from(WRAPS)), draw(st.sampled_from(WRAPS)), "repeat")
        smp = S.sampler(filt=draw(st.sampled_from(("nearest", "linear"))), wrap=wrap)
        return _one(size, "texture.wrap", None, mesh, tex, smp, projection=S.perspective())[1]
    return scenes()


# ---------------------------------------------------------------- volume

def _volume_texels(n, kind="checker"):
    k, j, i = np.indices((n, n, n))
    out = np.zeros((n, n, n, 4), np.uint8)
    if kind == "checker":
        on = (i + j + k) % 2 == 1
        out[on] = (240, 220, 40, 255)
        out[~on] = (50, 70, 240, 255)
    else:
        out[..., 0] = np.round(255 * (i + 0.5) / n)
        out[..., 1] = np.round(255 * (j + 0.5) / n)
        out[..., 2] = np.round(255 * (k + 0.5) / n)
    out[..., 3] = 255
    return out


def _volume_scene(size, case, mesh, texels, smp, coords, transform=None, projection=None, view=None):
    tex = S.texture("vol", texels)
    return case, S.scene(size, [(mesh, [S.stage(smp, coords=coords, transform=transform)])], [tex],
                         projection=projection, view=view, fid="texture.volume", case=case)


def _half_offset():
    """Object positions in [-1, 1]³ → texture coordinates in [0, 1]³."""
    m = np.diag([0.5, 0.5, 0.5, 1.0])
    m[3, :3] = 0.5
    return m


def volume_directed(size):
    out = []
    quad = S.facing_quad()
    slab = Mesh(positions=quad.positions, indices=quad.indices,
                uvw=[[0, 0, 0.1], [1, 0, 0.4], [1, 1, 0.9], [0, 1, 0.6]])
    for filt in ("nearest", "linear"):
        out.append(_volume_scene(size, f"oblique_slice_{filt}", slab, _volume_texels(4, "ramp"),
                                 S.sampler("vol", filt=filt), "uvw"))
    # a solid texture: the cube's object-space position picks the texel (wood/marble style)
    cube = b.cube_mesh()
    cube = Mesh(positions=cube.positions, indices=cube.indices)
    model = np.asarray(g.rotate_y(0.6)) @ g.rotate_x(0.4) @ g.translate((0.0, 0.0, 3.0))
    for filt in ("nearest", "linear"):
        name, sc = _volume_scene(size, f"solid_cube_{filt}", cube, _volume_texels(4, "checker"),
                                 S.sampler("vol", filt=filt, wrap=("repeat",) * 3), "object",
                                 transform=_half_offset(), projection=S.perspective())
        out.append((name, S.moved(sc, model=model)))
    return out


def volume_strategy(size):
    @st.composite
    def scenes(draw):
        n = draw(st.sampled_from((2, 4, 8)))
        idx = draw(st.lists(st.integers(0, len(S.TEXEL_PALETTE) - 1), min_size=n ** 3, max_size=n ** 3))
        tex = np.array([S.TEXEL_PALETTE[k] for k in idx], np.uint8).reshape(n, n, n, 4)
        base = draw(S.surfaces())
        uvw = [[u, v, draw(floats(-0.5, 1.5))] for u, v in np.asarray(base.uvs)]
        mesh = Mesh(positions=base.positions, indices=base.indices, uvw=uvw)
        wrap = tuple(draw(st.sampled_from(WRAPS)) for _ in range(3))
        smp = S.sampler("vol", filt=draw(st.sampled_from(("nearest", "linear"))), wrap=wrap)
        return _volume_scene(size, None, mesh, tex, smp, "uvw", projection=S.perspective())[1]
    return scenes()


# ---------------------------------------------------------------- procedural

def _procedural_scene(size, case, mesh, pattern, freq, coords, dims=2, colors=((0.1, 0.1, 0.4, 1.0), (0.95, 0.8, 0.3, 1.0)),
                      projection=None, transform=None, model=None):
    kind = "3d" if dims == 3 else "2d"
    tex = Texture(name="proc", kind=kind, size=(1,) * dims, pattern=pattern, frequency=tuple(freq),
                  colors=colors)
    smp = S.sampler("proc", filt="nearest")
    sc = S.scene(size, [(mesh, [S.stage(smp, coords=coords, transform=transform)])], [tex],
                 projection=projection, fid="texture.procedural", case=case)
    return case, (sc if model is None else S.moved(sc, model=model))


def procedural_directed(size):
    out = []
    quad = S.facing_quad()
    for pattern in PATTERNS[1:]:
        out.append(_procedural_scene(size, f"{pattern}_facing", quad, pattern, (4.0, 3.0, 0.0), "uv"))
    view, proj = S.grazing_camera()
    floor = S.ground_plane(repeat=1.0)
    _, sc = _procedural_scene(size, "checker_floor_uv", floor, "checker", (4.0, 4.0, 0.0), "uv")
    out.append(("checker_floor_uv", S.moved(sc, view=view, projection=proj)))
    cube = b.cube_mesh()
    cube = Mesh(positions=cube.positions, indices=cube.indices)
    model = np.asarray(g.rotate_y(0.5)) @ g.rotate_x(0.3) @ g.translate((0.0, 0.0, 3.0))
    out.append(_procedural_scene(size, "wood_rings_solid_cube", cube, "rings", (3.0, 3.0, 1.0), "object", dims=3,
                                 projection=S.perspective(), model=model))
    out.append(_procedural_scene(size, "sine_eye_space", cube, "sine", (1.5, 2.0, 0.5), "eye", dims=3,
                                 projection=S.perspective(), model=model))
    return out


def procedural_strategy(size):
    @st.composite
    def scenes(draw):
        mesh = draw(S.surfaces())
        pattern = draw(st.sampled_from(PATTERNS[1:]))
        freq = (draw(floats(0.5, 6.0)), draw(floats(0.5, 6.0)), draw(floats(0.0, 3.0)))
        coords = draw(st.sampled_from(("uv", "object", "eye")))
        dims = 2 if coords == "uv" else draw(st.sampled_from((2, 3)))
        return _procedural_scene(size, None, mesh, pattern, freq, coords, dims=dims, projection=S.perspective())[1]
    return scenes()


# ---------------------------------------------------------------- combine

def _combine_scene(size, case, mesh, stages_spec, *, shading="unlit", lights=(), projection=None, view=None,
                   material=None):
    textures, stages = [], []
    for k, (texels, smp_kwargs, op, transform) in enumerate(stages_spec):
        name = f"t{k}"
        textures.append(S.texture(name, texels, mipmaps=smp_kwargs.pop("mipmaps", "none")))
        stages.append(S.stage(S.sampler(name, **smp_kwargs), combine=op, transform=transform))
    return case, S.scene(size, [(mesh, stages)], textures, shading=shading, lights=lights, projection=projection,
                         view=view, material=material, fid="texture.combine", case=case)


def _detail(n):
    rng = np.random.default_rng(7)
    t = rng.integers(150, 256, (n, n, 1)).repeat(4, axis=2).astype(np.uint8)
    t[..., 3] = 255
    return t


def _lightmap(n):
    j, i = np.indices((n, n))
    r = np.hypot(i + 0.5 - n / 2, j + 0.5 - n / 2) / (n / 2)
    v = np.clip(255 * (1.0 - 0.8 * r), 40, 255).astype(np.uint8)
    out = np.stack([v, v, (v * 0.9).astype(np.uint8), np.full_like(v, 255)], axis=-1)
    return out


def _decal(n):
    t = S.checker(n, (0, 0, 0, 0), (240, 220, 40, 255), cell=2)
    return t


def combine_directed(size):
    quad = S.facing_quad(colors=[b.RED, b.GREEN, b.BLUE, b.WHITE])
    base = S.gradient(8)
    out = [
        _combine_scene(size, "base_times_detail", S.facing_quad(),
                       [(base, {}, "replace", None), (_detail(8), {}, "modulate", S.uv_scale(4, 4))]),
        _combine_scene(size, "light_map", S.facing_quad(),
                       [(S.checker(8, cell=2), {"filt": "nearest"}, "replace", None),
                        (_lightmap(8), {}, "modulate", None)]),
    ]
    for op in ("modulate", "add", "decal", "replace"):
        out.append(_combine_scene(size, f"{op}_over_vertex_colours", quad, [(_decal(8), {"filt": "nearest"}, op, None)]))
    # each op followed by another stage, which reads what it left (an add over bright vertex
    # colours goes above 1 before the next stage)
    bright = S.facing_quad(colors=[b.WHITE, b.YELLOW, b.CYAN, b.shade_of(b.WHITE, 0.8)])
    for op in ("modulate", "add", "decal", "replace"):
        out.append(_combine_scene(size, f"{op}_then_modulate", bright,
                                  [(_decal(8), {"filt": "nearest"}, op, None), (_lightmap(8), {}, "modulate", None)]))
    lit = Mesh(positions=[(-1, -1, 0.5), (1, -1, 0.5), (1, 1, 0.5), (-1, 1, 0.5)], indices=[0, 1, 2, 0, 2, 3],
               uvs=[[0, 0], [1, 0], [1, 1], [0, 1]], normals=[[0.3, 0.2, -1.0]] * 4)
    out.append(_combine_scene(size, "modulate_gouraud_lit", lit, [(base, {}, "modulate", None)], shading="gouraud",
                              lights=(b.directional((0.2, -0.3, 1.0)),), material=Material(kd=0.9, ka=0.2)))
    return out


def combine_strategy(size):
    @st.composite
    def scenes(draw):
        mesh = draw(S.surfaces())
        colours = [draw(st.sampled_from(b.PALETTE)) for _ in range(3 if mesh.indices is None else 4)]
        mesh = Mesh(positions=mesh.positions, uvs=mesh.uvs, indices=mesh.indices, colors=colours)
        n = draw(st.integers(1, 3))
        spec = []
        for _ in range(n):
            texels = draw(S.texels(max_side=8))
            if draw(st.booleans()):
                texels = texels.copy()
                texels[..., 3] = np.array(draw(st.lists(st.sampled_from((0, 128, 255)), min_size=texels[..., 3].size,
                                                         max_size=texels[..., 3].size)), np.uint8).reshape(texels.shape[:2])
            op = draw(st.sampled_from(("modulate", "add", "decal", "replace")))
            scale = draw(st.sampled_from((1.0, 2.0, 4.0)))
            spec.append((texels, {"filt": draw(st.sampled_from(("nearest", "linear")))}, op, S.uv_scale(scale, scale)))
        return _combine_scene(size, None, mesh, spec, projection=S.perspective())[1]
    return scenes()
