"""`conformance run`: every selected feature against every backend column, recorded as it goes.

A column is one backend with one driver (moderngl/llvmpipe, moderngl/softpipe, numba/numba).
Each column lives in its own worker process; the reference runs here. Every example is
appended to results.jsonl before the next one starts; summary.json is derived from it.
"""
from __future__ import annotations

import datetime as _dt
import platform
import shlex
import shutil
import socket
import sys
import textwrap
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from backends import registry
from conformance.harness import artefacts, cases
from conformance.harness.evaluate import Evaluator, Example, ReferenceCache
from conformance.harness.search import SearchConfig, run_directed, run_search
from conformance.harness.worker import DEFAULT_TIMEOUT_S, BackendWorker, WorkerUnavailable
from conformance.results import coverage, schema
from conformance.results.cases import SEARCH

DEPENDENCIES = ("numpy", "jax", "jaxlib", "numba", "moderngl", "hypothesis", "scikit-image", "pillow")


@dataclass
class RunConfig:
    backends: list
    features: list
    out: Path
    drivers: list | None = None         # None: each driver-taking backend's own choice (auto)
    examples: int = 25
    seed: int = 0
    size: int = 64
    timeout_s: float = DEFAULT_TIMEOUT_S
    memory_limit_mb: int | None = None
    shrink: bool = True
    progress: bool = True
    expectations: object = None
    retries: int = 0
    shard: tuple = (1, 1)
    skip_unavailable: bool = False      # a column that cannot start is a skip, not a red run
    cases: list | None = None           # --cases patterns over FEATURE/CASE; None runs every case
    profiles: tuple = ("exact",)        # judging profiles (conformance.profiles), the primary first
    argv: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """What `--resume` needs to continue this run exactly."""
        return {"backends": list(self.backends), "drivers": self.drivers,
                "features": [f.id for f in self.features], "examples": self.examples, "seed": self.seed,
                "size": self.size, "timeout_s": self.timeout_s, "memory_limit_mb": self.memory_limit_mb,
                "shrink": self.shrink, "retries": self.retries, "shard": list(self.shard),
                "skip_unavailable": self.skip_unavailable, "cases": self.cases,
                "profiles": list(self.profiles)}


@dataclass
class Column:
    """One backend × driver under test, with its worker."""
    spec: str
    driver: str
    takes_driver: bool
    worker: BackendWorker | None = None
    unavailable: str = ""

    @property
    def backend(self) -> str:
        return self.worker.hello.name if self.worker and self.worker.hello else self.spec

    @property
    def folder(self) -> str | None:
        """Where a `module:Class` backend's module was found (recorded so a replay finds it too)."""
        return registry.module_folder(self.spec)

    def options(self) -> dict:
        """Constructor options for this column's backend."""
        return {"driver": self.driver} if self.takes_driver else {}

    def replay_command(self, scene_path) -> str:
        """The command that replays one scene on this column, from any folder."""
        return " ".join(["conformance replay", shlex.quote(str(Path(scene_path).resolve())),
                         "--backend", shlex.quote(self.spec)]
                        + (["--driver", shlex.quote(self.driver)] if self.takes_driver else []))

    @property
    def driver_name(self) -> str:
        if self.worker and self.worker.hello:
            return str(self.worker.hello.describe.get("driver") or self.driver)
        return self.driver if self.takes_driver else self.spec


def make_columns(backend_classes: dict, drivers: list | None = None) -> list:
    """Backends that take a driver get one column per driver; the others get one column.

    drivers: the names the user gave (None: each backend's own choice, `auto`). Raises
    registry.UnknownDriver for a name a backend does not know, or for names other than `auto`
    given when no selected backend takes a driver (`--backend numba,moderngl --driver llvmpipe`
    is fine: the driver is moderngl's; `--driver auto` asks every backend for its own choice).
    """
    drivers = [registry.AUTO] if drivers is None else list(drivers)
    if drivers != [registry.AUTO] and not any(registry.takes_driver(cls) for cls in backend_classes.values()):
        raise registry.UnknownDriver(f"--driver {','.join(drivers)}: {', '.join(backend_classes)} "
                                     f"take{'s' if len(backend_classes) == 1 else ''} no driver")
    columns = []
    for spec, cls in backend_classes.items():
        if registry.takes_driver(cls):
            for driver in drivers:
                registry.check_driver(spec, cls, driver)
            columns.extend(Column(spec, d, True) for d in drivers)
        else:
            columns.append(Column(spec, spec, False))
    return columns


