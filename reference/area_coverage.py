"""Exact area coverage per pixel, the ideal that k×k supersampling approximates (aa.supersample).

For each pixel, the exact area of the window covered by the scene's triangles, by clipping
every triangle against the pixel's square (vectorised Sutherland–Hodgman in window
coordinates) and adding the areas. Exact when the drawn triangles do not overlap, which the
function checks (a sum above 1 anywhere means overlap, and then it answers None): the render's
info reports how far the k×k sample coverage of the same triangles is from it, so a report can
show how close the grid gets to the ideal. Only single-pass scenes whose triangles lie inside the
clip volume are measured; others answer None.
"""
from __future__ import annotations

import numpy as np

from conformance.contract.scene import Scene

from . import transform
from .assembly import triangle_indices


def _clip(poly, count, axis, bound, keep_below):
    """Clip polygons (N, M, 2) with `count` vertices by x_axis <= bound (or >=), bound (N,)."""
    n, m = poly.shape[:2]
    out = np.zeros((n, m + 1, 2))
    cnt = np.zeros(n, dtype=int)
    sign = 1.0 if keep_below else -1.0
    for k in range(m):
        live = k < count
        a = poly[:, k]
        b = poly[np.arange(n), np.where(k + 1 < count, k + 1, 0)]
        da = sign * (bound - a[:, axis])
        db = sign * (bound - b[:, axis])
        a_in, b_in = da >= 0, db >= 0
        cross = live & (a_in != b_in)
        with np.errstate(all="ignore"):
            t = np.where(cross, da / np.where(cross, da - db, 1.0), 0.0)
        hit = a + t[:, None] * (b - a)
        for take, point in ((live & a_in, a), (cross, hit)):
            idx = np.flatnonzero(take)
            out[idx, cnt[idx]] = point[idx]
            cnt[idx] += 1
    return out, cnt


def _area(poly, count):
    m = poly.shape[1]
    nxt = np.where(np.arange(m)[None] + 1 < count[:, None], np.arange(m)[None] + 1, 0)
    x, y = poly[..., 0], poly[..., 1]
    xn = np.take_along_axis(x, nxt, axis=1)
    yn = np.take_along_axis(y, nxt, axis=1)
    terms = np.where(np.arange(m)[None] < count[:, None], x * yn - xn * y, 0.0)
    return 0.5 * np.abs(terms.sum(axis=1))


def _window_triangles(scene: Scene):
    """The drawn triangles as (3, 2) window-space points, or None where not measured."""
    if len(scene.passes) != 1:
        return None
    target = scene.target
    W, H = target.width, target.height
    pas = scene.passes[0]
    view, proj = (np.asarray(m, dtype=np.float64) for m in (pas.view, pas.projection))
    out = []
    for draw in pas.draws:
        tri = triangle_indices(draw.mesh)
        if tri.shape[0] == 0:
            continue
        clip = transform.homogeneous(draw.mesh.positions) @ transform.world_matrix(scene, draw) @ view @ proj
        c = clip[tri]                                               # (T, 3, 4)
        x, y, z, w = (c[..., i] for i in range(4))
        if not (np.all(w > 0) and np.all(np.abs(x) <= w) and np.all(np.abs(y) <= w)
                and np.all(z >= 0) and np.all(z <= w)):
            return None
        X = (x / w + 1.0) * 0.5 * W
        Y = (1.0 - y / w) * 0.5 * H
        signed = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
        front = signed < 0                                          # y down: CCW in NDC
        cull = draw.state.cull
        keep = (signed != 0) & ~((cull == "back") & ~front) & ~((cull == "front") & front)
        out += [np.stack([X[t], Y[t]], axis=-1) for t in np.flatnonzero(keep)]
    return out


def exact_coverage(scene: Scene) -> np.ndarray | None:
    """(H, W) covered area of each pixel in [0, 1], or None where it is not measured (above)."""
    tris = _window_triangles(scene)
    if tris is None:
        return None
    W, H = scene.target.width, scene.target.height
    cover = np.zeros((H, W))
    for pts in tris:
        i0, i1 = int(np.floor(pts[:, 0].min())), int(np.ceil(pts[:, 0].max()))
        j0, j1 = int(np.floor(pts[:, 1].min())), int(np.ceil(pts[:, 1].max()))
        ii, jj = np.meshgrid(np.arange(max(i0, 0), min(i1, W)), np.arange(max(j0, 0), min(j1, H)))
        ii, jj = ii.ravel(), jj.ravel()
        if ii.size == 0:
            continue
        poly = np.broadcast_to(pts, (ii.size, 3, 2)).copy()
        count = np.full(ii.size, 3)
        for axis, bound, below in ((0, ii + 1.0, True), (0, ii * 1.0, False),
                                   (1, jj + 1.0, True), (1, jj * 1.0, False)):
            poly, count = _clip(poly, count, axis, bound, below)
        cover[jj, ii] += _area(poly, count)
    if cover.max(initial=0.0) > 1.0 + 1e-9:
        return None                                                 # overlapping triangles
    return np.clip(cover, 0.0, 1.0)


def sample_coverage(scene: Scene) -> np.ndarray | None:
    """(H, W) share of each pixel's k×k ordered-grid samples inside some drawn triangle."""
    tris = _window_triangles(scene)
    if tris is None:
        return None
    k, W, H = scene.target.supersample, scene.target.width, scene.target.height
    xs = (np.arange(W * k) + 0.5) / k
    ys = (np.arange(H * k) + 0.5) / k
    X, Y = np.meshgrid(xs, ys)
    hit = np.zeros(X.shape, bool)
    for pts in tris:
        e = []
        for a in range(3):
            p, q = pts[(a + 1) % 3], pts[(a + 2) % 3]
            e.append((q[0] - p[0]) * (Y - p[1]) - (q[1] - p[1]) * (X - p[0]))
        hit |= (e[0] >= 0) & (e[1] >= 0) & (e[2] >= 0) | (e[0] <= 0) & (e[1] <= 0) & (e[2] <= 0)
    return hit.reshape(H, k, W, k).mean(axis=(1, 3))


def grid_error(scene: Scene) -> dict | None:
    """How far k×k sample coverage is from the exact area: mean and max |difference| per pixel."""
    exact = exact_coverage(scene)
    if exact is None:
        return None
    diff = np.abs(sample_coverage(scene) - exact)
    return {"k": int(scene.target.supersample), "mean_abs": float(diff.mean()), "max_abs": float(diff.max())}
