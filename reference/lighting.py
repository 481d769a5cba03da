"""The lecture's Phong model (spec §Lighting and shading), written once for numpy and jax.numpy.

Vectors keep their components on the leading axis, (3, ...), and every product is spelled out
per component: the vertex stage (Gouraud, flat) calls this with numpy arrays, the per-sample
Phong shading inside the jitted kernel with jax arrays, and XLA fuses the spelled-out form
well. Square roots and powers are guarded so that zero vectors and 0^h give the spec's values
(0^0 = 1) and finite forward-mode derivatives.
"""
from __future__ import annotations

import numpy as np

LIGHT_DIRECTIONAL = 1


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def normalize(xp, v):
    """v/|v|, and 0 for a zero vector (double `where` keeps derivatives finite)."""
    n2 = dot(v, v)
    ok = n2 > 0
    inv = xp.where(ok, 1.0 / xp.sqrt(xp.where(ok, n2, 1.0)), 0.0)
    return v * inv[None]


def spec_power(xp, x, h):
    """x^h for x ≥ 0 with 0^0 = 1 and 0^h = 0 otherwise; no infinite derivative at x = 0."""
    pos = x > 0
    xs = xp.where(pos, x, 1.0)
    return xp.where(pos, xs ** h, xp.where(h == 0, 1.0, 0.0))


def one_light(xp, P, N, V, crgb, kind, vec, color, kd, ks, h):
    """Diffuse + specular RGB (3, ...) of one light at points P with unit normals N, unit view
    vectors V and colours crgb, all (3, ...). `vec` (3,): L for directional, position for point."""
    vec = xp.reshape(vec, (3,) + (1,) * (P.ndim - 1))
    color = xp.reshape(color, (3,) + (1,) * (P.ndim - 1))
    L = xp.where(kind == LIGHT_DIRECTIONAL, vec, normalize(xp, vec - P))
    nl = dot(N, L)
    R = 2.0 * nl[None] * N - L
    rv = xp.maximum(dot(R, V), 0.0)
    s = xp.where(nl > 0, spec_power(xp, rv, h), 0.0)
    on = xp.where(kind > 0, 1.0, 0.0)
    return on * (crgb * color * (kd * xp.maximum(nl, 0.0))[None] + color * (ks * s)[None])


def phong(xp, P, N, C, ka, kd, ks, h, kinds, vecs, colors, count):
    """Clamped RGBA (4, ...) at points P (3, ...), normals N (3, ...), colours C (4, ...)."""
    N = normalize(xp, N)
    V = -normalize(xp, P)
    rgb = C[:3] * ka
    for i in range(int(count)):
        rgb = rgb + one_light(xp, P, N, V, C[:3], kinds[i], vecs[i], colors[i], kd, ks, h)
    return xp.concatenate([xp.clip(rgb, 0.0, 1.0), C[3:4]], axis=0)


def phong_numpy(P, N, C, material, kinds, vecs, colors, count):
    """Row-per-vertex convenience for the vertex stage: P, N (n,3), C (n,4) → RGBA (n,4)."""
    with np.errstate(all="ignore"):
        return phong(np, P.T, N.T, C.T, material.ka, material.kd, material.ks, material.shininess,
                     kinds, vecs, colors, count).T