def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in ("pipeline-conformance",) + DEPENDENCIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


class Recorder:
    """Turns judged examples into records, scene files and pictures.

    Pictures are written for every example that does not pass, and for an example that is the
    worst of its cell so far by the judge's score, by SSIM or by ambiguous fraction (strictly
    worse than every earlier one). So the cell's worst-score, worst-SSIM and most-ambiguous
    examples always have pictures — the first of them on a tie, which is the one the summary
    names (conformance.results.schema.summarize_row) — with nothing held in memory beyond three numbers
    per cell, and every record complete when it is appended.
    """

    def __init__(self, cfg: RunConfig, writer: schema.ResultsWriter):
        self.cfg = cfg
        self.writer = writer
        self.worst_so_far: dict = {}     # (feature, spec, driver) -> {"score", "ssim", "ambiguous"}
        self.cell: list = []
        self.progress = None             # the run's Progress, told of every example recorded

    def _is_worst_so_far(self, key, example: Example) -> bool:
        """Whether the example beats its cell's worst so far on any of the three measures."""
        if example.expectation is None:
            return False
        seen = self.worst_so_far.setdefault(key, {})
        ssim, ambiguous = example.metrics.get("ssim"), example.metrics.get("ambiguous_fraction")
        beats = []
        if example.status == "pass":
            beats.append(("score", example.score, example.score > seen.get("score", -1.0)))
        if ssim is not None:
            beats.append(("ssim", ssim, ssim < seen.get("ssim", float("inf"))))
        if ambiguous is not None:
            beats.append(("ambiguous", ambiguous, ambiguous > seen.get("ambiguous", -1.0)))
        for name, value, better in beats:
            if better:
                seen[name] = value
        return any(better for _, _, better in beats)

    def __call__(self, column: Column, feature, example: Example, phase: str, name: str):
        scene = example.scene
        sub = f"{feature.id}/{column.backend}-{column.driver_name}"
        stem = scene.content_hash()[:16]
        meta = dict(scene.meta, feature=feature.id, backend=column.spec, driver=column.driver_name,
                    status=example.status, phase=phase, name=name)
        if column.takes_driver:
            meta["requested_driver"] = column.driver
        if column.folder:
            meta["backend_folder"] = column.folder
        scene_path = artefacts.write_scene(self.cfg.out, sub, scene.replace(meta=meta), stem)
        paths = {"scene": scene_path}
        key = (feature.id, column.spec, column.driver_name)
        worst_so_far = self._is_worst_so_far(key, example)
        wants_images = example.status not in ("pass", "unsupported") or worst_so_far
        zoom = None
        if wants_images and example.expectation is not None:
            paths.update(artefacts.write_images(self.cfg.out, sub, stem, example.expectation, example.frame,
                                                example.verdict))
            h, w = example.expectation.color.shape[:2]
            zoom = artefacts.zoom_box(example.verdict, w, h) if "reference_zoom" in paths else None
        sections = artefacts.debug_sections(example.frame)
        if sections and example.status not in ("pass", "unsupported"):
            paths["debug"] = artefacts.write_debug(self.cfg.out, sub, stem, sections)
        replay = column.replay_command(Path(self.cfg.out) / scene_path)
        record = {
            "feature": feature.id, "backend": column.backend, "driver": column.driver_name,
            "scene_hash": scene.content_hash(), "seed": self.cfg.seed, "phase": phase, "name": name,
            "case": name if phase == "directed" else SEARCH,
            "status": example.status, "reason": example.reason, "score": example.score,
            "triangles": scene.triangle_count(), "metrics": example.metrics,
            "artefacts": paths, "replay": replay, "timings": example.timings, "time": _now(),
            "cell": self.cell,
            "profiles": example.profiles or {p: {"status": example.status, "reason": example.reason}
                                             for p in self.cfg.profiles},
        }
        if phase == "generated":
            record["params"] = coverage.parameters(scene)     # the feature page's coverage table
        if zoom:
            record["zoom"] = zoom
        if example.traceback:
            record["traceback"] = example.traceback
        self.writer.append(record)
        if self.progress is not None:
            self.progress.example()


def duration(seconds: float) -> str:
    """'42 s', '3m05s', '1h02m': a time a person reads at a glance."""
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"


