"""Orchestration: Scene + declared Precision → Expectation.

numpy vertex stage and triangle setup (`triangle_setup`, with the draws' texture stages
collected by `texture.Plan`), then the jitted per-sample kernel (`raster`: the whole fragment
pipeline, texturing included) over tiles of at most TILE×TILE samples (power-of-two shapes, so a run
builds few programs, memory stays bounded and a triangle that misses a tile costs that tile
nothing), then the box resolve, output quantisation, tolerance and ambiguity (`ambiguity`).
"""
from __future__ import annotations

import time

import numpy as np

from conformance.contract.precision import Precision
from conformance.contract.scene import Scene

from . import ambiguity, area_coverage, envmap, jaxconfig, lod, quantize, raster, texture
from conformance.contract.expectation import Expectation
from .triangle_setup import SHADE_BUMP, SHADE_ENV, SHADE_SEED, SnapModel, bucket, build_table, pad_rows

TILE = 128


def compilation_count() -> int:
    """Programs built (traced and compiled, or loaded from the persistent cache) so far."""
    return raster.trace_count()


def _tile_side(samples: int) -> int:
    """The power of two ≥ samples, between the kernel window and TILE: few distinct shapes
    (so few programs) for any target size; samples beyond the image are discarded."""
    side = raster.WINDOW
    while side < min(samples, TILE):
        side *= 2
    return side


def _tiles(total: int, size: int):
    return [(o, size) for o in range(0, total, size)]


def render(scene: Scene, precision: Precision | None = None, ties: str = "top-left") -> Expectation:
    """The reference's answer for `scene` under the declared `precision`. `ties` says how a sample
    exactly on an edge may be decided (ambiguity.TIE_RULES): by the spec's top-left rule, or
    ("any") by any consistent convention, as OpenGL allows."""
    precision = precision or Precision()
    t0 = time.perf_counter()
    scene, lod_levels = lod.resolve(scene)       # the levels of detail this scene draws
    target = scene.target
    snap = SnapModel.from_precision(precision, target.width, target.height)
    plan = texture.Plan(scene, precision)
    table = build_table(scene, snap, plan)
    t_setup = time.perf_counter()
    env = _kernel_env(target, precision, snap, plan, ambiguity.tie_directions(ties))
    traces = compilation_count()
    buffers, tiles, size = _rasterize(scene, table, env, snap, plan)
    t_raster = time.perf_counter()
    if compilation_count() != traces:           # only a new program adds mappings
        jaxconfig.relieve_map_pressure()
    out = _expectation(scene, precision, buffers)
    info = {
        "compilations": compilation_count(),
        "triangles": int(np.count_nonzero(table["valid"])),
        "rows": int(table["valid"].shape[0]),
        "bucket": size, "tiles": len(tiles), "tile_shape": list(buffers["tile"]),
        "candidates": ambiguity.N_CANDIDATES, "delta_px": snap.delta, "ties": ties,
        "exact_triangles": int(np.count_nonzero(table["valid"] & (table["delta"] == 0))),
        "texture_entries": plan.entries,
        **({"lod_levels": lod_levels} if lod_levels else {}),
        "time_s": time.perf_counter() - t0, "setup_s": t_setup - t0, "raster_s": t_raster - t_setup,
    }
    if target.supersample > 1:      # how close the k×k grid's coverage gets to the exact area (aa.supersample)
        info["area_coverage"] = area_coverage.grid_error(scene)
    out.info = info
    return out


def _kernel_env(target, precision: Precision, snap: SnapModel, plan, tie_dirs) -> dict:
    """The kernel's per-render constants (arrays, so one program serves every scene of a shape)."""
    fmt = target.depth_format
    code = quantize.DEPTH_CODES[fmt]
    has_depth = fmt != "none"
    clear_dq = float(quantize.quantize_depth(np, np.array(target.clear_depth), code))
    margin_step = quantize.depth_fixed_step(fmt) if has_depth else 0.0
    return {
        "k": np.float64(target.supersample),
        "offsets": ambiguity.OFFSETS, "beta": ambiguity.BETA, "variant": ambiguity.VARIANT,
        "union": ambiguity.UNION, "tie_dirs": tie_dirs,
        "clear_color": np.asarray(target.clear_color, dtype=np.float64),
        "clear_depth": np.float64(target.clear_depth), "clear_dq": np.float64(clear_dq),
        "depth_code": np.int32(code), "depth_mode": np.int32(target.depth_mode == "w"),
        "w_range": np.asarray(target.w_range or (0.0, 1.0), dtype=np.float64),
        "depth_step": np.float64(quantize.depth_fixed_step(fmt)),
        "depth_ulps": np.float64(precision.depth_ulps),
        "clip_margin": np.float64(max(precision.depth_ulps * margin_step,
                                      8.0 * 2.0 ** -precision.vertex_mantissa_bits)),
        "sens_delta": np.float64(snap.delta),
        "eps": np.float64(2.0 ** -precision.vertex_mantissa_bits),
        # fragment operations (fragment_ops): what the colour buffer stores, the declared
        # shading error, the alpha test's rounding margin (one step of the declared colour bits)
        "rgba8": np.bool_(target.color_format == "rgba8"),
        "color_step": np.float64(quantize.color_step(target.color_format) or 0.0),
        "shade_err": np.float64(precision.shading_ulps / 2.0 ** precision.color_bits),
        "alpha_margin": np.float64(1.0 / 2.0 ** precision.color_bits),
        "clear_stencil": np.int32(target.clear_stencil),
        # texture stages (texture.py): the window's size for the footprint, the plan's tables
        "size": np.array([target.width, target.height], dtype=np.float64), "tex": plan.tables(),
    }


