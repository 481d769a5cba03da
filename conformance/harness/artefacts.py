"""Pictures and scene files a person looks at: reference, output, diff heat map, tolerance mask,
and the same four zoomed around the bad pixels.

Names start with the scene's content hash, so the same scene is never written twice and a
file can be traced back to its record.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from PIL import Image

from conformance.results.pictures import heat, mask, to_rgb8
from conformance.results.schema import ARTEFACTS


def _save_png(path: Path, rgb: np.ndarray, scale: int):
    img = Image.fromarray(rgb, "RGB")
    if scale > 1:
        img = img.resize((img.width * scale, img.height * scale), Image.NEAREST)
    img.save(path, optimize=True)


def display_scale(width: int, height: int) -> int:
    """Upscale small targets with nearest-neighbour so single pixels stay visible."""
    side = max(width, height)
    return max(1, 256 // side) if side < 256 else 1


# Zoomed crops: a minimal failing scene of a few pixels is a speck in a 256-pixel picture, so the
# pictures are also cut around the bad pixels and upscaled (nearest neighbour) to about
# ZOOM_DISPLAY pixels. ZOOM_MARGIN pixels of context on every side, at least ZOOM_MIN_SIDE pixels
# across, so the bad pixels are seen with their neighbours. When the bad pixels spread over more
# than half the frame, the crop centres on the worst one instead.
ZOOM_MARGIN = 3
ZOOM_MIN_SIDE = 12
ZOOM_DISPLAY = 256


def zoom_box(verdict, width: int, height: int):
    """{"box": [x0, y0, x1, y1] (columns x0..x1-1, rows y0..y1-1), "scale", "around", "size": [w, h]}
    or None when there are no bad pixels or the crop would not magnify beyond the full picture."""
    bad = getattr(verdict, "bad_mask", None)
    if bad is None or np.shape(bad) != (height, width) or not np.any(bad):
        return None
    rows, cols = np.nonzero(bad)
    x0, x1, y0, y1 = cols.min() - ZOOM_MARGIN, cols.max() + 1 + ZOOM_MARGIN, rows.min() - ZOOM_MARGIN, rows.max() + 1 + ZOOM_MARGIN
    around = "bad pixels"
    if max(x1 - x0, y1 - y0) > max(width, height) / 2:
        error = np.where(bad, np.asarray(verdict.error_map, np.float64), -1.0)
        r, c = np.unravel_index(int(np.argmax(error)), error.shape)
        x0, x1, y0, y1 = c - ZOOM_MIN_SIDE // 2, c + ZOOM_MIN_SIDE // 2, r - ZOOM_MIN_SIDE // 2, r + ZOOM_MIN_SIDE // 2
        around = f"the worst bad pixel ({c},{r})"
    x0, x1 = _span(x0, x1, width)
    y0, y1 = _span(y0, y1, height)
    scale = max(1, ZOOM_DISPLAY // max(x1 - x0, y1 - y0))
    if scale <= display_scale(width, height):
        return None
    return {"box": [int(x0), int(y0), int(x1), int(y1)], "scale": int(scale), "around": around,
            "size": [int(width), int(height)]}


def _span(lo: int, hi: int, size: int):
    """[lo, hi) widened to ZOOM_MIN_SIDE (or the whole side) and moved inside [0, size)."""
    side = min(size, max(hi - lo, ZOOM_MIN_SIDE))
    lo -= (side - (hi - lo)) // 2
    lo = min(max(lo, 0), size - side)
    return lo, lo + side


def write_scene(out: Path, sub: str, scene, stem: str) -> str:
    folder = Path(out) / ARTEFACTS / sub
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}.json"
    if not path.exists():
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(scene.to_json() + "\n", encoding="utf-8")
        tmp.replace(path)
    return str(path.relative_to(out))


def write_images(out: Path, sub: str, stem: str, expectation, frame, verdict) -> dict:
    """PNG files for one judged example; returns {kind: path relative to out}."""
    folder = Path(out) / ARTEFACTS / sub
    folder.mkdir(parents=True, exist_ok=True)
    h, w = expectation.color.shape[:2]
    scale = display_scale(w, h)
    paths = {}
    images = {"reference": to_rgb8(expectation.color),
              "mask": mask(expectation.ambiguous, expectation.color_tolerance)}
    if frame is not None and np.shape(frame.color)[:2] == (h, w):
        images["output"] = to_rgb8(frame.color)
        if verdict is not None and getattr(verdict, "error_map", None) is not None:
            images["diff"] = heat(verdict.error_map, verdict.bad_mask)
    for kind, rgb in images.items():
        path = folder / f"{stem}.{kind}.png"
        _save_png(path, rgb, scale)
        paths[kind] = str(path.relative_to(out))
    zoom = zoom_box(verdict, w, h)
    if zoom is not None:
        x0, y0, x1, y1 = zoom["box"]
        for kind, rgb in images.items():
            path = folder / f"{stem}.{kind}.zoom.png"
            _save_png(path, np.ascontiguousarray(rgb[y0:y1, x0:x1]), zoom["scale"])
            paths[f"{kind}_zoom"] = str(path.relative_to(out))
    return paths


def debug_sections(frame) -> dict:
    """A frame's debug sections (Frame.debug) as {title: text}, whatever a plugin put there."""
    debug = getattr(frame, "debug", None)
    if not isinstance(debug, dict):
        return {}
    return {str(title): str(text) for title, text in debug.items()}


def write_debug(out: Path, sub: str, stem: str, sections: dict) -> str:
    """HASH.debug.json: what the backend gave its driver for one example (ordered sections)."""
    folder = Path(out) / ARTEFACTS / sub
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}.debug.json"
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(sections, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    tmp.replace(path)
    return str(path.relative_to(out))
