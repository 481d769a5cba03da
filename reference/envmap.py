"""Environment mapping (docs/spec.md, "Environment mapping") in the per-sample kernel: the
eye-space reflection R = E − 2(N·E)N, sphere-map coordinates or the cube face and (s, t) of
OpenGL's table (§8.13, "Cube Map Texture Selection"), environment-map bump offsets, and the
bilinear clamp-to-edge lookup of level 0 (both texture_sampling's, the one sampler) — all in
float64 and differentiable almost everywhere, so the sensitivity's derivatives carry the
lookup's slope into the tolerance.

Textures reach the kernel stacked as one (T, 6, S, S, 4) array (a 2d texture is face 0).
"""
from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from . import texture_sampling as ts

# row layout of a draw's environment parameters (triangle_setup)
N_PARAMS = 11       # mapping (1 sphere, 2 cube), texture, w, h, bump texture (-1 none), bw, bh, M (2x2)


def textures_used(scene) -> list:
    """The scene's textures that environment maps and height-texture bump maps read, by name
    (their order in the stack; the lecture's program reads its texture as a stage, texture.py)."""
    names = sorted({n for p in scene.passes for d in p.draws if d.envmap is not None
                    for n in (d.envmap.texture, d.envmap.bump_texture) if n is not None}
                   | {d.bump.texture for p in scene.passes for d in p.draws
                      if d.bump is not None and d.bump.texture is not None})
    return [scene.texture(n) for n in names]


def stack_textures(textures) -> np.ndarray:
    """(T, 6, S, S, 4) float64 of the given contract textures (level 0 in [0, 1]), S a power of two
    of at least 16 and T a power of two (padding: scenes of similar textures share a program)."""
    side = 16
    while side < max([max(t.size) for t in textures] or [1]):
        side *= 2
    count = 1
    while count < len(textures):
        count *= 2
    out = np.zeros((count, 6, side, side, 4))
    for i, t in enumerate(textures):
        base = t.base()
        if t.kind == "cube":
            out[i, :, :base.shape[1], :base.shape[2]] = base
        else:
            out[i, 0, :base.shape[0], :base.shape[1]] = base
    return out


def bilinear(tex, index, face, w, h, s, t):
    """Bilinear lookup at (s, t) in [0, 1]² (clamp to edge) of texture `index`, face `face`
    (arrays of the samples' shape); (4, …) — the sampler's (texture_sampling.level0_bilinear)."""
    return ts.level0_bilinear(tex, index, face, w, h, s, t)


def reflect_gl(N, P):
    """R = E − 2(N·E)N with E = P/|P| (eye to point), N unit, in view space; returned in GL's
    eye space (z flipped: the spec's viewer looks along +z, GL's along −z)."""
    e = P * (1.0 / jnp.sqrt(jnp.maximum(jnp.sum(P * P, axis=0), 1e-300)))[None]
    r = e - 2.0 * jnp.sum(N * e, axis=0)[None] * N
    return jnp.stack([r[0], r[1], -r[2]])


def sphere_coords(r):
    """OpenGL's sphere map: m = 2·sqrt(rx² + ry² + (rz + 1)²), (s, t) = (rx/m + ½, ry/m + ½)."""
    m2 = r[0] * r[0] + r[1] * r[1] + (r[2] + 1.0) ** 2
    m = 2.0 * jnp.sqrt(jnp.where(m2 > 0, m2, 1.0))
    return r[0] / m + 0.5, r[1] / m + 0.5


def cube_coords(r):
    """(face, s, t) of OpenGL's cube map selection table (texture_sampling.cube_coords)."""
    return ts.cube_coords(jnp, r)


def colour(tex, params, N, P, uv):
    """env(R) (4, …) at samples with unit view-space normals N, positions P, (u, v) uv."""
    r = reflect_gl(N, P)
    index = params[1].astype(jnp.int32)
    w, h = params[2], params[3]

    def sphere():
        s, t = sphere_coords(r)
        b = params[4].astype(jnp.int32)
        bump = bilinear(tex, jnp.maximum(b, 0), jnp.zeros_like(s, dtype=jnp.int32), params[5], params[6],
                        uv[0], uv[1])
        du, dv = 2.0 * bump[0] - 1.0, 2.0 * bump[1] - 1.0
        on = jnp.where(b >= 0, 1.0, 0.0)
        s = s + on * (params[7] * du + params[8] * dv)
        t = t + on * (params[9] * du + params[10] * dv)
        return bilinear(tex, index, jnp.zeros_like(s, dtype=jnp.int32), w, h, s, t)

    def cube():
        face, s, t = cube_coords(r)
        return bilinear(tex, index, face, w, h, s, t)

    return jnp.where(params[0] == 1, sphere(), cube())
