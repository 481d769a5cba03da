"""JAX settings the reference needs before anything is traced, and the one limit it must watch.

float64 everywhere (the reference is the exact side of the comparison), and the persistent
compilation cache in a user cache directory so a fresh process does not pay XLA again for the
handful of programs a run uses (small programs included: both thresholds are zero).

XLA's CPU backend maps about a thousand memory regions for each program it holds (a kernel's
code and data, section by section) and unmaps them only when the program is dropped. A long
run that builds a few dozen programs (a search over many scene structures) reaches Linux's
per-process limit, vm.max_map_count (65,530 by default), and XLA then segfaults in the compile,
the cache write or the cache read that wanted one more mapping. `relieve_map_pressure` drops
JAX's in-memory programs before that; the persistent cache gives a dropped one back in seconds.
"""
from __future__ import annotations

import os
from pathlib import Path

import jax

MAP_HEADROOM = 0.5      # drop the programs once half the process's mapping limit is used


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


def _map_limit() -> int | None:
    try:
        return int(Path("/proc/sys/vm/max_map_count").read_text())
    except (OSError, ValueError):
        return None                     # not Linux: no such limit to watch


def mapped_regions() -> int:
    """How many memory mappings this process holds (Linux), 0 where that cannot be read."""
    try:
        with open("/proc/self/maps", "rb") as maps:
            return maps.read().count(b"\n")
    except OSError:
        return 0


def relieve_map_pressure() -> bool:
    """Drop every compiled program this process holds if its mappings are past the headroom;
    True when it did. Call it between renders, never inside one."""
    limit = _map_limit()
    if limit is None or mapped_regions() < MAP_HEADROOM * limit:
        return False
    jax.clear_caches()
    return True


configure()
