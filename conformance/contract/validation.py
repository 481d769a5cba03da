"""The contract's field checks, below every part of the Scene: scene.py, texture.py, fragment.py
and advanced.py all validate through these, and this module imports none of them, so any of
them may be imported first.

Each check coerces one value or raises SceneError naming its path, e.g.
``passes[0].draws[2].mesh.indices: index 17 out of range for 12 vertices``.
"""
from __future__ import annotations

import math

import numpy as np

MAX_ABS_COORD = 1e30        # finite float32 range with headroom for a 4x4 product
IDENTITY = tuple(tuple(float(i == j) for j in range(4)) for i in range(4))


class SceneError(ValueError):
    """A scene that breaks the contract; the message starts with the field's path."""

    def __init__(self, path: str, message: str):
        self.path = path
        self.detail = message
        super().__init__(f"{path}: {message}" if path else message)


def short(value) -> str:
    """A value as an error message quotes it: its repr, cut to 40 characters."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _shape_text(shape):
    return "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"


def array(path, value, *, shape, dtype=np.float64, finite=True, limit=MAX_ABS_COORD):
    """Coerce `value` to a read-only array of `shape` (None = any length), naming `path` on error.
    Only numbers are numbers: a JSON string ("0.5") where one belongs, or an array of booleans, is
    refused at the first such item, not converted (numpy would parse the string)."""
    try:
        raw = value if isinstance(value, np.ndarray) else np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raw = None
    if raw is not None and raw.dtype.kind in "USbO":
        _refuse_non_numbers(path, value)
    try:
        arr = np.array(value if raw is None else raw, dtype=dtype)
    except (TypeError, ValueError, OverflowError):
        raise SceneError(path, f"expected numbers of shape {_shape_text(shape)}, got {short(value)}") from None
    if arr.ndim != len(shape) or any(s is not None and a != s for a, s in zip(arr.shape, shape)):
        raise SceneError(path, f"expected shape {_shape_text(shape)}, got {tuple(arr.shape)}")
    if finite and arr.dtype.kind == "f":
        bad = ~np.isfinite(arr)
        if bad.any():
            where = tuple(int(i) for i in np.argwhere(bad)[0])
            raise SceneError(path, f"value {arr[where]} at {list(where)} is not finite")
        if limit is not None and arr.size and np.abs(arr).max() > limit:
            raise SceneError(path, f"magnitude {np.abs(arr).max():g} exceeds {limit:g}")
    arr.setflags(write=False)
    return arr


def _refuse_non_numbers(path, value, where=""):
    """SceneError at the first item of nested lists that is not a number (a string, a boolean)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        for i, item in enumerate(value):
            _refuse_non_numbers(path, item, f"{where}[{i}]")
    elif isinstance(value, (bool, np.bool_, str, bytes)):
        raise SceneError(f"{path}{where}", f"expected a number, got {short(value)} "
                         f"({'a boolean' if isinstance(value, (bool, np.bool_)) else 'a string'})")


def choice(path, value, options):
    if not isinstance(value, str) or value not in options:
        raise SceneError(path, f"{value!r} is not one of {', '.join(options)}")
    return value


def integer(path, value, lo, hi):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise SceneError(path, f"expected an integer, got {short(value)}")
    if not lo <= value <= hi:
        raise SceneError(path, f"{value} is outside [{lo}, {hi}]")
    return int(value)


def number(path, value, lo=-math.inf, hi=math.inf):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise SceneError(path, f"expected a number, got {short(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise SceneError(path, f"value {value} is not finite")
    if not lo <= value <= hi:
        raise SceneError(path, f"{value} is outside [{lo}, {hi}]")
    return value


def boolean(path, value):
    if not isinstance(value, (bool, np.bool_)):
        raise SceneError(path, f"expected true or false, got {short(value)}")
    return bool(value)


def tuple_of(path, value, kind):
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__"):
        raise SceneError(path, f"expected a list, got {short(value)}")
    items = tuple(value)
    for i, item in enumerate(items):
        if not isinstance(item, kind):
            raise SceneError(f"{path}[{i}]", f"expected {kind.__name__}, got {short(item)}")
    return items
