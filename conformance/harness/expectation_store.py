"""Expectations kept on disk between runs, by scene hash: a rerun of the same scenes (CI on
every commit, the same seed, a shrunk scene replayed) does not render the reference again.

The key covers everything an expectation depends on: the scene's content hash, the declared
precision, the tie rule (the judging profile's), and the source of the reference and the scene contract (a change to either
invalidates every entry). Folder: $CONFORMANCE_EXPECTATION_CACHE, else
~/.cache/pipeline-conformance/expectations (under $XDG_CACHE_HOME when set); the value `off`
turns the store off. Entries are .npz files written atomically; one that cannot be read is
treated as missing.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from conformance.contract.expectation import Expectation

ENV = "CONFORMANCE_EXPECTATION_CACHE"
ARRAYS = ("color", "color_candidates", "color_tolerance", "ambiguous", "color_exact", "color_sensitivity",
          "depth", "depth_candidates", "depth_tolerance", "stencil")
_VERSION: list = []


def folder() -> Path | None:
    """Where expectations are kept, or None when the store is off."""
    value = os.environ.get(ENV)
    if value == "off":
        return None
    if value:
        return Path(value)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pipeline-conformance" / "expectations"


def code_version() -> str:
    """sha256 of the reference's and the contract's source files (computed once per process)."""
    if not _VERSION:
        import reference
        import conformance.contract as contract
        h = hashlib.sha256()
        for package in (reference, contract):
            for path in sorted(Path(package.__file__).parent.glob("*.py")):
                h.update(path.name.encode() + b"\0" + path.read_bytes())
        _VERSION.append(h.hexdigest())
    return _VERSION[0]


def key(scene, precision, ties: str = "top-left") -> str:
    text = json.dumps([scene.content_hash(), precision.to_dict(), ties, code_version()], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


class ExpectationStore:
    """load/save Expectations under one folder (created on the first save)."""

    def __init__(self, root: Path):
        self.root = Path(root)

    def _path(self, k: str) -> Path:
        return self.root / k[:2] / f"{k}.npz"

    def load(self, scene, precision, ties: str = "top-left") -> Expectation | None:
        path = self._path(key(scene, precision, ties))
        try:
            with np.load(path, allow_pickle=False) as data:
                values = {name: (data[name] if name in data.files else None) for name in ARRAYS}
                meta = json.loads(str(data["meta"]))
        except (OSError, ValueError, KeyError):
            return None
        info = dict(meta["info"], expectation_cache="hit")
        return Expectation(**values, color_step=meta["color_step"], info=info)

    def save(self, scene, precision, expectation: Expectation, ties: str = "top-left") -> None:
        path = self._path(key(scene, precision, ties))
        arrays = {name: getattr(expectation, name) for name in ARRAYS if getattr(expectation, name) is not None}
        meta = json.dumps({"color_step": expectation.color_step, "info": expectation.info}, default=str)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
            np.savez(tmp, meta=np.array(meta), **arrays)
            os.replace(tmp, path)
        except OSError:
            pass                       # a read-only or full disk: run without the store


def default_store() -> ExpectationStore | None:
    root = folder()
    return ExpectationStore(root) if root is not None else None
