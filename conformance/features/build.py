"""The catalogue's scene builders, shared by every family: colours, meshes, draws, scenes, lights.

Scene-building code only: renderers never import it, and it computes nothing a renderer
computes — no clipping, rasterization, shading or visibility; the final numbers go into the
Scene and every renderer multiplies them itself. Whether a generated scene draws enough to be
worth judging is the reference's answer, asked by the harness (Feature.min_drawn_pixels).
"""
from __future__ import annotations

import math

import numpy as np

from conformance.contract import geometry as g
from conformance.contract.scene import Draw, Light, Material, Mesh, Pass, RenderState, Scene, Target

DEG = math.pi / 180.0

# Distinct, bright colours (RGBA) that stand out against the black clear colour and each other.
PALETTE = (
    (0.90, 0.20, 0.20, 1.0), (0.20, 0.80, 0.25, 1.0), (0.25, 0.35, 0.95, 1.0),
    (0.95, 0.85, 0.20, 1.0), (0.85, 0.30, 0.90, 1.0), (0.20, 0.85, 0.90, 1.0),
    (0.95, 0.55, 0.15, 1.0), (0.60, 0.95, 0.40, 1.0), (0.55, 0.45, 0.95, 1.0),
    (0.95, 0.95, 0.95, 1.0), (0.70, 0.25, 0.45, 1.0), (0.35, 0.60, 0.55, 1.0),
)
RED, GREEN, BLUE, YELLOW, MAGENTA, CYAN, ORANGE, LIME, VIOLET, WHITE = PALETTE[:10]


def palette(i: int) -> tuple:
    return PALETTE[i % len(PALETTE)]


def shade_of(color, factor: float) -> tuple:
    """`color` with RGB scaled by factor (clamped), alpha kept."""
    return tuple(min(1.0, max(0.0, c * factor)) for c in color[:3]) + (color[3],)


# ---------------------------------------------------------------- meshes

def mesh(positions, colors=None, indices=None, normals=None, topology="triangles") -> Mesh:
    to_list = lambda a: None if a is None else np.asarray(a, dtype=float).tolist()
    return Mesh(positions=to_list(positions), colors=to_list(colors),
                indices=None if indices is None else [int(i) for i in indices],
                normals=to_list(normals), topology=topology)


def quad_mesh(corners, colors, z=None) -> Mesh:
    """Two triangles over corners given counter-clockwise (bl, br, tr, tl), indexed."""
    pos = np.asarray(corners, dtype=float)
    if pos.shape[1] == 2:
        pos = np.hstack([pos, np.full((4, 1), 0.5 if z is None else z)])
    cols = np.asarray(colors if np.ndim(colors) == 2 else [colors] * 4, dtype=float)
    return mesh(pos, cols, indices=[0, 1, 2, 0, 2, 3])


def rect_mesh(x0, y0, x1, y1, z, color, *, ccw=True) -> Mesh:
    """Axis-aligned rectangle in NDC, one colour, as an unindexed two-triangle list."""
    bl, br, tr, tl = (x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)
    tris = [bl, br, tr, bl, tr, tl] if ccw else [bl, tr, br, bl, tl, tr]
    return mesh(tris, [color] * 6)


CUBE_CORNERS = np.array([[x, y, z] for z in (-0.5, 0.5) for y in (-0.5, 0.5) for x in (-0.5, 0.5)])
# faces as corner quads with their outward normals (listed clockwise as seen from outside;
# cube_mesh reverses them so that outward faces are front faces: CCW on screen)
CUBE_FACES = (
    ((0, 2, 3, 1), (0, 0, -1)), ((4, 5, 7, 6), (0, 0, 1)),
    ((0, 1, 5, 4), (0, -1, 0)), ((2, 6, 7, 3), (0, 1, 0)),
    ((0, 4, 6, 2), (-1, 0, 0)), ((1, 3, 7, 5), (1, 0, 0)),
)
CORNER_COLORS = (
    (0.9, 0.2, 0.2, 1), (0.2, 0.9, 0.2, 1), (0.2, 0.3, 0.95, 1), (0.95, 0.9, 0.2, 1),
    (0.9, 0.3, 0.9, 1), (0.2, 0.9, 0.9, 1), (1.0, 1.0, 1.0, 1), (0.95, 0.55, 0.15, 1),
)


