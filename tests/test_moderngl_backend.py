"""The moderngl backend on real Mesa drivers, against closed-form results.

GALLIUM_DRIVER must be set before an EGL context exists, so each driver runs in its own
subprocess: this file doubles as the child script (``python test_moderngl_backend.py llvmpipe``),
which renders every scene once and prints its observations as JSON; the tests below judge them.
Expected values are worked out here by hand (numpy), never by the reference renderer.
"""
from __future__ import annotations

import difflib
import json
import re
import math
import os
import subprocess
import sys
import time

import numpy as np

try:
    import pytest
except ImportError:  # the child does not need pytest
    pytest = None

DRIVERS = ("llvmpipe", "softpipe")
SUBPIXEL_BITS = {"llvmpipe": 8, "softpipe": 4}   # measured here (docs/backends.md)
CHILD_TIMEOUT = 120


# ============================================================== scenes (child side)

def _quad(z=0.5, x0=-1.0, x1=1.0, y0=-1.0, y1=1.0, **mesh):
    from conformance.contract.scene import Mesh
    return Mesh(positions=[(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)],
                indices=[0, 1, 2, 0, 2, 3], **mesh)


def _scene(draws, passes=None, nodes=(), **target):
    from conformance.contract.scene import Pass, Scene, Target
    if passes is None:
        passes = (Pass(draws=tuple(draws)),)
    return Scene(target=Target(**target), passes=tuple(passes), nodes=tuple(nodes))


