"""Matrix constructors for *building* scenes (strategies, directed cases, tests).

Renderers never call these: a Scene holds the final numbers, and every renderer multiplies them
itself (no two renderers share rendering math). Everything here follows the lecture's row-vector
convention (§Transforms in docs/lecture.md): a point is a row, ``p' = p · M``, translation sits
in the fourth row, and in ``M1 · M2`` M1 is applied first. All matrices are plain numpy float64 (4, 4) arrays; angles are
in radians.
"""
from __future__ import annotations

import math

import numpy as np


def identity() -> np.ndarray:
    return np.eye(4)


def translate(t) -> np.ndarray:
    """T(t): identity with the fourth row [t1 t2 t3 1]."""
    m = np.eye(4)
    m[3, :3] = np.asarray(t, dtype=np.float64)[:3]
    return m


def scale(s) -> np.ndarray:
    """diag(sx, sy, sz, 1); a single number scales uniformly."""
    s = np.broadcast_to(np.asarray(s, dtype=np.float64), (3,))
    return np.diag([s[0], s[1], s[2], 1.0])


def scale_w(s: float) -> np.ndarray:
    """The lecture's second form of a uniform scale: diag(1, 1, 1, 1/s).

    It leaves w = 1/s, so a renderer must carry the homogeneous coordinate through (the image
    equals that of ``scale(s)``; w-buffer depth and lighting positions would not, so use it in
    unlit, z-buffered scenes).
    """
    if s == 0:
        raise ValueError("scale_w needs s != 0")
    return np.diag([1.0, 1.0, 1.0, 1.0 / s])


def rotate_z(a: float) -> np.ndarray:
    """Rotation about z, the lecture's rows [cos, sin, 0, 0], [-sin, cos, 0, 0], ..."""
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    m[0, 0], m[0, 1], m[1, 0], m[1, 1] = c, s, -s, c
    return m


def rotate_x(a: float) -> np.ndarray:
    """Rotation about x, analogous to rotate_z (y → z): rows [0, c, s, 0], [0, -s, c, 0]."""
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    m[1, 1], m[1, 2], m[2, 1], m[2, 2] = c, s, -s, c
    return m


def rotate_y(a: float) -> np.ndarray:
    """Rotation about y, analogous to rotate_z (z → x): rows [c, 0, -s, 0], [s, 0, c, 0]."""
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, -s, s, c
    return m


def rotate_axis(axis, a: float) -> np.ndarray:
    """Rotation by `a` about a unit axis through the origin (row-vector form).

    For the coordinate axes it equals rotate_x/y/z; `axis` may also be 'x', 'y' or 'z'.
    """
    if isinstance(axis, str):
        return {"x": rotate_x, "y": rotate_y, "z": rotate_z}[axis](a)
    k = np.asarray(axis, dtype=np.float64)
    norm = np.linalg.norm(k)
    if not norm > 0:
        raise ValueError("rotation axis must be non-zero")
    k = k / norm
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    col = np.eye(3) + math.sin(a) * kx + (1 - math.cos(a)) * (kx @ kx)   # column-vector Rodrigues
    m = np.eye(4)
    m[:3, :3] = col.T                                                      # row vectors: transpose
    return m


def rotate_about(center, axis, a: float) -> np.ndarray:
    """Rotation about an axis through `center`: T(−C) · R · T(C), as in §Transforms."""
    c = np.asarray(center, dtype=np.float64)
    return translate(-c) @ rotate_axis(axis, a) @ translate(c)


def shear(a=0.0, b=0.0, c=0.0, d=0.0, e=0.0, f=0.0) -> np.ndarray:
    """The lecture's shear: rows [1 a b 0], [c 1 d 0], [e f 1 0], [0 0 0 1]."""
    return np.array([[1, a, b, 0], [c, 1, d, 0], [e, f, 1, 0], [0, 0, 0, 1]], dtype=np.float64)


def _unit(v, name):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    if not n > 1e-12:
        raise ValueError(f"{name} must be non-zero")
    return v / n


def view_from_frame(eye, v, r, u) -> np.ndarray:
    """Rigid world→viewer transform from the lecture's camera frame (§Transforms, §Projection).

    The camera at `eye` has view direction v, right r and up u (world space, orthonormal, with
    r × u = v so that the map is a rotation, not a mirror). Viewer coordinates are
    x = r, y = u, z = v (left-handed on screen: x right, y up, z into the screen):
    ``[x y z] = (p − eye) · [r u v]`` with r, u, v as columns.
    """
    v, r, u = _unit(v, "v"), _unit(r, "r"), _unit(u, "u")
    basis = np.stack([r, u, v], axis=1)                     # columns r, u, v
    if not np.allclose(basis.T @ basis, np.eye(3), atol=1e-9):
        raise ValueError("v, r, u must be orthogonal")
    if np.linalg.det(basis) < 0:
        raise ValueError("v, r, u must satisfy r × u = v (a rigid frame, not a mirror image)")
    m = np.eye(4)
    m[:3, :3] = basis
    m[3, :3] = -np.asarray(eye, dtype=np.float64) @ basis
    return m


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """view_from_frame for a camera at `eye` looking at `target`, `up` roughly up."""
    eye = np.asarray(eye, dtype=np.float64)
    v = _unit(np.asarray(target, dtype=np.float64) - eye, "target - eye")
    r = np.cross(np.asarray(up, dtype=np.float64), v)
    if not np.linalg.norm(r) > 1e-9:
        raise ValueError("up is parallel to the view direction")
    r = r / np.linalg.norm(r)
    u = np.cross(v, r)
    return view_from_frame(eye, v, r, u)