def _tile_rows(table: dict, tiles, th: int, tw: int, k: int, snap: SnapModel) -> list:
    """Which rows each tile needs: those whose (δ-widened) bounding box meets the tile's samples,
    and every row that clears a buffer or accumulates."""
    box = table["bbox"]
    pad = snap.delta + 1e-9
    keep = []
    for y0, x0 in tiles:
        lo_x, hi_x = (x0 + 0.5) / k, (x0 + tw - 0.5) / k
        lo_y, hi_y = (y0 + 0.5) / k, (y0 + th - 0.5) / k
        hit = ((box[:, 0] - pad <= hi_x) & (box[:, 1] + pad >= lo_x)
               & (box[:, 2] - pad <= hi_y) & (box[:, 3] + pad >= lo_y) & table["valid"])
        keep.append(np.flatnonzero(hit | table["clear_c"] | table["clear_d"] | table["clear_s"]
                                   | np.any(table["acc_op"] > 0, axis=1)))
    return keep


def _rasterize(scene: Scene, table: dict, env: dict, snap: SnapModel, plan):
    """Run the kernel over every tile; the per-sample buffers (whole tiles, cropped later)."""
    k = scene.target.supersample
    Hs, Ws = scene.target.height * k, scene.target.width * k
    th, tw = _tile_side(Hs), _tile_side(Ws)
    tiles = [(y0, x0) for y0, _ in _tiles(Hs, th) for x0, _ in _tiles(Ws, tw)]
    keep = _tile_rows(table, tiles, th, tw, k, snap)
    size = bucket(max(len(i) for i in keep))
    with_bump = bool(np.any(table["valid"] & (table["shade"] == SHADE_BUMP)))   # its own programs
    with_env = bool(np.any(table["valid"] & np.isin(table["shade"], (SHADE_ENV, SHADE_SEED))))
    if with_env or with_bump:
        env["envtex"] = envmap.stack_textures(envmap.textures_used(scene))
    Kc = ambiguity.N_CANDIDATES
    Hp, Wp = -(-Hs // th) * th, -(-Ws // tw) * tw          # whole tiles, no more
    b = {"color": np.empty((Kc, Hp, Wp, 4)), "depth": np.empty((Kc, Hp, Wp)),
         "sens_c": np.empty((1, Hp, Wp, 4)), "sens_d": np.empty((1, Hp, Wp)),
         "stencil": np.empty((Hp, Wp), dtype=np.uint8), "tile": (th, tw)}
    for (y0, x0), index in zip(tiles, keep):
        rows = pad_rows(table, index, size)
        out = raster.tile_program(rows, dict(env, x0=np.float64(x0), y0=np.float64(y0)), th=th, tw=tw,
                                  with_bump=with_bump, with_env=with_env, plan=plan.static())
        c, d, sc, sd, sten = (np.asarray(o) for o in out)
        at = (slice(y0, y0 + th), slice(x0, x0 + tw))
        b["stencil"][at] = sten
        b["color"][(slice(None),) + at] = c.transpose(1, 2, 3, 0)
        b["depth"][(slice(None),) + at] = d
        b["sens_c"][(0,) + at] = sc.transpose(1, 2, 0)
        b["sens_d"][(0,) + at] = sd
    return b, tiles, size


def _expectation(scene: Scene, precision: Precision, b: dict) -> Expectation:
    """Resolve, quantise, tolerance and ambiguity from the per-sample buffers."""
    target = scene.target
    k, H, W = target.supersample, target.height, target.width
    Hs, Ws = H * k, W * k
    fmt = target.depth_format

    def resolve(a):                      # box filter over each pixel's k×k samples
        a = a[:, :Hs, :Ws]
        if k == 1:                       # one sample per pixel: the mean of one value is it
            return np.ascontiguousarray(a)
        shape = a.shape[:1] + (H, k, W, k) + a.shape[3:]
        return a.reshape(shape).mean(axis=(2, 4))

    exact = resolve(b["color"])
    colors = quantize.quantize_color(exact, target.color_format)
    sens_c = resolve(b["sens_c"])[0]
    tol_c = ambiguity.color_tolerance(colors[0], sens_c, target.color_format, precision)
    amb = ambiguity.disagreement(colors, tol_c)
    depth = depth_c = tol_d = None
    if fmt != "none":
        depth_c = resolve(b["depth"])
        depth = depth_c[0]
        tol_d = ambiguity.depth_tolerance(depth, resolve(b["sens_d"])[0], fmt, precision)
        amb = amb | ambiguity.disagreement(depth_c, tol_d)
    # the stencil of each pixel's centre sample (k odd; supersampled stencil is not judged)
    stencil = (np.ascontiguousarray(b["stencil"][k // 2:Hs:k, k // 2:Ws:k]) if target.stencil_bits else None)
    for a in (colors, exact, tol_c, depth_c, tol_d):
        if a is not None and not np.all(np.isfinite(a)):
            raise FloatingPointError("reference produced a non-finite value")   # a bug, never data
    # A supersampled RGBA8 backend rounds every sample before the resolve (an RGBA8 multisample
    # surface stores its samples), so the rounding of the exact mean decides nothing there: no
    # exact colour, no bias check.
    color_exact = np.clip(exact[0], 0.0, 1.0) if k == 1 else None
    return Expectation(color=colors[0], color_candidates=colors, color_tolerance=tol_c,
                       ambiguous=amb, color_exact=color_exact, color_sensitivity=sens_c,
                       color_step=quantize.color_step(target.color_format),
                       depth=depth, depth_candidates=depth_c, depth_tolerance=tol_d,
                       stencil=stencil)
