"""`conformance backends`: start each known backend (and each of its drivers) in a worker and
report what it says about itself, or why it cannot start here.

Going through the same worker as a run means this shows exactly what a run would get.
"""
from __future__ import annotations

from backends import registry
from conformance.runner import takes_driver
from conformance.worker import BackendWorker, WorkerUnavailable


def describe_all() -> list:
    entries = []
    for name in registry.known_names():
        try:
            cls = registry.resolve(name)
        except Exception as exc:  # noqa: BLE001 - a broken plugin is listed, not fatal
            entries.append({"backend": name, "driver": "-", "available": False, "reason": str(exc)})
            continue
        drivers = getattr(cls, "DRIVERS", ("auto",)) if takes_driver(cls) else (None,)
        for driver in drivers:
            options = {"driver": driver} if driver is not None else {}
            worker = BackendWorker(name, options)
            try:
                hello = worker.start()
            except WorkerUnavailable as exc:
                entries.append({"backend": name, "driver": driver or name, "available": False, "reason": str(exc)})
                continue
            finally:
                worker.close()
            detected = hello.describe.get("driver", driver or name)
            entries.append({"backend": hello.name, "available": True, **hello.describe,
                            "driver": f"auto → {detected}" if driver == "auto" else detected,
                            "precision": hello.precision, "capabilities": sorted(hello.capabilities)})
    return entries
