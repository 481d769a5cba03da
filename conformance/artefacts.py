"""Pictures and scene files a person looks at: reference, output, diff heat map, ambiguity mask.

Names start with the scene's content hash, so the same scene is never written twice and a
file can be traced back to its record.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

ARTEFACTS = "artefacts"
HEAT_SCALE = 0.25   # an error of 0.25 (a quarter of full range) is shown at full heat


def _to_rgb8(color: np.ndarray) -> np.ndarray:
    rgb = np.nan_to_num(np.asarray(color, dtype=np.float64)[..., :3], nan=1.0)
    return (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def _heat(error: np.ndarray, bad: np.ndarray | None) -> np.ndarray:
    """Error magnitude on the inferno scale; bad pixels tinted cyan so they stand out."""
    from matplotlib import colormaps
    e = np.clip(np.nan_to_num(np.asarray(error, dtype=np.float64), nan=HEAT_SCALE) / HEAT_SCALE, 0.0, 1.0)
    rgb = colormaps["inferno"](e)[..., :3]
    if bad is not None and bad.any():
        rgb[bad] = 0.5 * rgb[bad] + 0.5 * np.array([0.0, 1.0, 1.0])
    return (rgb * 255.0 + 0.5).astype(np.uint8)


def _mask(ambiguous: np.ndarray, tolerance: np.ndarray) -> np.ndarray:
    """Ambiguous pixels white, tolerance as grey level elsewhere."""
    tol = np.asarray(tolerance, dtype=np.float64).max(axis=-1) if tolerance.ndim == 3 else tolerance
    grey = np.clip(tol / 0.1, 0.0, 1.0) * 0.6
    img = np.repeat(grey[..., None], 3, axis=-1)
    img[np.asarray(ambiguous, dtype=bool)] = 1.0
    return (img * 255.0 + 0.5).astype(np.uint8)


def _save_png(path: Path, rgb: np.ndarray, scale: int):
    img = Image.fromarray(rgb, "RGB")
    if scale > 1:
        img = img.resize((img.width * scale, img.height * scale), Image.NEAREST)
    img.save(path, optimize=True)


def display_scale(width: int, height: int) -> int:
    """Upscale small targets with nearest-neighbour so single pixels stay visible."""
    side = max(width, height)
    return max(1, 256 // side) if side < 256 else 1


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
    images = {"reference": _to_rgb8(expectation.color),
              "mask": _mask(expectation.ambiguous, expectation.color_tolerance)}
    if frame is not None and np.shape(frame.color)[:2] == (h, w):
        images["output"] = _to_rgb8(frame.color)
        if verdict is not None and getattr(verdict, "error_map", None) is not None:
            images["diff"] = _heat(verdict.error_map, verdict.bad_mask)
    for kind, rgb in images.items():
        path = folder / f"{stem}.{kind}.png"
        _save_png(path, rgb, scale)
        paths[kind] = str(path.relative_to(out))
    return paths
