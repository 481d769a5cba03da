"""§Example program: shader.seed_program — the lecture's vertex and pixel shader run as written
(docs/spec.md, "The lecture's program"): view-space Phong per vertex with exponent 8 and an
ungated highlight, then texture(uv) · diffuse + specular per pixel, trilinear sampling; lit from in
front, grazing (N·L changes sign across the bent patch) or from behind (only ambient and the
ungated highlight remain).

The texture is magnified everywhere (a few texels over tens of pixels, the patch facing the
viewer within ±60°), so its trilinear lookup is the bilinear lookup of level 0 on every
renderer; minification is the texture family's question.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.advanced import Program
from conformance.contract.scene import Material, Scene
from conformance.contract.texture import Texture
from conformance.features import build as b
from conformance.features.strategies import floats

FID = "shader.seed_program"
VIEW = g.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
PROJECTION = g.perspective(50 * b.DEG, 1.0, 0.5, 20.0)


def texture(side=4, seed=0, name="tex") -> Texture:
    """A side×side rgba8 texture of distinct soft colours, with an automatic mip chain (the
    program's sampler is trilinear)."""
    rng = np.random.default_rng(seed)
    rgb = 0.35 + 0.6 * rng.random((side, side, 3))
    rgba = np.concatenate([rgb, np.ones((side, side, 1))], axis=-1)
    return Texture(name=name, kind="2d", size=(side, side), texels=np.rint(rgba * 255).astype(int).tolist(),
                   mipmaps="auto")


def bent_patch(cells=4, bend=0.6, size=1.8):
    """A (cells × cells) grid facing +z, bent about the y axis (a cylinder section), with
    outward unit normals and uvs over [0, 1]²."""
    pos, nor, uv = [], [], []
    for j in range(cells + 1):
        for i in range(cells + 1):
            u, v = i / cells, j / cells
            a = bend * (u - 0.5)
            x = size * (u - 0.5) if bend == 0 else math.sin(a) * size / bend
            z = 0.0 if bend == 0 else (math.cos(a) - 1.0) * size / bend
            pos.append((x, size * (v - 0.5), z))
            nor.append((math.sin(a), 0.0, math.cos(a)))
            uv.append((u, v))
    idx = []
    for j in range(cells):
        for i in range(cells):
            q = j * (cells + 1) + i
            idx += [q, q + 1, q + cells + 2, q, q + cells + 2, q + cells + 1]
    return replace(b.mesh(pos, [(1, 1, 1, 1)] * len(pos), indices=idx, normals=nor), uvs=uv)


def program_draw(m, material=None, model=None):
    mat = material or Material(ka=0.25, kd=0.7, ks=0.6)
    return replace(b.make_draw(m, model=model, material=mat, shading="gouraud"), program=Program(texture="tex"))


def _scene(size, name, draws, light, tex):
    empty = b.make_scene(size, [], view=VIEW, projection=PROJECTION, lights=[light], meta=b.meta(FID, name))
    return name, Scene(target=empty.target, passes=(replace(empty.passes[0], draws=tuple(draws)),),
                       textures=(tex,), meta=empty.meta)


KEY = b.directional((0.3, -0.4, -1.0))


def directed(size):
    return [
        _scene(size, "lecture_program_flat_quad", [program_draw(bent_patch(1, 0.0))], KEY, texture()),
        _scene(size, "exponent_8_highlight_on_a_bent_patch", [program_draw(bent_patch(6, 1.2))],
               b.directional((0.0, 0.0, -1.0)), texture(seed=1)),
        _scene(size, "coloured_light_and_ambient",
               [program_draw(bent_patch(4, 0.8), Material(ka=0.4, kd=0.5, ks=0.8))],
               b.directional((-0.5, 0.3, -1.0), (1.0, 0.8, 0.6)), texture(seed=2)),
        _scene(size, "turned_patch", [program_draw(bent_patch(4, 0.6), model=g.rotate_y(0.6) @ g.rotate_x(0.3))],
               KEY, texture(seed=3)),
        # the clamps: N·L < 0 at every vertex (only ambient and the ungated highlight remain), and a
        # light grazing the bent patch so that N·L changes sign across it
        _scene(size, "light_behind_the_patch", [program_draw(bent_patch(4, 0.6))],
               b.directional((0.2, -0.3, 1.0)), texture(seed=4)),
        _scene(size, "grazing_light_across_a_bent_patch", [program_draw(bent_patch(6, 1.2))],
               b.directional((1.0, 0.0, 0.0)), texture(seed=5)),
    ]


def strategy(size):
    @st.composite
    def scenes(draw):
        cells = draw(st.integers(1, 5))
        bend = draw(floats(0.0, 1.4))
        model = g.rotate_x(draw(floats(-0.5, 0.5))) @ g.rotate_y(draw(floats(-0.7, 0.7)))
        mat = Material(ka=draw(floats(0.0, 0.5)), kd=draw(floats(0.2, 0.9)), ks=draw(floats(0.0, 1.0)))
        # the light's z from in front (-1, where it shrinks) through grazing to behind the patch
        z = draw(st.one_of(st.just(-1.0), floats(-1.0, 1.0)))
        light = b.directional((draw(floats(-0.7, 0.7)), draw(floats(-0.7, 0.7)), z if abs(z) > 1e-3 else -1.0),
                              (draw(floats(0.5, 1.0)), draw(floats(0.5, 1.0)), draw(floats(0.5, 1.0))))
        tex = texture(draw(st.sampled_from((2, 4))), draw(st.integers(0, 1000)))
        return _scene(size, None, [program_draw(bent_patch(cells, bend), mat, model)], light, tex)[1]
    return scenes()