class Progress:
    """What a person watching a run needs (on stderr): the cell running now, its examples so far,
    the time spent and an estimate of what is left (from the cells done). On a terminal one line
    is rewritten as examples come in; elsewhere (CI logs) a line when a cell starts and a heartbeat
    every HEARTBEAT_S of a long cell."""

    HEARTBEAT_S = 30.0
    REFRESH_S = 0.2

    def __init__(self, total: int, enabled: bool, stream=None, clock=time.monotonic):
        self.total, self.done, self.enabled = total, 0, enabled
        self.stream = stream or sys.stderr
        self.tty = enabled and self.stream.isatty()
        self.clock = clock
        self.started = self.shown = clock()
        self.label, self.examples, self.all_examples = "", 0, 0

    def begin(self, label: str):
        """A cell starts: it is what the line names until the next one."""
        self.label, self.examples = label, 0
        self._show(force=True)

    def example(self, count: int = 1):
        self.examples += count
        self.all_examples += count
        self._show()

    def step(self):
        """A cell finished."""
        self.done += 1
        if self.done == self.total:
            self.label, self.examples = "done", self.all_examples      # the run's examples, all cells
        self._show(force=self.tty or self.done == self.total)

    def update(self, done: int, examples: int, label: str):
        """The whole state at once (`--jobs`: the parent's view of its shards)."""
        changed = (done, label) != (self.done, self.label)
        self.done, self.label, self.examples = done, label, examples
        self._show(force=changed)

    def line(self) -> str:
        elapsed = self.clock() - self.started
        width = 24
        filled = int(width * self.done / max(1, self.total))
        text = (f"[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} cells · {self.label}"
                f" · {self.examples} example{'s' if self.examples != 1 else ''} · {duration(elapsed)} elapsed")
        if 0 < self.done < self.total:
            text += f" · ~{duration(elapsed / self.done * (self.total - self.done))} left"
        return text

    def _show(self, force: bool = False):
        if not self.enabled:
            return
        now = self.clock()
        due = self.REFRESH_S if self.tty else self.HEARTBEAT_S
        if not force and now - self.shown < due:
            return
        self.shown = now
        if self.tty:
            self.stream.write("\r" + self.line()[:160].ljust(160) + ("\n" if self.done == self.total else ""))
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()


def start_columns(columns: list, cfg: RunConfig):
    for column in columns:
        column.worker = BackendWorker(column.spec, column.options(), timeout_s=cfg.timeout_s,
                                      memory_limit_mb=cfg.memory_limit_mb)
        try:
            column.worker.start()
        except WorkerUnavailable as exc:
            column.unavailable = str(exc)


def cells(features: list, columns: list, shard: tuple = (1, 1)) -> list:
    """The work of a run, feature × column in catalogue order; shard (I, N) keeps every Nth."""
    index, count = shard
    every = [(f, c) for f in features for c in columns]
    return [cell for k, cell in enumerate(every) if k % count == index - 1]


def cell_key(feature, column: Column) -> list:
    return [feature.id, column.spec, column.driver]


def run(cfg: RunConfig, backend_classes: dict, resume: bool = False) -> dict:
    """Run every cell not already done; returns the summary (also written to summary.json).

    With resume, cells recorded as done in cells.jsonl are kept; the records of a cell that
    was cut off are dropped and the cell runs again from its start, with the same seed, so
    the result equals an uninterrupted run.
    """
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.time()
    columns = make_columns(backend_classes, cfg.drivers)
    todo = cells(cfg.features, columns, cfg.shard)
    done = schema.read_done_cells(out) if resume else set()
    if resume:
        keep = {tuple(k) for k in done}
        schema.drop_records(out, lambda r: tuple(r.get("cell", ())) not in keep)
    pending = [(f, c) for f, c in todo if tuple(cell_key(f, c)) not in done]
    start_columns([c for c in columns if any(c is pc for _, pc in pending)], cfg)
    run_info = schema.read_run(out) if resume else {}
    run_info.update({
        "started": run_info.get("started", _now()), "argv": cfg.argv, "seed": cfg.seed,
        "examples": cfg.examples, "size": cfg.size, "timeout_s": cfg.timeout_s,
        "features": [f.id for f in cfg.features], "host": socket.gethostname(),
        "platform": platform.platform(), "versions": versions(), "config": cfg.to_dict(),
        "shard": list(cfg.shard), "profiles": list(cfg.profiles),
    })
    known = {(c["spec"], c["requested_driver"]): c for c in run_info.get("columns", [])}
    run_info["columns"] = [_column_info(c, known.get((c.spec, c.driver))) for c in columns]
    schema.write_json_atomic(out / schema.RUN, run_info)
    writer = schema.ResultsWriter(out)
    recorder = Recorder(cfg, writer)
    references = ReferenceCache()
    progress = Progress(len(pending), cfg.progress)
    recorder.progress = progress
    try:
        for feature, column in pending:
            recorder.cell = cell_key(feature, column)
            progress.begin(f"{feature.id} on {column.backend}/{column.driver_name}")
            _run_cell(cfg, feature, column, recorder, references)
            schema.mark_cell_done(out, recorder.cell)
            progress.step()
    finally:
        writer.close()
        for column in columns:
            if column.worker:
                column.worker.close()
    run_info = schema.read_run(out)
    run_info["finished"] = _now()
    run_info["duration_s"] = round(time.time() - started, 3)
    run_info["reference"] = reference_info()
    schema.write_json_atomic(out / schema.RUN, run_info)
    return finish(out, cfg.expectations)


