"""Bump mapping (docs/spec.md, "Bump mapping"), exact: the partial derivatives of the height
b(u, v) by `jax.grad`, the tangent frame S_u, S_v of the parametric surface by `jax.jacfwd`,
and Blinn's perturbed normal N' = N + (b_u·(N × S_v) − b_v·(N × S_u)) / |N|, N = S_u × S_v
(the lecture's N − (b_u·U + b_v·V)/|N| with U = S_v × N, V = N × S_u).

Backends take the derivatives by central differences (FD_STEP apart, or one texel apart for a
height texture, as hardware differences neighbouring texels); the reference evaluates that
difference exactly at each sample too, and its sensitivity moves the exact derivatives by how
far the difference lies from them (plus a bound on its float rounding), so the colour tolerance
holds exactly the gap between the exact and the hardware derivative.
"""
from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from . import envmap
from . import jaxconfig  # noqa: F401  (x64 before any tracing)

FD_STEP = 2.0 ** -8          # the spec's largest step of a backend's central difference in u, v
TWO_PI = 2.0 * math.pi

# row layout of a draw's bump parameters (triangle_setup) — height kind, surface kind,
# amplitude, fu, fv, size a, size b, the 3x3 normal matrix row-major, the gradient error bound,
# and for a height texture its index in the stack (envmap.stack_textures), width and height
N_PARAMS = 20
ERROR = 16          # where the gradient error bound sits


def height(kind, amplitude, fu, fv, u, v, texture=None):
    """b(u, v) for the contract's HEIGHTS: 0 sines, 1 ridges, 2 texture (texture = (stack,
    index, w, h): A times the red channel of the bilinear interpolant)."""
    branches = [
        lambda: amplitude * jnp.sin(TWO_PI * fu * u) * jnp.sin(TWO_PI * fv * v),
        lambda: amplitude * jnp.sin(TWO_PI * (fu * u + fv * v)),
    ]
    if texture is not None:
        stack, index, w, h = texture
        branches.append(lambda: amplitude * envmap.bilinear(stack, index, jnp.int32(0), w, h, u, v)[0])
    return lax.switch(kind, branches)


def surface(kind, a, b, uv):
    """S(u, v) for the contract's SURFACES: 0 plane, 1 sphere (radius a), 2 torus (R = a, r = b),
    oriented so that S_u × S_v points outwards (the plane: +z)."""
    u, v = uv[0], uv[1]
    al, be = TWO_PI * u, TWO_PI * v
    return lax.switch(kind, [
        lambda: jnp.stack([a * (2.0 * u - 1.0), b * (2.0 * v - 1.0), 0.0 * u]),
        lambda: a * jnp.stack([jnp.cos(al) * jnp.sin(math.pi * v), jnp.sin(al) * jnp.sin(math.pi * v),
                               -jnp.cos(math.pi * v)]),
        lambda: jnp.stack([(a + b * jnp.cos(be)) * jnp.cos(al), (a + b * jnp.cos(be)) * jnp.sin(al),
                           b * jnp.sin(be)]),
    ])


def gradient(params, u, v, stack=None):
    """(∂b/∂u, ∂b/∂v) by jax.grad (of the bilinear interpolant, for a height texture)."""
    kind = params[0].astype(jnp.int32)
    tex = None if stack is None else (stack, params[17].astype(jnp.int32), params[18], params[19])
    f = lambda uu, vv: height(kind, params[2], params[3], params[4], uu, vv, tex)
    return jax.grad(f, argnums=(0, 1))(u, v)


def perturbed_normal(params, u, v, du, dv, stack=None):
    """The bumped normal at one (u, v), in view space (not normalised). du, dv (zero; the
    sensitivity's tangent directions move them) move the exact derivatives by how far a
    backend's central difference may lie from them here: the difference itself, evaluated
    exactly at this (u, v) with the spec's step, plus the bound on its float rounding."""
    bu, bv = gradient(params, u, v, stack)
    fu, fv = central_difference(params, u, v, stack)
    rounding = params[ERROR]
    bu = bu + du * (jnp.abs(fu - bu) + rounding)
    bv = bv + dv * (jnp.abs(fv - bv) + rounding)
    J = jax.jacfwd(lambda q: surface(params[1].astype(jnp.int32), params[5], params[6], q))(jnp.stack([u, v]))
    su, sv = J[:, 0], J[:, 1]
    n = jnp.cross(su, sv)
    length2 = jnp.dot(n, n)
    inv = jnp.where(length2 > 0, 1.0 / jnp.sqrt(jnp.where(length2 > 0, length2, 1.0)), 0.0)
    bumped = n + (bu * jnp.cross(n, sv) - bv * jnp.cross(n, su)) * inv
    return bumped @ jnp.reshape(params[7:16], (3, 3))


def central_difference(params, u, v, stack=None):
    """The backends' derivative, exactly: (b(u + h) - b(u - h)) / 2h with h = FD_STEP, or one
    texel for a height texture."""
    kind = params[0].astype(jnp.int32)
    tex = None if stack is None else (stack, params[17].astype(jnp.int32), params[18], params[19])
    b = lambda uu, vv: height(kind, params[2], params[3], params[4], uu, vv, tex)
    hu = jnp.where(kind == 2, 1.0 / params[18], FD_STEP)
    hv = jnp.where(kind == 2, 1.0 / params[19], FD_STEP)
    return (b(u + hu, v) - b(u - hu, v)) / (2.0 * hu), (b(u, v + hv) - b(u, v - hv)) / (2.0 * hv)


def normals(params, uv, offsets, stack=None):
    """perturbed_normal at every sample: uv and offsets (2, wh, ww) → (3, wh, ww)."""
    f = jax.vmap(jax.vmap(lambda u, v, du, dv: perturbed_normal(params, u, v, du, dv, stack)))
    return jnp.moveaxis(f(uv[0], uv[1], offsets[0], offsets[1]), -1, 0)


def rounding_error(amplitude, frequency, uv_max, eps) -> float:
    """A bound on the float rounding of a backend's central difference of a closed-form
    height: arguments up to 2πf·|uv| and values rounded by eps, divided by 2h."""
    f = max(float(frequency[0]), float(frequency[1]))
    h = FD_STEP
    return 16.0 * eps * amplitude * (1.0 + TWO_PI * f * (uv_max + h)) / (2.0 * h)


def truncation_error(amplitude, frequency) -> float:
    """h²/6 times the largest third derivative, at most h²/6·A·(2πf)³ for both closed-form
    heights: how far the central difference may lie from the derivative anywhere (the
    reference uses the exact difference at each sample; this bound is for the tests)."""
    f = max(float(frequency[0]), float(frequency[1]))
    return FD_STEP * FD_STEP / 6.0 * amplitude * (TWO_PI * f) ** 3


def texture_rounding_error(red, amplitude, weight_bits=8) -> float:
    """A bound on the rounding of a backend's central difference one texel apart of a height
    texture: each bilinear value off by the largest neighbouring-texel difference times the
    filter weights' resolution, and a coordinate off by as much of a texel, both divided by
    the two texels of the step."""
    r = np.asarray(red, dtype=np.float64)
    h, w = r.shape
    step = max([float(np.abs(np.diff(r, axis=a)).max()) for a in (0, 1) if r.shape[a] > 1] or [0.0])
    return amplitude * 2.0 * step * 2.0 ** -weight_bits * max(w, h)