def orthographic(l, r, b, t, n, f) -> np.ndarray:
    """Parallel projection of the box [l,r]×[b,t]×[n,f] (viewer looks along +z) onto the
    lecture's target box x, y ∈ [−1, 1], z ∈ [0, 1]; w stays 1."""
    if not (r != l and t != b and f != n):
        raise ValueError("orthographic: empty box")
    m = np.zeros((4, 4))
    m[0, 0] = 2.0 / (r - l)
    m[1, 1] = 2.0 / (t - b)
    m[2, 2] = 1.0 / (f - n)
    m[3, 0] = -(r + l) / (r - l)
    m[3, 1] = -(t + b) / (t - b)
    m[3, 2] = -n / (f - n)
    m[3, 3] = 1.0
    return m


def perspective(fovy: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Perspective projection (fovy in radians, aspect = width/height) with the viewer looking
    along +z: w_clip = z_view, z_ndc = 0 at `near` and 1 at `far`."""
    if not (0 < fovy < math.pi and aspect > 0 and 0 < near < far):
        raise ValueError("perspective: need 0 < fovy < pi, aspect > 0, 0 < near < far")
    fy = 1.0 / math.tan(fovy / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = fy / aspect
    m[1, 1] = fy
    m[2, 2] = far / (far - near)
    m[2, 3] = 1.0
    m[3, 2] = -far * near / (far - near)
    return m


def lecture_projection(z_fr: float) -> np.ndarray:
    """The lecture's projection T·P exactly (§Projection):
    [[1,0,0,0],[0,1,0,0],[0,0,1,1/z_fr],[0,0,−z_fr,0]].

    [x y z 1] ↦ [x, y, z − z_fr, z/z_fr]: depth 0 on the front plane z = z_fr, and
    z_ndc = z_fr (z − z_fr)/z, which reaches 1 at z = z_fr²/(z_fr − 1) when z_fr > 1 and stays
    below z_fr (≤ 1) for ever when z_fr ≤ 1. x and y are not scaled: the visible half-angle is
    atan(1/z_fr).
    """
    if not z_fr > 0:
        raise ValueError("z_fr must be > 0")
    t = np.eye(4)
    t[3, 2] = -z_fr
    p = np.eye(4)
    p[2, 3] = 1.0 / z_fr
    return t @ p


def lecture_depth(z_fr: float, z: float) -> float:
    """z_ndc of a view-space depth z under lecture_projection(z_fr)."""
    return z_fr * (z - z_fr) / z


def lecture_projection_box(z_fr: float, z_bk: float, sx: float = 1.0, sy: float = 1.0) -> np.ndarray:
    """T·P followed by a scale into the target box: depth 1 on the back plane z_bk, x and y
    multiplied by sx, sy (1 keeps the lecture's field of view, half-angle atan(1/z_fr))."""
    if not z_bk > z_fr:
        raise ValueError("need z_bk > z_fr")
    return lecture_projection(z_fr) @ scale((sx, sy, 1.0 / lecture_depth(z_fr, z_bk)))


def transform_points(points, m) -> np.ndarray:
    """Rows of (N,3) or (N,4) points times m, returned homogeneous (N,4)."""
    p = np.asarray(points, dtype=np.float64)
    if p.shape[1] == 3:
        p = np.hstack([p, np.ones((p.shape[0], 1))])
    return p @ np.asarray(m, dtype=np.float64)


def ndc_from_pixel(x, y, width, height):
    """NDC (x right, y up) of window position (x, y) in pixels (row 0 at the top)."""
    return 2.0 * x / width - 1.0, 1.0 - 2.0 * y / height


def planar_shadow(plane, light) -> np.ndarray:
    """The lecture's planar-shadow matrix (§Cast shadows), row-vector form: p · S lies on the
    plane n·x + d = 0 where the ray from the light through p meets it.

    plane = (n_x, n_y, n_z, d); light = (x, y, z, 1) for a point light, (x, y, z, 0) for a
    directional one (x, y, z pointing *towards* the light). S = (P·L) I − P Lᵀ with P and L as
    columns, so p·S = (P·L) p − (P·p) L: w' = P·L − (P·p)·L_w.
    """
    P = np.asarray(plane, dtype=np.float64).reshape(4)
    L = np.asarray(light, dtype=np.float64).reshape(4)
    return float(P @ L) * np.eye(4) - np.outer(P, L)
