"""Bump mapping for the numba backend (docs/spec.md, "Bump mapping"), float32 as hardware:
the height's partial derivatives by central differences FD_STEP apart in u and v, the surface
tangents S_u, S_v from their closed forms, and Blinn's perturbed normal taken to view space by
the normal matrix. Written from the spec, not shared with any other renderer.

A draw's parameter row (`params`, float32): height kind, surface kind, amplitude, fu, fv,
size a, size b, the 3×3 normal matrix row-major, and for a height texture its sampler in the
scene's texture bank (sampler.py; level-0 bilinear, clamped), width and height: its differences
are one texel apart, as a GPU's are.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import sampler
from .bugs import DV_SIGN

N_PARAMS = 19
FD_STEP = np.float32(2.0 ** -8)
TWO_PI = np.float32(2.0 * math.pi)
PI = np.float32(math.pi)


@njit(cache=True, inline="always")
def height(kind, amp, fu, fv, u, v, params, bank, scr):
    if kind == 0:
        return amp * math.sin(TWO_PI * fu * u) * math.sin(TWO_PI * fv * v)
    if kind == 1:
        return amp * math.sin(TWO_PI * (fu * u + fv * v))
    sampler.sample(bank, int(params[16]), u, v, 0.0, scr.zero, scr.texel, scr.work)
    return amp * np.float32(scr.texel[0])


@njit(cache=True, inline="always")
def tangents(kind, a, b, u, v):
    """(S_u, S_v) of the plane, sphere or torus, differentiated by hand."""
    zero = np.float32(0.0)
    if kind == 0:
        return np.float32(2.0) * a, zero, zero, zero, np.float32(2.0) * b, zero
    al = TWO_PI * u
    ca = np.float32(math.cos(al))
    sa = np.float32(math.sin(al))
    if kind == 1:
        ph = PI * v
        cp = np.float32(math.cos(ph))
        sp = np.float32(math.sin(ph))
        return (-TWO_PI * a * sa * sp, TWO_PI * a * ca * sp, zero,
                PI * a * ca * cp, PI * a * sa * cp, PI * a * sp)
    be = TWO_PI * v
    cb = np.float32(math.cos(be))
    sb = np.float32(math.sin(be))
    rho = a + b * cb
    return (-TWO_PI * rho * sa, TWO_PI * rho * ca, zero,
            -TWO_PI * b * sb * ca, -TWO_PI * b * sb * sa, TWO_PI * b * cb)


@njit(cache=True, inline="always")
def perturbed_normal(params, u, v, plant, bank, scr):
    """The bumped view-space normal (unnormalised) at (u, v); the planted bump-dv-sign flips
    the sign of ∂b/∂v. scr: the pipeline's scratch (texture heights)."""
    kind = int(params[0])
    amp = params[2]
    fu = params[3]
    fv = params[4]
    hu = FD_STEP
    hv = FD_STEP
    if kind == 2:
        hu = np.float32(1.0) / params[17]
        hv = np.float32(1.0) / params[18]
    bu = np.float32(height(kind, amp, fu, fv, u + hu, v, params, bank, scr)
                    - height(kind, amp, fu, fv, u - hu, v, params, bank, scr)) / (np.float32(2.0) * hu)
    bv = np.float32(height(kind, amp, fu, fv, u, v + hv, params, bank, scr)
                    - height(kind, amp, fu, fv, u, v - hv, params, bank, scr)) / (np.float32(2.0) * hv)
    if plant & DV_SIGN:
        bv = -bv
    ux, uy, uz, vx, vy, vz = tangents(int(params[1]), params[5], params[6], u, v)
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    ln = np.float32(math.sqrt(nx * nx + ny * ny + nz * nz))
    inv = np.float32(1.0) / ln if ln > np.float32(0.0) else np.float32(0.0)
    # N × S_v and N × S_u
    ax = ny * vz - nz * vy
    ay = nz * vx - nx * vz
    az = nx * vy - ny * vx
    cx = ny * uz - nz * uy
    cy = nz * ux - nx * uz
    cz = nx * uy - ny * ux
    px = nx + (bu * ax - bv * cx) * inv
    py = ny + (bu * ay - bv * cy) * inv
    pz = nz + (bu * az - bv * cz) * inv
    m = params[7:16]
    return (px * m[0] + py * m[3] + pz * m[6],
            px * m[1] + py * m[4] + pz * m[7],
            px * m[2] + py * m[5] + pz * m[8])
