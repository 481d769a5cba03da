"""Finding a backend by name: built-ins, `package.module:ClassName`, or the entry-point group.

A user's renderer plugs in without touching this repository: either name its class on
the command line or declare an entry point in group `conformance.backends`. A
`module:Class` spec is imported with the current folder first on `sys.path`, as
`python -m` does, so a plugin runs from its own folder without PYTHONPATH; workers and
replays are given the folder the module was found in (`module_folder`).

A backend that takes a `driver` constructor argument declares the names it knows in a
class attribute `DRIVERS`; `auto` (the backend's own choice, the default) is always known.
"""
from __future__ import annotations

import importlib
import inspect
import os
import sys
from importlib.metadata import entry_points
from pathlib import Path

BUILTIN = {
    "numba": "backends.numba_backend:NumbaBackend",
    "moderngl": "backends.moderngl_backend:ModernglBackend",
    "glfixed": "backends.glfixed_backend:GlfixedBackend",
}
ENTRY_POINT_GROUP = "conformance.backends"
AUTO = "auto"


class UnknownBackend(LookupError):
    """No backend by that name; the message lists what is known."""


class UnknownDriver(LookupError):
    """A driver name the backend does not know, or a driver for a backend that takes none."""


def known_names() -> list:
    names = set(BUILTIN)
    names.update(ep.name for ep in entry_points(group=ENTRY_POINT_GROUP))
    return sorted(names)


def _search_first(folders) -> None:
    """Put the folders (the current one first) at the front of sys.path, once each."""
    for folder in reversed([os.getcwd(), *folders]):
        folder = os.path.abspath(folder)
        if folder in sys.path:
            sys.path.remove(folder)
        sys.path.insert(0, folder)


def resolve(spec: str, folders=()):
    """The backend class for a name or `module:Class` spec.

    folders: where else to look for a `module:Class` spec's module, after the current folder
    (a worker gets the folder its parent found the module in; a replay the recorded one).
    """
    if ":" in spec:
        module_name, _, attr = spec.partition(":")
        if module_name not in sys.modules:
            _search_first(folders)
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            raise UnknownBackend(f"backend {spec!r}: cannot import {module_name!r} ({exc})") from None
        try:
            found = getattr(module, attr)
        except AttributeError:
            raise UnknownBackend(f"backend {spec!r}: {module_name!r} has no {attr!r}") from None
        return _backend_class(spec, found)
    if spec in BUILTIN:
        return resolve(BUILTIN[spec])
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == spec:
            return ep.load()
    raise UnknownBackend(f"unknown backend {spec!r} (known: {', '.join(known_names())}; "
                         f"or give package.module:ClassName)")


def _backend_class(spec: str, found):
    """`found` when it is a class, else UnknownBackend (a usage error), so `--backend os:path` is
    refused before a worker starts; what the class then does is the backend's result."""
    if not inspect.isclass(found):
        raise UnknownBackend(f"backend {spec!r}: {spec.partition(':')[2]!r} is a {type(found).__name__}, "
                             f"not a backend class (docs/backends.md)")
    return found


def module_folder(spec: str) -> str | None:
    """The sys.path folder a resolved `module:Class` spec's module was imported from, or None."""
    if ":" not in spec:
        return None
    module_name = spec.partition(":")[0]
    module = sys.modules.get(module_name)
    path = getattr(module, "__file__", None)
    if not path:
        return None
    root = Path(path).resolve().parent
    if Path(path).name == "__init__.py":
        root = root.parent
    for _ in range(module_name.count(".")):
        root = root.parent
    return str(root)


def takes_driver(backend_class) -> bool:
    try:
        return "driver" in inspect.signature(backend_class).parameters
    except (TypeError, ValueError):
        return False


def known_drivers(backend_class) -> tuple | None:
    """The driver names a driver-taking backend knows (its DRIVERS, with `auto`), or None when it
    declares none (then any name is passed on and the backend decides)."""
    declared = getattr(backend_class, "DRIVERS", None)
    if declared is None:
        return None
    names = tuple(declared)
    return names if AUTO in names else names + (AUTO,)


def check_driver(spec: str, backend_class, driver: str) -> None:
    """Raise UnknownDriver when a driver-taking backend does not know `driver`."""
    known = known_drivers(backend_class)
    if known is not None and driver not in known:
        raise UnknownDriver(f"unknown driver {driver!r} for {spec} (known: {', '.join(known)})")


def create(spec: str, folders=(), **options):
    """Instantiate a backend; options (e.g. driver='softpipe') go to its constructor."""
    cls = resolve(spec, folders)
    return cls(**options)
