"""The crash boundary: each backend renders in its own worker process.

A driver under test may segfault, abort, hang or exhaust memory; none of that may take
the suite down. The worker is a fresh (spawned) process, so per-driver environment such
as GALLIUM_DRIVER is set before any GL library loads. When it dies or overruns its time
limit the caller gets a `crash` or `timeout` outcome, and the next render starts a new
worker.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time
import traceback
from dataclasses import dataclass, field

from backends import registry
from backends.base import BackendUnavailable, Unsupported

DEFAULT_TIMEOUT_S = 60.0
START_TIMEOUT_S = 180.0     # first start compiles numba kernels / loads a GL driver
TRACEBACK_CHARS = 6000      # the end of a backend's traceback (where it raised) is kept


@dataclass
class Hello:
    """What a worker says once its backend exists."""
    name: str
    describe: dict
    capabilities: frozenset
    precision: dict
    unsupported: dict = field(default_factory=dict)   # feature id -> why (a backend's UNSUPPORTED)


@dataclass
class RenderOutcome:
    """Result of one render request.

    kind: 'ok' (frame set), 'unsupported', 'error' (the backend raised), 'crash' (the
    process died: `detail` names the signal or exit code), 'timeout'.
    """
    kind: str
    frame: object = None
    detail: str = ""
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)


class WorkerUnavailable(RuntimeError):
    """The backend could not be created in its worker (message says why)."""


def _memory_limit(limit_mb):
    if limit_mb:
        import resource
        size = int(limit_mb) * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (size, size))


def _worker_main(conn, spec, options, memory_limit_mb, folders=()):
    """Body of the worker process: create the backend, then render scenes until told to stop."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # the parent decides when we stop
    try:
        _memory_limit(memory_limit_mb)
        from conformance.contract.scene import Scene
        backend = registry.create(spec, folders, **options)
        conn.send(("hello", Hello(name=getattr(backend, "name", spec), describe=dict(backend.describe()),
                                  capabilities=frozenset(backend.capabilities()),
                                  precision=backend.precision().to_dict(),
                                  unsupported=dict(getattr(backend, "UNSUPPORTED", {})))))
    except BaseException as exc:  # noqa: BLE001 - everything must reach the parent as a message
        if isinstance(exc, (BackendUnavailable, registry.UnknownBackend)):
            conn.send(("unavailable", str(exc)))
        else:
            conn.send(("start-error", f"{type(exc).__name__}: {exc}"))
        return
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            break
        if msg is None:
            break
        scene_json = msg
        t0 = time.perf_counter()
        try:
            frame = backend.render(Scene.from_json(scene_json))
            conn.send(("ok", frame, time.perf_counter() - t0))
        except Unsupported as exc:
            conn.send(("unsupported", str(exc), time.perf_counter() - t0))
        except MemoryError:
            conn.send(("crash", "out of memory in the backend", time.perf_counter() - t0))
        except BaseException as exc:  # noqa: BLE001
            conn.send(("error", f"{type(exc).__name__}: {exc}\n{traceback.format_exc()[-TRACEBACK_CHARS:]}",
                       time.perf_counter() - t0))
    try:
        backend.close()
    except Exception:  # noqa: BLE001 - closing a broken driver must not hide the results
        pass


def _describe_exit(code):
    if code is None:
        return "worker vanished"
    if code < 0:
        try:
            return f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"worker exited with status {code}"


class BackendWorker:
    """A backend living in a child process; `render` never raises for backend failures."""

    def __init__(self, spec: str, options: dict | None = None, *, timeout_s: float = DEFAULT_TIMEOUT_S,
                 memory_limit_mb: int | None = None, folders=()):
        """folders: where else a `module:Class` spec's module may be (a replay's recorded folder);
        the child also searches this process's current folder and wherever this process found it."""
        self.spec = spec
        self.options = dict(options or {})
        self.folders = [os.getcwd(), *folders] + [f for f in (registry.module_folder(spec),) if f]
        self.timeout_s = timeout_s
        self.memory_limit_mb = memory_limit_mb
        self.hello: Hello | None = None
        self.restarts = 0
        self._proc = None
        self._conn = None

    # ---------------------------------------------------------------- lifecycle

    def start(self) -> Hello:
        """Start (or restart) the worker; raises WorkerUnavailable if the backend can't exist here."""
        self._stop_process()
        ctx = mp.get_context("spawn")
        parent, child = ctx.Pipe()
        proc = ctx.Process(target=_worker_main, args=(child, self.spec, self.options, self.memory_limit_mb, self.folders),
                           daemon=True, name=f"conformance-worker-{self.spec}")
        proc.start()
        child.close()
        self._proc, self._conn = proc, parent
        if not parent.poll(START_TIMEOUT_S):
            self._stop_process()
            raise WorkerUnavailable(f"backend {self.spec!r} did not start within {START_TIMEOUT_S:.0f} s")
        try:
            kind, payload = parent.recv()
        except EOFError:
            proc.join(5)
            code = proc.exitcode
            self._stop_process()
            raise WorkerUnavailable(f"backend {self.spec!r} died while starting ({_describe_exit(code)})") from None
        if kind != "hello":
            self._stop_process()
            raise WorkerUnavailable(payload)
        if self.hello is not None:
            self.restarts += 1
        self.hello = payload
        return payload

    def close(self):
        if self._conn is not None and self._proc is not None and self._proc.is_alive():
            try:
                self._conn.send(None)
                self._proc.join(5)
            except (BrokenPipeError, OSError):
                pass
        self._stop_process()

    def _stop_process(self):
        proc, conn = self._proc, self._conn
        self._proc = self._conn = None
        if conn is not None:
            conn.close()
        if proc is not None:
            if proc.is_alive():
                proc.kill()
            proc.join(5)

    def pid(self):
        return self._proc.pid if self._proc is not None else None

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.close()

    # ---------------------------------------------------------------- rendering

    def render(self, scene) -> RenderOutcome:
        """Render one scene; a dead or hung worker becomes a crash/timeout outcome, then restarts."""
        if self._proc is not None and not self._proc.is_alive():
            # The driver died while idle: a crash all the same; it is reported on the example
            # that found it, and the next example gets a fresh worker.
            code = self._proc.exitcode
            self._stop_process()
            return RenderOutcome("crash", detail=f"worker died before this example ({_describe_exit(code)})")
        if self._proc is None:
            try:
                self.start()
            except WorkerUnavailable as exc:
                return RenderOutcome("crash", detail=f"worker could not restart: {exc}")
        t0 = time.perf_counter()
        try:
            self._conn.send(scene.to_json(indent=None))
        except (BrokenPipeError, OSError):
            return self._crashed(t0)
        if not self._conn.poll(self.timeout_s):
            self._stop_process()
            return RenderOutcome("timeout", detail=f"no answer within {self.timeout_s:g} s",
                                 seconds=time.perf_counter() - t0)
        try:
            kind, payload, seconds = self._conn.recv()
        except (EOFError, OSError):
            return self._crashed(t0)
        if kind == "ok":
            return RenderOutcome("ok", frame=payload, seconds=seconds)
        if kind == "crash":
            self._stop_process()
        return RenderOutcome(kind, detail=payload, seconds=seconds)

    def _crashed(self, t0) -> RenderOutcome:
        proc = self._proc
        code = None
        if proc is not None:
            proc.join(5)
            code = proc.exitcode
        self._stop_process()
        return RenderOutcome("crash", detail=_describe_exit(code), seconds=time.perf_counter() - t0)