def cube_mesh(corner_colors=CORNER_COLORS, *, face_colors=None, normals=False) -> Mesh:
    """Unit cube centred at the origin, 12 triangles.

    Default: 8 shared corners with distinct corner colours (indexed; gradients show orientation).
    face_colors: 24 vertices, one colour per face (and per-face normals when `normals`).
    """
    if face_colors is None and not normals:
        idx = []
        for quad, _ in CUBE_FACES:
            a, d, c, b = quad      # reversed: outward faces counter-clockwise on screen (front)
            idx += [a, b, c, a, c, d]
        return mesh(CUBE_CORNERS, corner_colors, indices=idx)
    pos, cols, nors, idx = [], [], [], []
    for f, (quad, n) in enumerate(CUBE_FACES):
        base = len(pos)
        for k in reversed(quad):
            pos.append(CUBE_CORNERS[k])
            cols.append(face_colors[f % len(face_colors)] if face_colors else corner_colors[k])
            nors.append(n)
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return mesh(pos, cols, indices=idx, normals=nors if normals else None)


def sphere_mesh(stacks=4, slices=8, radius=1.0, color_fn=None) -> Mesh:
    """A UV sphere ("sphere-ish": 2·slices·(stacks−1) triangles) with outward unit normals.

    Vertex colours default to a gentle gradient over the position so shading errors show.
    """
    pos, nor = [], []
    for i in range(stacks + 1):
        th = math.pi * i / stacks
        for j in range(slices):
            ph = 2 * math.pi * j / slices
            n = (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
            pos.append(tuple(radius * c for c in n))
            nor.append(n)
    idx = []
    row = lambda i, j: i * slices + (j % slices)
    for i in range(stacks):
        for j in range(slices):
            a, b, c, d = row(i, j), row(i, j + 1), row(i + 1, j + 1), row(i + 1, j)
            if i > 0:                       # outward faces counter-clockwise on screen (front)
                idx += [a, c, b]
            if i < stacks - 1:
                idx += [a, d, c]
    if color_fn is None:
        color_fn = lambda n: (0.6 + 0.4 * n[0], 0.6 + 0.3 * n[1], 0.6 + 0.4 * n[2], 1.0)
    cols = [tuple(min(1.0, max(0.0, c)) for c in color_fn(n)) for n in nor]
    return mesh(pos, cols, indices=idx, normals=nor)


def patch_mesh(nx, ny, *, size=1.0, normal_fn=None, color_fn=None) -> Mesh:
    """A flat (nx × ny)-cell grid in the z = 0 plane, centred, normals −z (towards a viewer at
    −z) unless normal_fn(x, y) says otherwise; indexed."""
    pos, nor, cols = [], [], []
    for j in range(ny + 1):
        for i in range(nx + 1):
            x, y = size * (i / nx - 0.5), size * (j / ny - 0.5)
            pos.append((x, y, 0.0))
            nor.append(normal_fn(x, y) if normal_fn else (0.0, 0.0, -1.0))
            cols.append(color_fn(x, y) if color_fn else (1.0, 1.0, 1.0, 1.0))
    idx = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            b, c, d = a + 1, a + nx + 2, a + nx + 1
            idx += [a, b, c, a, c, d]
    return mesh(pos, cols, indices=idx, normals=nor)


def band(n, *, length=1.6, width=0.7, start_top=True, z=0.5, center=(0.0, 0.0), angle=0.0, jitter=None,
          bend=0.0):
    """Zigzag band vertices for a strip: alternately on the two long sides.

    start_top=True gives counter-clockwise (front-facing) triangles under OpenGL's strip order.
    """
    pts = []
    cols = (n - 1) // 2 or 1
    ca, sa = math.cos(angle), math.sin(angle)
    for k in range(n):
        along = -length / 2 + length * (k // 2) / max(1, cols)
        side = width / 2 if (k % 2 == 0) == start_top else -width / 2
        x, y = along, side + bend * along * along
        if jitter is not None:
            x, y = x + jitter[k][0], y + jitter[k][1]
        pts.append((center[0] + ca * x - sa * y, center[1] + sa * x + ca * y, z))
    return pts


def fan_points(k, *, radius=0.8, start=0.0, sweep=2 * math.pi, center=(0.0, 0.0), ccw=True, radii=None, z=0.5):
    """A fan's vertices: the centre, then k rim points over `sweep` from `start` (radius, or radii)."""
    pts = [(center[0], center[1], z)]
    for j in range(k):
        a = start + (sweep * j / (k - 1) if k > 1 else 0.0) * (1 if ccw else -1)
        r = radii[j] if radii else radius
        pts.append((center[0] + r * math.cos(a), center[1] + r * math.sin(a), z))
    return pts


def floor_grid(z0, z1, x0, x1, y, n, m):
    """A checkered floor at height y from depth z0 to z1: (n × m) quads, alternating colours."""
    pos, cols, idx = [], [], []
    for j in range(m):
        for i in range(n):
            xa, xb = x0 + (x1 - x0) * i / n, x0 + (x1 - x0) * (i + 1) / n
            za, zb = z0 + (z1 - z0) * j / m, z0 + (z1 - z0) * (j + 1) / m
            base = len(pos)
            pos += [(xa, y, za), (xb, y, za), (xb, y, zb), (xa, y, zb)]
            c = WHITE if (i + j) % 2 == 0 else shade_of(BLUE, 0.8)
            cols += [c] * 4
            idx += [base, base + 2, base + 1, base, base + 3, base + 2]
    return mesh(pos, cols, idx)


# ---------------------------------------------------------------- draws and scenes

def make_draw(m: Mesh, *, model=None, node=(), material=None, shading="unlit", depth_test=True,
              depth_func="less", depth_write=True, cull="none", **fragment) -> Draw:
    """`fragment`: the fragment family's state (fog=Fog(...), alpha=, blend=, stencil=)."""
    return Draw(mesh=m, model=(np.eye(4) if model is None else np.asarray(model)).tolist(),
                node=tuple(node), material=material or Material(), shading=shading,
                state=RenderState(depth_test=depth_test, depth_func=depth_func,
                                  depth_write=depth_write, cull=cull, **fragment))


def make_scene(size, draws, *, view=None, projection=None, lights=(), nodes=(), depth_format="d24",
               depth_mode="z", w_range=None, clear_color=(0.0, 0.0, 0.0, 1.0), clear_depth=1.0,
               meta=None, width=None, height=None) -> Scene:
    target = Target(width=width or size, height=height or size, depth_format=depth_format,
                    depth_mode=depth_mode, w_range=None if w_range is None else tuple(map(float, w_range)),
                    clear_color=tuple(clear_color), clear_depth=float(clear_depth))
    p = Pass(view=(np.eye(4) if view is None else np.asarray(view)).tolist(),
             projection=(np.eye(4) if projection is None else np.asarray(projection)).tolist(),
             lights=tuple(lights), draws=tuple(draws))
    return Scene(target=target, passes=(p,), nodes=tuple(nodes), meta=dict(meta or {}))


def make_pass(draws, *, view=None, projection=None, lights=(), clear=("color", "depth", "stencil"),
              accum=()) -> Pass:
    """One pass of a multipass scene: `clear` names the buffers reset first (the others are
    kept from the pass before), `accum` the accumulation ops run after its draws."""
    return Pass(view=(np.eye(4) if view is None else np.asarray(view)).tolist(),
                projection=(np.eye(4) if projection is None else np.asarray(projection)).tolist(),
                lights=tuple(lights), draws=tuple(draws), clear=tuple(clear), accum=tuple(accum))


def make_passes_scene(size, passes, *, meta=None, **target) -> Scene:
    """A scene of several passes on a size×size target (Target fields as keywords)."""
    target.setdefault("width", size)
    target.setdefault("height", size)
    return Scene(target=Target(**target), passes=tuple(passes), meta=dict(meta or {}))


def meta(fid, case=None):
    """A scene's meta: the feature it belongs to and, for a directed case, the case's name."""
    return {"feature": fid, **({"case": case} if case else {})}


def directional(direction, color=(1.0, 1.0, 1.0)) -> Light:
    return Light(type="directional", direction=tuple(map(float, direction)), color=tuple(map(float, color)))


def point(position, color=(1.0, 1.0, 1.0)) -> Light:
    return Light(type="point", position=tuple(map(float, position)), color=tuple(map(float, color)))


def px(x, y, size):
    """NDC of pixel position (x, y) on a size×size target (row 0 at the top)."""
    return g.ndc_from_pixel(x, y, size, size)