def _column_info(column: Column, previous: dict | None) -> dict:
    """A column's identity for run.json; a resumed run keeps what an earlier start learned."""
    hello = column.worker.hello if column.worker and column.worker.hello else None
    if hello is None and previous:
        return previous
    info = {"backend": column.backend, "driver": column.driver_name, "spec": column.spec,
            "requested_driver": column.driver,
            "describe": hello.describe if hello else {}, "precision": hello.precision if hello else {},
            "unavailable": column.unavailable}
    if column.folder:
        info["backend_folder"] = column.folder
    return info


def finish(out: Path, expectations=None) -> dict:
    """summary.json and the reports, from what results.jsonl holds."""
    import reports
    run_info = schema.read_run(out)
    summary = schema.summarize(schema.read_records(out), run_info, expectations)
    schema.write_json_atomic(out / schema.SUMMARY, summary)
    reports.write_all(out, expectations=expectations)
    return summary


def reference_info() -> dict:
    import reference
    return {"compilations": reference.compilation_count()}


def _run_cell(cfg: RunConfig, feature, column: Column, recorder: Recorder, references: ReferenceCache):
    def record(example, phase, name):
        recorder(column, feature, example, phase, name)

    only = cases.wanted(feature, cases.select([feature], cfg.cases, cfg.size, strict=False) if cfg.cases else None)
    directed = feature.directed(cfg.size)
    # a cell that cannot run says so once, on its first selected case (the search case shows the
    # first directed scene, as a cell's placeholder always has)
    first = [(n, s) for n, s in directed if only is None or n in only][:1] or [(SEARCH, directed[0][1])]
    if column.unavailable:
        for name, scene in first:
            record(Example(scene, "skip", reason=f"backend unavailable: {column.unavailable}"), "directed", name)
        return
    if feature.id not in column.worker.hello.capabilities:
        why = getattr(column.worker.hello, "unsupported", {}).get(feature.id)
        for name, scene in first:
            record(Example(scene, "unsupported", reason=f"{column.backend} does not declare {feature.id}"
                           + (f": {why}" if why else "")), "directed", name)
        return
    judging = [(p, feature.policy_for(p)) for p in cfg.profiles]
    evaluate = Evaluator(column.worker, judging[0][1], references, retries=cfg.retries, judging=judging,
                         feature_id=feature.id)
    run_directed(feature, cfg.size, evaluate, record, only)
    if cfg.examples > 0 and (only is None or SEARCH in only):
        database = Path(cfg.out) / "hypothesis" / feature.id / f"{column.backend}-{column.driver_name}"
        if database.exists():
            shutil.rmtree(database)     # a cell starts from nothing, so a resumed cell replays identically
        run_search(feature, SearchConfig(cfg.examples, cfg.seed, cfg.size, database, cfg.shrink),
                   evaluate, record)


TABLE_WIDTH = 100     # where the details below the table wrap


