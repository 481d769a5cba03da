"""Finding a backend by name: built-ins, `package.module:ClassName`, or the entry-point group.

A user's renderer plugs in without touching this repository: either name its class on
the command line or declare an entry point in group `conformance.backends`.
"""
from __future__ import annotations

import importlib
from importlib.metadata import entry_points

BUILTIN = {
    "numba": "backends.numba_backend:NumbaBackend",
    "moderngl": "backends.moderngl_backend:ModernglBackend",
}
ENTRY_POINT_GROUP = "conformance.backends"


class UnknownBackend(LookupError):
    """No backend by that name; the message lists what is known."""


def known_names() -> list:
    names = set(BUILTIN)
    names.update(ep.name for ep in entry_points(group=ENTRY_POINT_GROUP))
    return sorted(names)


def resolve(spec: str):
    """The backend class for a name or `module:Class` spec."""
    if ":" in spec:
        module_name, _, attr = spec.partition(":")
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            raise UnknownBackend(f"backend {spec!r}: cannot import {module_name!r} ({exc})") from None
        try:
            return getattr(module, attr)
        except AttributeError:
            raise UnknownBackend(f"backend {spec!r}: {module_name!r} has no {attr!r}") from None
    if spec in BUILTIN:
        return resolve(BUILTIN[spec])
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == spec:
            return ep.load()
    raise UnknownBackend(f"unknown backend {spec!r} (known: {', '.join(known_names())}; "
                         f"or give package.module:ClassName)")


def create(spec: str, **options):
    """Instantiate a backend; options (e.g. driver='softpipe') go to its constructor."""
    cls = resolve(spec)
    return cls(**options)