def _rot_z(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return [[c, s, 0, 0], [-s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]


def _translate(x, y, z):
    return [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [x, y, z, 1]]


PHONG_MATERIAL = dict(color=(0.8, 0.6, 0.4, 0.9), ka=0.1, kd=0.6, ks=0.5, shininess=8.0)
PHONG_POINT = (0.3, 0.2, 0.0)       # view space
PHONG_POINT_COLOR = (1.0, 0.9, 0.8)
PHONG_DIR_COLOR = (0.3, 0.3, 0.5)
PHONG_Z = 0.5
PHONG_SIZE = 16


def _rot_x(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return [[1, 0, 0, 0], [0, c, s, 0], [0, -s, c, 0], [0, 0, 0, 1]]


# a rigid camera: rotate, then translate (row vectors: p . R . T)
SHIFTED_VIEW = np.array(_rot_x(25)) @ np.array(_rot_z(40)) @ np.array(_translate(0.1, -0.2, 0.3))


def _phong_scene(shading="phong", shifted=False):
    """A plane facing the viewer (N = -z) at view-space z = 0.5, a point and a directional light.

    shifted: the same view-space picture built in a world seen through the rigid SHIFTED_VIEW:
    vertices, normals and lights are given in world space, so the backend must move the lights
    to view space (and the normals by the inverse transpose) to reproduce it.
    """
    from conformance.contract.scene import Draw, Light, Material, Pass
    corners = np.array([(-1, -1, PHONG_Z, 1), (1, -1, PHONG_Z, 1), (1, 1, PHONG_Z, 1), (-1, 1, PHONG_Z, 1)], float)
    normal = np.array([0.0, 0.0, -1.0])
    light_pos = np.append(PHONG_POINT, 1.0)
    direction = np.array([0.0, 0.0, 1.0])
    view = np.eye(4)
    if shifted:
        view = SHIFTED_VIEW
        inv = np.linalg.inv(view)
        corners, light_pos = corners @ inv, light_pos @ inv
        normal, direction = normal @ view[:3, :3].T, direction @ view[:3, :3].T   # rotation: R^-1 = R^T
    from conformance.contract.scene import Mesh
    mesh = Mesh(positions=corners[:, :3], indices=[0, 1, 2, 0, 2, 3], normals=[normal] * 4)
    draw = Draw(mesh=mesh, material=Material(**PHONG_MATERIAL), shading=shading)
    lights = (Light(type="point", color=PHONG_POINT_COLOR, position=tuple(light_pos[:3])),
              Light(type="directional", color=PHONG_DIR_COLOR, direction=tuple(direction)))
    p = Pass(draws=(draw,), lights=lights, view=view)
    return _scene(None, passes=(p,), width=PHONG_SIZE, height=PHONG_SIZE)


NORMAL_MODEL = np.array([[2.0, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) @ np.array(_rot_z(30))
NORMAL_OBJECT = np.array([0.3, 0.4, -0.866])


def _normal_scene():
    """A plane under a non-uniform scale: only the inverse transpose keeps its normal right."""
    from conformance.contract.scene import Draw, Light, Material, Pass
    mesh = _quad(z=0.0, x0=-0.3, x1=0.3, y0=-0.3, y1=0.3, normals=[NORMAL_OBJECT] * 4)
    draw = Draw(mesh=mesh, model=NORMAL_MODEL @ np.array(_translate(0, 0, 0.5)), shading="gouraud",
                material=Material(color=(1, 1, 1, 1), ka=0.0, kd=1.0, ks=0.0))
    light = Light(type="directional", color=(1, 1, 1), direction=(0.6, 0.0, 0.8))
    return _scene(None, passes=(Pass(draws=(draw,), lights=(light,)),), width=16, height=16)


def _coverage(frame):
    return (frame.color[..., 0] > 0.5)


def observe(driver: str) -> dict:
    """Render every check scene on `driver`; return plain observations (JSON-able)."""
    from backends.base import BackendUnavailable, Unsupported
    from backends.moderngl_backend import ModernglBackend, rawgl
    from conformance.contract.scene import Draw, Material, Mesh, Pass, RenderState

    try:
        b = ModernglBackend(driver=driver)
    except BackendUnavailable as exc:
        return {"available": False, "reason": str(exc)}
    out = {"available": True, "describe": b.describe(), "precision": b.precision().to_dict(),
           "capabilities": sorted(b.capabilities())}
    red = Material(color=(1, 0, 0, 1))

    # --- full-window quad: colour everywhere; its two triangles cover disjoint sets
    f = b.render(_scene([Draw(mesh=_quad(), material=Material(color=(0.5, 0.25, 1.0, 1.0)))]))
    out["quad_colors"] = np.unique((f.color * 255).round().reshape(-1, 4), axis=0).tolist()
    out["quad_shape"] = list(f.color.shape)
    out["quad_dtype"] = str(f.color.dtype)
    out["quad_depth"] = np.unique(f.depth).tolist()
    tri = [(-1, -1, 0.5), (1, -1, 0.5), (1, 1, 0.5), (-1, 1, 0.5)]
    a = b.render(_scene([Draw(mesh=Mesh(positions=[tri[0], tri[1], tri[2]]), material=red)]))
    c = b.render(_scene([Draw(mesh=Mesh(positions=[tri[0], tri[2], tri[3]]), material=red)]))
    out["half_a"], out["half_b"] = _coverage(a).tolist(), _coverage(c).tolist()

    # --- row 0 is the top: a triangle in the top half of NDC
    f = b.render(_scene([Draw(mesh=Mesh(positions=[(-0.5, 0.2, 0.5), (0.5, 0.2, 0.5), (0, 0.9, 0.5)]),
                              material=red)]))
    out["top_rows"] = np.nonzero(_coverage(f).any(axis=1))[0].tolist()

    # --- known rotation and the world-matrix order: W = model . N_leaf . N_root
    from conformance.contract.scene import Node
    square = _quad(z=0.5, x0=-0.1, x1=0.1, y0=-0.1, y1=0.1)
    nodes = (Node(name="root", matrix=_rot_z(90), children=("leaf",)), Node(name="leaf"))
    scene = _scene(None, passes=(Pass(draws=(Draw(mesh=square, model=_translate(0.5, 0, 0),
                                                  node=("root", "leaf"), material=red),)),), nodes=nodes)
    out["rotated_centroid"] = np.argwhere(_coverage(b.render(scene))).mean(axis=0).tolist()
    quadrant = _quad(z=0.5, x0=0.2, x1=0.8, y0=0.2, y1=0.8)
    f = b.render(_scene([Draw(mesh=quadrant, model=_rot_z(90), material=red)]))
    out["rotated_quadrant"] = np.argwhere(_coverage(f)).mean(axis=0).tolist()

    # --- depth funcs: clear 0.5 (d32f), three bands at z = 0.25, 0.5, 0.75
    funcs = {}
    for func in ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always"):
        st = RenderState(depth_func=func)
        draws = [Draw(mesh=_quad(z=z, x0=x0, x1=x0 + 2 / 3), material=red, state=st)
                 for z, x0 in ((0.25, -1), (0.5, -1 / 3), (0.75, 1 / 3))]
        f = b.render(_scene(draws, width=48, height=8, depth_format="d32f", clear_depth=0.5))
        funcs[func] = [bool(_coverage(f)[4, col]) for col in (8, 24, 40)]
    out["depth_funcs"] = funcs
    # depth_write false leaves the cleared value; depth_test false writes nothing either
    f = b.render(_scene([Draw(mesh=_quad(z=0.25), material=red, state=RenderState(depth_write=False))],
                        width=8, height=8, depth_format="d32f", clear_depth=0.5))
    out["nowrite"] = [bool(_coverage(f).all()), np.unique(f.depth).tolist()]
    f = b.render(_scene([Draw(mesh=_quad(z=0.75), material=red, state=RenderState(depth_test=False))],
                        width=8, height=8, depth_format="d32f", clear_depth=0.5))
    out["notest"] = [bool(_coverage(f).all()), np.unique(f.depth).tolist()]

    # --- depth quantisation: d16 and d24, values a quarter and three quarters between steps
    quant = {}
    for fmt, n in (("d16", 2 ** 16 - 1), ("d24", 2 ** 24 - 1)):
        for frac in (0.25, 0.75):
            z = (12345 + frac) / n
            f = b.render(_scene([Draw(mesh=_quad(z=z))], width=4, height=4, depth_format=fmt))
            quant[f"{fmt}:{frac}"] = (np.unique(f.depth) * n).tolist()
    out["quant"] = quant

    # --- clears per pass: pass 2 clears colour only, so pass 1's depth still tests
    near_left = Draw(mesh=_quad(z=0.2, x1=0.0), material=red)
    far_all = Draw(mesh=_quad(z=0.5), material=Material(color=(0, 1, 0, 1)))
    f = b.render(_scene(None, passes=(Pass(draws=(near_left,)), Pass(draws=(far_all,), clear=("color",))),
                        width=8, height=8, clear_color=(0, 0, 1, 1)))
    out["two_pass"] = [f.color[4, 1].tolist(), f.color[4, 6].tolist(), f.depth[4, 1], f.depth[4, 6]]

    # --- strip / fan winding and culling (CCW in NDC is front)
    strip = Mesh(positions=[(-0.8, -0.8, 0.5), (0.8, -0.8, 0.5), (-0.8, 0.8, 0.5), (0.8, 0.8, 0.5)],
                 topology="strip")
    fan = Mesh(positions=[(0, 0, 0.5), (0.8, 0, 0.5), (0.8, 0.8, 0.5), (0, 0.8, 0.5), (-0.8, 0.8, 0.5)],
               topology="fan")
    cull = {}
    for name, mesh in (("strip", strip), ("fan", fan)):
        for mode in ("none", "back", "front"):
            f = b.render(_scene([Draw(mesh=mesh, material=red, state=RenderState(cull=mode))], width=16, height=16))
            cull[f"{name}:{mode}"] = int(_coverage(f).sum())
        rev = Mesh(positions=mesh.positions, indices=list(range(len(mesh.positions)))[::-1] if name == "fan" else [1, 0, 3, 2],
                   topology=mesh.topology)
        f = b.render(_scene([Draw(mesh=rev, material=red, state=RenderState(cull="back"))], width=16, height=16))
        cull[f"{name}:reversed:back"] = int(_coverage(f).sum())
    out["cull"] = cull

    # --- flat shading takes the provoking (last) vertex; strips too
    colors = [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 0, 1)]
    f = b.render(_scene([Draw(mesh=Mesh(positions=strip.positions, colors=colors, normals=[(0, 0, -1)] * 4,
                                        topology="strip"),
                              shading="flat", material=Material(ka=1.0, kd=0.0))], width=16, height=16))
    out["flat_strip"] = [f.color[12, 3].tolist(), f.color[3, 12].tolist()]   # lower-left, upper-right

    # --- Phong / flat by hand
    out["phong"] = b.render(_phong_scene("phong")).color.tolist()
    out["phong_shifted"] = b.render(_phong_scene("phong", shifted=True)).color.tolist()
    out["flat"] = b.render(_phong_scene("flat")).color.tolist()
    out["gouraud"] = b.render(_phong_scene("gouraud")).color.tolist()
    f = b.render(_normal_scene())
    out["normal_matrix"] = np.unique(f.color[_coverage(f) | (f.color[..., 1] > 0)].reshape(-1, 4), axis=0).tolist()

    # --- w-buffer: clip-space quad with w = 1 on the left, 3 on the right, w_range (1, 3)
    wq = [(-1, -1, 0.5, 1), (3, -3, 1.5, 3), (3, 3, 1.5, 3), (-1, 1, 0.5, 1)]
    f = b.render(_scene([Draw(mesh=Mesh(positions=wq, indices=[0, 1, 2, 0, 2, 3]))], width=16, height=4,
                        depth_format="d32f", depth_mode="w", w_range=(1.0, 3.0)))
    out["wdepth"] = f.depth[2].tolist()
    f = b.render(_scene([Draw(mesh=Mesh(positions=wq, indices=[0, 1, 2, 0, 2, 3], colors=[(0, 0, 0, 1), (1, 1, 1, 1), (1, 1, 1, 1), (0, 0, 0, 1)]))],
                        width=16, height=4, color_format="rgba32f"))
    out["persp_color"] = f.color[2, :, 0].tolist()

    # --- clipping at z = 0 (the near plane of the [0, 1] depth range), both depth paths
    crossing = Mesh(positions=[(-1, -1, -0.5), (1, -1, 0.5), (1, 1, 0.5), (-1, 1, -0.5)], indices=[0, 1, 2, 0, 2, 3])
    f = b.render(_scene([Draw(mesh=crossing, material=red)], width=16, height=4, depth_format="d32f"))
    out["near_clip"] = [_coverage(f)[2].tolist(), f.depth[2].tolist()]

    # --- supersampling: an edge through a pixel centre, k = 2 -> half coverage
    f = b.render(_scene([Draw(mesh=_quad(x0=-0.25, x1=1.0))], width=4, height=4, supersample=2))
    out["ssaa"] = [f.color[1].tolist(), list(f.color.shape), list(f.depth.shape)]

    # --- stencil attachment, its clear, and formats the driver lacks
    f = b.render(_scene([Draw(mesh=_quad())], width=4, height=4, stencil_bits=8, clear_stencil=7))
    out["stencil"] = [None if f.stencil is None else np.unique(f.stencil).tolist(),
                      None if f.stencil is None else str(f.stencil.dtype)]
    try:
        b.render(_scene([Draw(mesh=_quad())], width=4, height=4, depth_format="d16", stencil_bits=8))
        out["d16_stencil"] = "rendered"
    except Unsupported as exc:
        out["d16_stencil"] = f"unsupported: {exc}"

    # --- float target stores float32
    f = b.render(_scene([Draw(mesh=_quad(), material=Material(color=(0.3, 0.7, 0.123456, 1.0)))],
                        width=4, height=4, color_format="rgba32f"))
    out["rgba32f"] = f.color[0, 0].tolist()

    # --- state must not leak: a culled scene, then a plain one draws everything
    b.render(_scene([Draw(mesh=_quad(), state=RenderState(cull="front", depth_func="never"))]))
    out["after_state"] = int(_coverage(b.render(_scene([Draw(mesh=_quad(), material=red)], width=8, height=8))).sum())

    # --- 200 scenes: every per-scene GL object released
    def live_names():
        counts = {}
        for fn in ("glIsBuffer", "glIsVertexArray", "glIsFramebuffer", "glIsRenderbuffer", "glIsProgram"):
            check = rawgl.proc(fn)
            counts[fn] = sum(1 for name in range(1, 1500) if check(name))
        return counts
    before = live_names()
    variety = [_scene([Draw(mesh=_quad(), material=red)]),
               _phong_scene("phong"), _phong_scene("gouraud"),
               _scene([Draw(mesh=_quad())], depth_format="d16", stencil_bits=0),
               _scene([Draw(mesh=_quad())], depth_format="d24", stencil_bits=8),
               _scene([Draw(mesh=fan)], depth_format="none", color_format="rgba32f")]
    t0 = time.perf_counter()
    for i in range(200):
        b.render(variety[i % len(variety)])
    out["leak"] = {"before": before, "after": live_names(), "programs_cached": len(b._programs)}
    out["ms_per_scene_mixed"] = (time.perf_counter() - t0) / 200 * 1e3
    lit64 = _phong_scene("phong").replace(target=_scene([], width=64, height=64).target)
    b.render(lit64)
    t0 = time.perf_counter()
    for _ in range(30):
        b.render(lit64)
    out["ms_per_scene_64_phong"] = (time.perf_counter() - t0) / 30 * 1e3
    b.close()

    # --- the clip-control fallback: z' = 2z - w in the vertex shader
    r = ModernglBackend(driver=driver, clip_control="remap")
    f = r.render(_scene([Draw(mesh=crossing, material=red)], width=16, height=4, depth_format="d32f"))
    out["remap_near_clip"] = [_coverage(f)[2].tolist(), f.depth[2].tolist()]
    out["remap_describe"] = r.describe()
    r.close()
    # --- GL's own orientation with a flipped read-back gives the same picture off the edges
    y = ModernglBackend(driver=driver, y_flip="readback")
    out["readback_phong"] = y.render(_phong_scene("phong")).color.tolist()
    out["readback_top_rows"] = np.nonzero(_coverage(y.render(_scene([Draw(
        mesh=Mesh(positions=[(-0.5, 0.2, 0.5), (0.5, 0.2, 0.5), (0, 0.9, 0.5)]), material=red)]))).any(axis=1))[0].tolist()
    y.close()
    return out


# ============================================================== hand-worked expectations

def phong_by_hand(P, N, C, lights, ka, kd, ks, h):
    """docs/spec.md Lighting and shading, for one view-space point (numpy float64)."""
    P, N, C = (np.asarray(v, dtype=np.float64) for v in (P, N, C))
    V = -P / np.linalg.norm(P)
    rgb = C[:3] * ka
    for kind, color, vec in lights:
        L = -np.asarray(vec) / np.linalg.norm(vec) if kind == "directional" else \
            (np.asarray(vec) - P) / np.linalg.norm(np.asarray(vec) - P)
        nl = float(N @ L)
        R = 2 * nl * N - L
        s = max(0.0, float(R @ V)) ** h if nl > 0 else 0.0
        rgb = rgb + C[:3] * np.asarray(color) * kd * max(0.0, nl) + np.asarray(color) * ks * s
    return np.concatenate([np.clip(rgb, 0, 1), [C[3]]])


PHONG_LIGHTS = (("point", PHONG_POINT_COLOR, PHONG_POINT), ("directional", PHONG_DIR_COLOR, (0, 0, 1)))


def phong_image_by_hand():
    n = PHONG_SIZE
    img = np.zeros((n, n, 4))
    m = PHONG_MATERIAL
    for j in range(n):
        for i in range(n):
            P = ((i + 0.5) / n * 2 - 1, 1 - (j + 0.5) / n * 2, PHONG_Z)
            img[j, i] = phong_by_hand(P, (0, 0, -1), m["color"], PHONG_LIGHTS, m["ka"], m["kd"], m["ks"], m["shininess"])
    return np.round(img * 255) / 255


# ============================================================== parent side (pytest)

def _run_children() -> dict:
    here = os.path.abspath(__file__)
    env = dict(os.environ)
    env.pop("GALLIUM_DRIVER", None)
    root = os.path.dirname(os.path.dirname(here))
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    procs = {d: subprocess.Popen([sys.executable, here, d], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True, env=env) for d in DRIVERS}
    results = {}
    for d, proc in procs.items():
        try:
            stdout, stderr = proc.communicate(timeout=CHILD_TIMEOUT)
        except subprocess.TimeoutExpired:
            proc.kill()
            results[d] = {"available": False, "crashed": True, "reason": f"child timed out after {CHILD_TIMEOUT} s"}
            continue
        line = next((l for l in reversed(stdout.splitlines()) if l.startswith("OBSERVED ")), None)
        if line is None:
            results[d] = {"available": False, "crashed": True,
                          "reason": f"child exited {proc.returncode}: {stderr.strip()[-2000:]}"}
        else:
            results[d] = json.loads(line[len("OBSERVED "):])
    return results


if pytest is not None and __name__ != "__main__":
    def _egl_probe():
        """Each driver started in its own worker process, as `conformance backends` does."""
        from conformance.harness.worker import BackendWorker, WorkerUnavailable
        found = {}
        for d in DRIVERS:
            worker = BackendWorker("moderngl", {"driver": d})
            try:
                hello = worker.start()
                found[d] = {"available": True, **hello.describe, "precision": hello.precision}
            except WorkerUnavailable as exc:
                found[d] = {"available": False, "reason": str(exc)}
            finally:
                worker.close()
        return found

    PROBE = _egl_probe()
    if not any(r["available"] for r in PROBE.values()):
        pytest.skip("no EGL driver can be created here: "
                    + "; ".join(f"{d}: {r['reason']}" for d, r in PROBE.items()), allow_module_level=True)

    @pytest.fixture(scope="module")
    def observed():
        return _run_children()

    @pytest.fixture(params=DRIVERS)
    def obs(request, observed):
        o = observed[request.param]
        if o.get("crashed"):
            pytest.fail(f"{request.param}: {o['reason']}")
        if not o["available"]:
            pytest.skip(f"{request.param} unavailable: {o['reason']}")
        o = dict(o)
        o["driver"] = request.param
        return o

    def test_probe_reports_both_drivers():
        for d in DRIVERS:
            r = PROBE[d]
            if not r["available"]:
                assert r["reason"].startswith("moderngl:") and "\n" not in r["reason"]
                continue
            assert d in r["renderer"].lower()
            assert r["precision"]["subpixel_bits"] == SUBPIXEL_BITS[d]
            assert set(r["precision"]["depth_formats"]) == {"d16", "d24", "d32f"}
            assert r["max_samples"] >= 1
            assert r["clip_control"] in ("glClipControl", "remap z' = 2z - w")

    def test_describe_and_precision(obs):
        d, p = obs["describe"], obs["precision"]
        assert d["driver"] == obs["driver"]
        assert obs["driver"] in d["renderer"].lower()
        assert d["mesa"] and d["mesa"][0].isdigit()
        assert p["subpixel_bits"] == SUBPIXEL_BITS[obs["driver"]]
        assert set(p["depth_formats"]) == {"d16", "d24", "d32f"}
        assert "shade.phong" in obs["capabilities"] and "aa.supersample" in obs["capabilities"]

    def test_full_window_quad_covers_every_pixel_once(obs):
        assert obs["quad_shape"] == [64, 64, 4] and obs["quad_dtype"] == "float32"
        assert obs["quad_colors"] == [[128, 64, 255, 255]]       # round(0.5*255) = 128 (tie to even)
        assert all(abs(v - 0.5) <= 1 / (2 ** 24 - 1) for v in obs["quad_depth"])
        a, b = np.array(obs["half_a"]), np.array(obs["half_b"])
        assert not (a & b).any(), "a pixel on the shared diagonal was drawn by both triangles"
        assert (a | b).all(), "a pixel on the shared diagonal was drawn by neither triangle"

    def test_row_zero_is_top(obs):
        rows = obs["top_rows"]
        assert rows and max(rows) < 32 and min(rows) >= 1
        assert obs["readback_top_rows"] == rows

    def test_known_rotation_and_matrix_order(obs):
        # square at the origin, model = translate(0.5, 0, 0), node root = Rz(90):
        # p . T . R puts it at NDC (0, 0.5): column 31.5, row 15.5 of 64.
        r, c = obs["rotated_centroid"]
        assert abs(r - 15.5) < 0.6 and abs(c - 31.5) < 0.6
        # the top-right quadrant square rotated by +90 degrees lands top-left
        r, c = obs["rotated_quadrant"]
        assert r < 32 and c < 32 and abs(r - 16) < 1 and abs(c - 16) < 1

    def test_depth_funcs(obs):
        # bands at z = 0.25, 0.5, 0.75 against a cleared 0.5
        expect = {"never": [0, 0, 0], "less": [1, 0, 0], "equal": [0, 1, 0], "lequal": [1, 1, 0],
                  "greater": [0, 0, 1], "notequal": [1, 0, 1], "gequal": [0, 1, 1], "always": [1, 1, 1]}
        for func, want in expect.items():
            assert obs["depth_funcs"][func] == [bool(w) for w in want], func
        assert obs["nowrite"] == [True, [0.5]]
        assert obs["notest"] == [True, [0.5]]

    def test_depth_quantisation(obs):
        for key, values in obs["quant"].items():
            fmt, frac = key.split(":")
            assert len(values) == 1
            k = values[0]
            assert abs(k - round(k)) < 1e-3 * (256 if fmt == "d24" else 1), f"{key}: {k} is not on the grid"
            if frac == "0.25":
                assert round(k) == 12345, key          # nearest and truncation agree
            else:
                assert round(k) in (12345, 12346), key  # llvmpipe rounds, softpipe truncates

    def test_two_passes_clear_only_what_they_name(obs):
        # pass 1 draws red at z = 0.2 on the left; pass 2 clears colour only (to blue) and
        # draws green at z = 0.5 everywhere: the kept depth rejects it on the left.
        left, right, dl, dr = obs["two_pass"]
        assert left == [0, 0, 1, 1] and right == [0, 1, 0, 1]
        assert abs(dl - 0.2) < 1e-6 and abs(dr - 0.5) < 1e-6

    def test_strip_fan_winding_and_culling(obs):
        c = obs["cull"]
        for name in ("strip", "fan"):
            assert c[f"{name}:none"] > 0
            assert c[f"{name}:back"] == c[f"{name}:none"]     # CCW in NDC is front
            assert c[f"{name}:front"] == 0
            assert c[f"{name}:reversed:back"] == 0

    def test_flat_uses_provoking_vertex(obs):
        lower_left, upper_right = obs["flat_strip"]
        # strip triangle 0 = (v0, v1, v2) -> v2 blue; triangle 1 = (v2, v1, v3) -> v3 yellow
        assert lower_left == [0, 0, 1, 1] and upper_right == [1, 1, 0, 1]

    def test_phong_by_hand(obs):
        want = phong_image_by_hand()
        got = np.array(obs["phong"])
        assert np.abs(got - want).max() <= 2 / 255 + 1e-9
        assert np.abs(np.array(obs["phong_shifted"]) - want).max() <= 2 / 255 + 1e-9
        assert np.abs(np.array(obs["readback_phong"]) - want).max() <= 2 / 255 + 1e-9

    def test_flat_and_gouraud_by_hand(obs):
        m = PHONG_MATERIAL
        corners = [(-1, -1, PHONG_Z), (1, -1, PHONG_Z), (1, 1, PHONG_Z), (-1, 1, PHONG_Z)]
        lit = [phong_by_hand(P, (0, 0, -1), m["color"], PHONG_LIGHTS, m["ka"], m["kd"], m["ks"], m["shininess"])
               for P in corners]
        flat = np.array(obs["flat"])
        # triangles (0,1,2) and (0,2,3): provoking vertices 2 (upper right) and 3 (upper left)
        assert np.abs(flat[12, 14] - lit[2]).max() <= 2 / 255
        assert np.abs(flat[3, 1] - lit[3]).max() <= 2 / 255
        gouraud = np.array(obs["gouraud"])
        # an interior pixel of triangle (0, 1, 2): the barycentric blend of the three vertices' colours
        # (w = 1, so affine), which lies ~0.02 from Phong's colour there and from every vertex's colour
        j, i = 5, 12
        x, y = (i + 0.5) / PHONG_SIZE * 2 - 1, 1 - (j + 0.5) / PHONG_SIZE * 2
        b2, b0 = (y + 1) / 2, (1 - x) / 2
        blend = b0 * lit[0] + (1 - b0 - b2) * lit[1] + b2 * lit[2]
        assert np.abs(gouraud[j, i] - blend).max() <= 2 / 255 + 1e-9
        others = [phong_image_by_hand()[j, i], *lit]
        assert min(np.abs(blend - o).max() for o in others) > 4 / 255     # the probe tells them apart

    def test_normal_matrix_is_inverse_transpose(obs):
        m3 = NORMAL_MODEL[:3, :3]
        n = NORMAL_OBJECT @ np.linalg.inv(m3).T
        n /= np.linalg.norm(n)
        L = -np.array([0.6, 0.0, 0.8])
        want = round(max(0.0, float(n @ L)) * 255) / 255
        colors = obs["normal_matrix"]
        assert len(colors) == 1
        assert np.abs(np.array(colors[0][:3]) - want).max() <= 1 / 255 + 1e-9
        wrong = NORMAL_OBJECT @ m3          # transforming the normal like a point would be visibly off
        wrong /= np.linalg.norm(wrong)
        assert abs(max(0.0, float(wrong @ L)) - want) > 5 / 255

    def test_w_buffer_depth(obs):
        # 1/w is linear in window x: 1/w = 1 + (1/3 - 1) s, s = (i + 0.5) / 16
        s = (np.arange(16) + 0.5) / 16
        w = 1 / (1 + (1 / 3 - 1) * s)
        want = (w - 1) / 2
        assert np.abs(np.array(obs["wdepth"]) - want).max() < 2e-6

    def test_perspective_correct_colour(obs):
        # colour 0 at w = 1 (left), 1 at w = 3 (right): c = (s/3) / ((1 - s) + s/3)
        s = (np.arange(16) + 0.5) / 16
        want = (s / 3) / ((1 - s) + s / 3)
        assert np.abs(np.array(obs["persp_color"]) - want).max() < 1e-5

    def test_near_plane_clipping_both_depth_paths(obs):
        # z_clip goes from -0.5 (left) to 0.5 (right): only x_ndc >= 0 survives, depth = z_ndc
        xs = (np.arange(16) + 0.5) / 16 * 2 - 1
        for key in ("near_clip", "remap_near_clip"):
            cov, depth = obs[key]
            assert cov == [bool(x > 0) for x in xs], key
            d = np.array(depth)[8:]
            assert np.abs(d - 0.5 * xs[8:]).max() < 1e-6, key
        assert obs["remap_describe"]["clip_control"].startswith("remap")

    def test_supersample_box_resolve(obs):
        row, shape, dshape = obs["ssaa"]
        assert shape == [4, 4, 4] and dshape == [4, 4]
        # edge at window x = 1.5: pixel 1 has one of its two sample columns covered
        assert [round(px[0] * 255) for px in row] == [0, 128, 255, 255]

    def test_stencil_and_unsupported_formats(obs):
        assert obs["stencil"] == [[7], "uint8"]
        assert obs["d16_stencil"].startswith("unsupported")

    def test_float_target(obs):
        got = obs["rgba32f"]
        assert np.abs(np.array(got) - np.float32([0.3, 0.7, 0.123456, 1.0])).max() < 1e-6

    def test_state_does_not_leak_between_scenes(obs):
        assert obs["after_state"] == 64

    def test_200_scenes_release_everything(obs):
        leak = obs["leak"]
        before, after = leak["before"], leak["after"]
        for fn in ("glIsBuffer", "glIsVertexArray", "glIsFramebuffer", "glIsRenderbuffer"):
            assert after[fn] == before[fn], (fn, before, after)
        assert after["glIsProgram"] == leak["programs_cached"] <= 32   # only the bounded cache
        print(f"{obs['driver']}: {obs['ms_per_scene_mixed']:.2f} ms/scene mixed, "
              f"{obs['ms_per_scene_64_phong']:.2f} ms per 64x64 phong scene")

    def test_unknown_driver_is_unavailable():
        code = ("from backends.base import BackendUnavailable\n"
                "from backends.moderngl_backend import ModernglBackend\n"
                "try:\n    ModernglBackend(driver='nosuchpipe')\nexcept BackendUnavailable as e:\n    print('UNAVAILABLE', e)\n")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
        assert "UNAVAILABLE moderngl: unknown driver 'nosuchpipe' (known: llvmpipe, softpipe, auto)" in out.stdout
        assert "apt-get" not in out.stdout     # a bad name is not blamed on EGL
        assert "\n" not in out.stdout.strip()

    _DECLARATION = re.compile(r"^\s*(flat\s+|smooth\s+|noperspective\s+)?(in|out|uniform)\s")

    def _changed_lines(base: str, bug: str) -> list:
        a, b = base.splitlines(), bug.splitlines()
        ops = difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes()
        return [(a[i1:i2], b[j1:j2]) for tag, i1, i2, j1, j2 in ops if tag != "equal"]

    def _assert_one_place(base, bug, name):
        """A plant is one line of one shader, or one line on each side of a varying it adds (the
        vertex stage writes it, the fragment stage reads it); declarations of in/out/uniform aside."""
        statements, varyings = [], {"out": set(), "in": set()}
        for stage_base, stage_bug in zip(base, bug):
            changes = _changed_lines(stage_base, stage_bug)
            assert all(len(old) <= 1 and len(new) <= 1 for old, new in changes), (name, changes)
            stage = [new or old for old, new in changes if not _DECLARATION.match((new or old)[0])]
            assert len(stage) <= 1, (name, stage)
            statements += stage
            for old, new in changes:
                if (m := _DECLARATION.match((new or old)[0])):
                    varyings[m.group(2)].add((new or old)[0].split()[-1])
        assert len(statements) == 1 or (len(statements) == 2 and varyings["out"] & varyings["in"]), (name, statements)

    def test_each_planted_bug_changes_one_place_of_the_generated_glsl():
        from backends.moderngl_backend import glsl, texture_glsl
        # the advanced family's bugs live in the one program that has their code
        own_program = {"bump-dv-sign": dict(shading="phong", lights=("directional",), bump=True),
                       "seed-exponent-16": dict(shading="gouraud", lights=("directional",), program="seed")}
        # the texture family's bugs live in textured programs or sampler parameters: untextured
        # GLSL stays as it is (tests/test_texture_backends.py shows each one caught on llvmpipe)
        textured_only = set(texture_glsl.PLANTED) | set(glsl.CROSS_STAGE_PLANTED)
        for name in glsl.PLANTED:
            for shading in ("unlit", "gouraud", "phong"):
                key = glsl.ProgramKey(shading=shading, lights=("point",) if shading != "unlit" else (),
                                      fog="linear" if name == "fog-inverted" else "none")
                base = glsl.sources(key)
                bug = glsl.sources(glsl.ProgramKey(**{**key.__dict__, "planted": (name,)}))
                lit_only = name in ("modelview-normals", "ungated-specular", "specular-times-material")
                assert (bug == base) == (lit_only and shading == "unlit" or name in textured_only
                                         or name in own_program), (name, shading)
                if bug != base:
                    _assert_one_place(base, bug, name)
            if name in own_program:
                key = glsl.ProgramKey(**own_program[name])
                bug = glsl.sources(glsl.ProgramKey(**{**key.__dict__, "planted": (name,)}))
                assert glsl.sources(key) != bug, name
                _assert_one_place(glsl.sources(key), bug, name)
        with pytest.raises(ValueError, match="planted"):
            glsl.sources(glsl.ProgramKey(shading="unlit", planted=("nope",)))


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    print("OBSERVED " + json.dumps(observe(sys.argv[1]), default=float))
