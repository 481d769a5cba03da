"""§Environment mapping: envmap.sphere, envmap.cube, envmap.bump — the reflection of the
surroundings from a sphere map or a cube map indexed by the eye-space reflection vector, and
environment-map bump mapping (docs/spec.md, "Environment mapping").

The maps are smooth images, so a bilinear lookup has no steps a float error could jump; every
cube face has a grey border ring, so the colour is continuous across face edges whichever face
a direction on an edge selects, while each face's interior (its own colour, brighter towards
+s and towards +t) tells the faces and their orientation apart. Sphere-mapped objects are
mirror patches that face the viewer, so no reflection comes near the map's singular rim
(R pointing straight away from the viewer).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from hypothesis import strategies as st

from conformance.contract import geometry as g
from conformance.contract.advanced import Envmap
from conformance.contract.scene import Scene
from conformance.contract.texture import Texture
from conformance.features import build as b
from conformance.features.strategies import floats

PROJECTION = g.perspective(50 * b.DEG, 1.0, 0.5, 20.0)
GREY = (0.5, 0.5, 0.5)


def sphere_map(side=32, name="sky") -> Texture:
    """A smooth 2d sphere map: red grows with s, green with t, blue a gentle wave."""
    s = (np.arange(side) + 0.5) / side
    S, T = np.meshgrid(s, s)
    rgb = np.stack([0.15 + 0.8 * S, 0.15 + 0.8 * T, 0.5 + 0.35 * np.sin(2 * math.pi * (S + 0.5 * T))], -1)
    return _texture(name, "2d", (side, side), rgb)


def cube_map(side=8, name="room", colors=None) -> Texture:
    """Six faces (+x −x +y −y +z −z): a grey border ring, inside each its own colour, brighter
    towards +s and +t."""
    colors = colors or [b.palette(i)[:3] for i in range(6)]
    s = (np.arange(side) + 0.5) / side
    S, T = np.meshgrid(s, s)
    faces = []
    for c in colors:
        ramp = (0.55 + 0.3 * S + 0.15 * T)[..., None]
        face = np.clip(np.asarray(c)[None, None] * ramp, 0, 1)
        face[0, :] = face[-1, :] = face[:, 0] = face[:, -1] = GREY
        faces.append(face)
    return _texture(name, "cube", (side, side), np.stack(faces))


def bump_texture(side=16, name="dents", frequency=(2.0, 1.0)) -> Texture:
    """(du, dv) = 2·(red, green) − 1: smooth waves."""
    s = (np.arange(side) + 0.5) / side
    S, T = np.meshgrid(s, s)
    rgb = np.stack([0.5 + 0.4 * np.sin(2 * math.pi * frequency[0] * S),
                    0.5 + 0.4 * np.cos(2 * math.pi * frequency[1] * T), np.full_like(S, 0.5)], -1)
    return _texture(name, "2d", (side, side), rgb)


def _texture(name, kind, size, rgb) -> Texture:
    rgba = np.concatenate([rgb, np.ones(rgb.shape[:-1] + (1,))], axis=-1)
    return Texture(name=name, kind=kind, size=size, texels=np.rint(rgba * 255).astype(int).tolist())


def mirror_patch(cells=4, curvature=0.6, size=1.6):
    """A square facing +z whose normals tilt outwards like a convex mirror's, with uvs."""
    pos, nor, uv = [], [], []
    for j in range(cells + 1):
        for i in range(cells + 1):
            u, v = i / cells, j / cells
            x, y = size * (u - 0.5), size * (v - 0.5)
            n = np.array([curvature * x, curvature * y, 1.0])
            pos.append((x, y, 0.0))
            nor.append(tuple(n / np.linalg.norm(n)))
            uv.append((u, v))
    idx = []
    for j in range(cells):
        for i in range(cells):
            a = j * (cells + 1) + i
            idx += [a, a + 1, a + cells + 2, a, a + cells + 2, a + cells + 1]
    return replace(b.mesh(pos, [(1, 1, 1, 1)] * len(pos), indices=idx, normals=nor), uvs=uv)


def env_draw(m, env, model=None):
    return replace(b.make_draw(m, model=model, shading="phong"), envmap=env)


def _scene(size, fid, name, draws, textures, eye=(0.0, 0.0, 3.2)):
    """(name, scene) drawing `draws` with the scene textures they name (the scene is built
    empty first: an environment map's texture must exist when its draw is validated)."""
    empty = b.make_scene(size, [], view=g.look_at(eye, (0.0, 0.0, 0.0)), projection=PROJECTION,
                         meta=b.meta(fid, name))
    return name, Scene(target=empty.target, passes=(replace(empty.passes[0], draws=tuple(draws)),),
                       textures=tuple(textures), meta=empty.meta)


def _orbit(yaw, pitch, r=3.2):
    return (r * math.sin(yaw) * math.cos(pitch), r * math.sin(pitch), r * math.cos(yaw) * math.cos(pitch))


def _yaw_to_face(yaw):
    """The patch turned to face a viewer at that yaw (its normal +z rotated about y)."""
    return g.rotate_y(yaw)


# ---------------------------------------------------------------- envmap.sphere

