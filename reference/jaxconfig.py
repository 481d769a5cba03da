"""JAX settings the reference needs before anything is traced.

float64 everywhere (the reference is the exact side of the comparison), and the persistent
compilation cache in a user cache directory so a fresh process does not pay XLA again for the
handful of programs a run uses (small programs included: both thresholds are zero).
"""
from __future__ import annotations

import os
from pathlib import Path

import jax


def cache_dir() -> Path:
    """~/.cache/pipeline-conformance/jax, or under $XDG_CACHE_HOME when it is set."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pipeline-conformance" / "jax"


def configure() -> None:
    jax.config.update("jax_enable_x64", True)
    if jax.config.jax_compilation_cache_dir is None:   # respect a cache the user already chose
        path = cache_dir()
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError:
            return                                     # read-only home: run without the cache
        jax.config.update("jax_compilation_cache_dir", str(path))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)


configure()
