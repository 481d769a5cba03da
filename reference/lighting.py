"""The lecture's Phong model (spec §Lighting and shading), written once for numpy and jax.numpy.

The vertex stage (Gouraud, flat) calls it with numpy; the per-sample Phong shading calls
`one_light` inside the jitted kernel. Every square root and power is guarded so that zero
vectors and 0^h give the spec's values (0^0 = 1) and finite forward-mode derivatives.
"""
from __future__ import annotations

import numpy as np

LIGHT_DIRECTIONAL = 1


def dot(xp, a, b):
    return xp.sum(a * b, axis=-1, keepdims=True)


def normalize(xp, v):
    """v/|v|, and 0 for a zero vector (double `where` keeps derivatives finite)."""
    n2 = dot(xp, v, v)
    ok = n2 > 0
    inv = xp.where(ok, 1.0 / xp.sqrt(xp.where(ok, n2, 1.0)), 0.0)
    return v * inv


def spec_power(xp, x, h):
    """x^h for x ≥ 0 with 0^0 = 1 and 0^h = 0 otherwise; no infinite derivative at x = 0."""
    pos = x > 0
    xs = xp.where(pos, x, 1.0)
    return xp.where(pos, xs ** h, xp.where(h == 0, 1.0, 0.0))


def one_light(xp, P, N, V, crgb, kind, vec, color, kd, ks, h):
    """Diffuse + specular of one light at points P with unit normals N and view vectors V."""
    L = xp.where(kind == LIGHT_DIRECTIONAL, vec, normalize(xp, vec - P))
    nl = dot(xp, N, L)
    R = 2.0 * nl * N - L
    rv = xp.maximum(dot(xp, R, V), 0.0)
    s = xp.where(nl > 0, spec_power(xp, rv, h), 0.0)
    on = xp.where(kind > 0, 1.0, 0.0)
    return on * (crgb * color * kd * xp.maximum(nl, 0.0) + color * ks * s)


def phong(xp, P, N, C, ka, kd, ks, h, kinds, vecs, colors, count):
    """Clamped RGBA at points P (…,3), unit normals N, colours C (…,4), for `count` lights."""
    N = normalize(xp, N)
    V = -normalize(xp, P)
    rgb = C[..., :3] * ka
    for i in range(int(count)):
        rgb = rgb + one_light(xp, P, N, V, C[..., :3], kinds[i], vecs[i], colors[i], kd, ks, h)
    return xp.concatenate([xp.clip(rgb, 0.0, 1.0), C[..., 3:4]], axis=-1)


def phong_numpy(P, N, C, material, kinds, vecs, colors, count):
    with np.errstate(all="ignore"):
        return phong(np, P, N, C, material.ka, material.kd, material.ks, material.shininess,
                     kinds, vecs, colors, count)