def sphere_directed(size):
    fid, sky = "envmap.sphere", sphere_map()
    env = Envmap(texture="sky", mapping="sphere")
    return [
        _scene(size, fid, "flat_mirror_reflects_the_centre", [env_draw(mirror_patch(curvature=0.0), env)], [sky]),
        _scene(size, fid, "convex_mirror", [env_draw(mirror_patch(), env)], [sky]),
        _scene(size, fid, "camera_turned_eye_space_reflection",
               [env_draw(mirror_patch(), env, model=_yaw_to_face(0.7))], [sky], eye=_orbit(0.7, 0.0)),
        _scene(size, fid, "camera_above", [env_draw(mirror_patch(), env, model=g.rotate_x(-0.5))], [sky],
               eye=_orbit(0.0, 0.5)),
    ]


def _view_angles(draw):
    return draw(floats(-1.0, 1.0)), draw(floats(-0.6, 0.6))


def sphere_strategy(size):
    @st.composite
    def scenes(draw):
        yaw, pitch = _view_angles(draw)
        model = g.rotate_x(-pitch) @ g.rotate_y(yaw)
        m = mirror_patch(draw(st.integers(1, 4)), draw(floats(0.0, 0.7)))
        return _scene(size, "envmap.sphere", None, [env_draw(m, Envmap(texture="sky"), model=model)],
                      [sphere_map(draw(st.sampled_from((8, 16, 32))))], eye=_orbit(yaw, pitch))[1]
    return scenes()


# ---------------------------------------------------------------- envmap.cube

def cube_directed(size):
    fid, room = "envmap.cube", cube_map()
    env = Envmap(texture="room", mapping="cube")
    ball = b.sphere_mesh(8, 12)
    return [
        _scene(size, fid, "mirror_ball", [env_draw(ball, env)], [room]),
        _scene(size, fid, "mirror_ball_from_above", [env_draw(ball, env)], [room], eye=_orbit(0.3, 0.9)),
        _scene(size, fid, "mirror_ball_turned_camera", [env_draw(ball, env)], [room], eye=_orbit(2.2, -0.3)),
        _scene(size, fid, "flat_mirror_faces_one_face", [env_draw(mirror_patch(curvature=0.0), env)], [room]),
    ]


def cube_strategy(size):
    """Mirror patches turned away from the viewer by up to ~50° (so their reflections reach the
    side faces; a patch shrinks to two triangles) or mirror balls (every face at once)."""
    @st.composite
    def scenes(draw):
        yaw, pitch = draw(floats(-math.pi, math.pi)), draw(floats(-1.2, 1.2))
        shape = draw(st.sampled_from(("patch", "ball")))
        if shape == "ball":
            m, model = b.sphere_mesh(draw(st.integers(2, 8)), draw(st.integers(3, 12))), None
        else:
            tilt = g.rotate_y(draw(floats(-0.9, 0.9))) @ g.rotate_x(draw(floats(-0.9, 0.9)))
            m, model = mirror_patch(draw(st.integers(1, 4)), draw(floats(0.0, 1.5))), \
                tilt @ g.rotate_x(-pitch) @ g.rotate_y(yaw)
        side = draw(st.sampled_from((4, 8, 16)))
        return _scene(size, "envmap.cube", None, [env_draw(m, Envmap(texture="room", mapping="cube"), model)],
                      [cube_map(side)], eye=_orbit(yaw, pitch))[1]
    return scenes()


# ---------------------------------------------------------------- envmap.bump

def bump_directed(size):
    fid, sky, dents = "envmap.bump", sphere_map(), bump_texture()
    env = lambda m: Envmap(texture="sky", mapping="sphere", bump_texture="dents", bump_matrix=m)
    return [
        _scene(size, fid, "embm_flat_mirror", [env_draw(mirror_patch(curvature=0.0), env(((0.08, 0), (0, 0.08))))],
               [sky, dents]),
        _scene(size, fid, "embm_rotating_matrix", [env_draw(mirror_patch(), env(((0.0, -0.1), (0.1, 0.0))))],
               [sky, dents]),
        _scene(size, fid, "zero_matrix_is_the_plain_sphere_map", [env_draw(mirror_patch(), env(((0, 0), (0, 0))))],
               [sky, dents]),
    ]


def bump_strategy(size):
    @st.composite
    def scenes(draw):
        yaw, pitch = _view_angles(draw)
        model = g.rotate_x(-pitch) @ g.rotate_y(yaw)
        matrix = tuple(tuple(draw(floats(-0.12, 0.12)) for _ in range(2)) for _ in range(2))
        env = Envmap(texture="sky", mapping="sphere", bump_texture="dents", bump_matrix=matrix)
        m = mirror_patch(draw(st.integers(1, 4)), draw(floats(0.0, 0.6)))
        dents = bump_texture(draw(st.sampled_from((8, 16))), frequency=(draw(floats(0.5, 3.0)), draw(floats(0.5, 3.0))))
        return _scene(size, "envmap.bump", None, [env_draw(m, env, model=model)], [sphere_map(), dents],
                      eye=_orbit(yaw, pitch))[1]
    return scenes()
