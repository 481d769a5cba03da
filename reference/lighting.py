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


def light_terms(xp, P, N, V, crgb, kind, vec, color, kd, ks, h):
    """One light at points P with unit normals N and unit view vectors V, colours crgb, all
    (3, ...); `vec` (3,) is L for a directional light, the position for a point light.

    Returns (diffuse RGB, specular RGB as if N·L > 0, N·L): the caller applies the rule
    "no highlight from a light behind the surface", the one discontinuity of the model.
    """
    vec = xp.reshape(vec, (3,) + (1,) * (P.ndim - 1))
    color = xp.reshape(color, (3,) + (1,) * (P.ndim - 1))
    L = xp.where(kind == LIGHT_DIRECTIONAL, vec, normalize(xp, vec - P))
    nl = dot(N, L)
    R = 2.0 * nl[None] * N - L
    rv = xp.maximum(dot(R, V), 0.0)
    on = xp.where(kind > 0, 1.0, 0.0)
    diffuse = on * crgb * color * (kd * xp.maximum(nl, 0.0))[None]
    specular = on * color * (ks * spec_power(xp, rv, h))[None]
    return diffuse, specular, nl


def shade(xp, P, N, C, ka, kd, ks, h, lights, eps=0.0):
    """Clamped RGBA (4, ...) at points P (3, ...), normals N (3, ...), colours C (4, ...),
    for lights = [(kind, vec, color), ...].

    Returns three variants: the highlight rule decided at N·L > 0 (the spec), at N·L > −eps
    (more highlight) and at N·L > eps (less): a backend whose N·L is off by up to eps near the
    terminator may show any of them.
    """
    N = normalize(xp, N)
    V = -normalize(xp, P)
    base = C[:3] * ka
    rgb = [base, base, base]
    for kind, vec, color in lights:
        d, sp, nl = light_terms(xp, P, N, V, C[:3], kind, vec, color, kd, ks, h)
        for i, thr in enumerate((0.0, -eps, eps)):
            rgb[i] = rgb[i] + d + xp.where((nl > thr)[None], sp, 0.0)
    return [xp.concatenate([xp.clip(c, 0.0, 1.0), C[3:4]], axis=0) for c in rgb]


def vertex_colours(P, N, C, material, kinds, vecs, colors, count, eps):
    """The vertex stage's three lit colour variants (n, 4) for Gouraud and flat shading."""
    lights = [(kinds[i], vecs[i], colors[i]) for i in range(int(count))]
    with np.errstate(all="ignore"):
        out = shade(np, P.T, N.T, C.T, material.ka, material.kd, material.ks, material.shininess,
                    lights, eps)
    return [c.T for c in out]