def format_table(summary: dict) -> str:
    """What a run prints at the end: the per-feature table, what its columns count, then every
    unexpected row in full (why, its minimal scene, the command that replays it)."""
    header = ("feature", "backend/driver", "status", "examples", "worst ssim", "worst bad px", "ambiguous")
    several = any(len(r.get("profiles") or {}) > 1 for r in summary["rows"])
    if several:
        header += ("per profile",)
    rows = []
    for r in summary["rows"]:
        w = schema.shown_worst(r)
        high = r.get("high_ambiguity_examples") or 0
        rows.append((r["feature"], f"{r['backend']}/{r['driver']}", r["status"], str(r["examples"]),
                     f"{w['ssim']:.4f}" if "ssim" in w else "-",
                     str(int(w["bad_pixels"])) if "bad_pixels" in w else "-",
                     (f"{100 * w['ambiguous_fraction']:.0f}%" + (f" ◐{high}" if high else ""))
                     if "ambiguous_fraction" in w else "-")
                    + ((" · ".join(f"{p} {v['status']}" for p, v in (r.get("profiles") or {}).items()),)
                       if several else ()))
    widths = [max(len(x[i]) for x in rows + [header]) for i in range(len(header))]
    lines = ["  ".join(h.ljust(wd) for h, wd in zip(header, widths)).rstrip(),
             "  ".join("-" * wd for wd in widths)]
    lines += ["  ".join(c.ljust(wd) for c, wd in zip(row, widths)).rstrip() for row in rows]
    details = _unexpected_details(summary)
    lines.append("examples = the feature's directed cases + generated scenes (+ the shrunk one on a failure)")
    if several:
        lines.append("per profile = the verdict under each --profile on the same renders; status is the first one's")
    lines.append("worst ssim, worst bad px = the row's worst example"
                 + ("; below: each unexpected row's minimal scene" if details else ""))
    if any(r.get("high_ambiguity_examples") for r in summary["rows"]):
        lines.append(f"ambiguous = the largest share of ambiguous pixels in an example; ◐N = N examples over "
                     f"{100 * summary.get('ambiguous_high', schema.AMBIGUOUS_HIGH):.0f}%, which tested little")
    for col, t in summary["totals"].items():
        pct = f"{100 * t['conformance']:.0f}%" if t["conformance"] is not None else "n/a"
        lines.append(f"{col}: {t['passed']}/{t['judged']} features conform ({pct})"
                     + (f"; per profile {_profile_totals(summary, col)}" if several else ""))
    return "\n".join(lines + details)


def _profile_totals(summary: dict, column: str) -> str:
    """'exact 15/17, gl 16/17': a column's conforming rows under each profile (raw verdicts)."""
    counts: dict = {}
    for r in summary["rows"]:
        if f"{r['backend']}/{r['driver']}" != column:
            continue
        for name, verdict in (r.get("profiles") or {}).items():
            ok, judged = counts.get(name, (0, 0))
            judged_now = verdict["status"] not in schema.NEUTRAL
            counts[name] = (ok + (judged_now and verdict["status"] in schema.CONFORMING), judged + judged_now)
    return ", ".join(f"{name} {ok}/{judged}" for name, (ok, judged) in counts.items())


def _unexpected_details(summary: dict) -> list:
    wrap = lambda label, text: textwrap.wrap(f"{label}: {text}", TABLE_WIDTH, initial_indent="  ",
                                             subsequent_indent="    ", break_on_hyphens=False)
    bad = [r for r in summary["rows"] if r["status"] in schema.UNEXPECTED]
    lines = [f"\nunexpected ({len(bad)}):"] if bad else []
    for r in bad:
        counts = ", ".join(f"{n} {s}" for s, n in sorted((r.get("counts") or {}).items()))
        lines.append(f"{r['feature']} on {r['backend']}/{r['driver']}: {r['status']} ({counts})")
        if r.get("actual_status") and r.get("expectation_reason"):
            lines += wrap(f"expected {r.get('expected')}", r["expectation_reason"])
        failing = [c["name"] for c in summary.get("cases", []) if (c["feature"], c["backend"], c["driver"]) ==
                   (r["feature"], r["backend"], r["driver"]) and c["status"] in schema.UNEXPECTED]
        if failing:
            lines += wrap("unexpected cases", ", ".join(failing))
        label = "minimal scene" if r.get("minimal_scene") else "worst example"
        if r.get("reason"):
            lines += wrap(label, r["reason"])
        for name, verdict in list((r.get("profiles") or {}).items())[1:]:   # a failing other profile's rule
            if verdict.get("status") == "fail" and "[gl rule:" in (verdict.get("reason") or ""):
                lines += wrap(f"under {name}", verdict["reason"])
        if r.get("replay"):
            lines.append(f"  replay: {r['replay']}")      # one line, to copy whole
    for column in summary.get("unavailable") or []:
        state = "skipped (--skip-unavailable)" if summary.get("skip_unavailable") else "unexpected"
        lines.append(f"{column['column']}: could not start, {state}")
        lines += wrap("why", column["reason"])
    return lines
