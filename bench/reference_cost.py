"""The reference's cost curve: warm time per scene against pixels × triangles, fitted.

The fit is log t = a + b·log(pixels) + c·log(triangles) (least squares over the measured
scenes), so b and c say how the time grows with each; the measured points are kept beside it.
"""
from __future__ import annotations

import numpy as np

from .renderers import time_reference
from .scenes import scene


def measure(points: list, repeat: int, budget_s: float) -> list:
    """[{"size", "triangles", "pixels", "seconds", "info"}] for (size, triangles) points."""
    import reference
    from conformance.contract.precision import Precision
    out = []
    for size, triangles in points:
        sc = scene(size, triangles)
        seconds = time_reference(sc, repeat, budget_s)
        info = reference.render(sc, Precision()).info
        out.append({"size": size, "triangles": triangles, "pixels": size * size, "seconds": seconds,
                    "tiles": info.get("tiles"), "bucket": info.get("bucket"),
                    "raster_s": info.get("raster_s")})
    return out


def fit(points: list) -> dict | None:
    """log-log least squares; None with fewer than three points."""
    if len(points) < 3:
        return None
    A = np.array([[1.0, np.log(p["pixels"]), np.log(p["triangles"])] for p in points])
    y = np.log([p["seconds"] for p in points])
    (a, b, c), *_ = np.linalg.lstsq(A, y, rcond=None)
    pred = A @ np.array([a, b, c])
    return {"formula": "t = exp(a) * pixels^b * triangles^c", "a": float(a), "b": float(b), "c": float(c),
            "rms_log_error": float(np.sqrt(np.mean((pred - y) ** 2)))}


def predict(model: dict, pixels: float, triangles: float) -> float:
    return float(np.exp(model["a"]) * pixels ** model["b"] * triangles ** model["c"])
