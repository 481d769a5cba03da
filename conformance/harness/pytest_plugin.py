"""pytest plugin: conformance features as property-based tests in a renderer's own CI.

Installed with this package (entry point `pytest11: conformance`); inert until
`--conformance-backend` is given. Then the session collects one more collector,
`conformance`, holding one test per feature × backend column (node ids such as
`conformance::raster.coverage[numba]`, `conformance::depth.test[moderngl/llvmpipe]`), so
pytest's count, `-k`, `--lf`, `-x` and `--junitxml` (classname `conformance`) work as usual.
Each test is driven by the feature's directed cases and hypothesis strategy and judged
exactly as `conformance run` judges; a failure shows the minimal scene and its replay
command. A bad backend, driver or feature is a collection error. Works with pytest-xdist
(each worker process owns its backend workers).
"""
from __future__ import annotations

from pathlib import Path

import pytest

from conformance.harness import artefacts
from conformance.harness.evaluate import Evaluator, ReferenceCache
from conformance.harness.search import SearchConfig, run_directed, run_search
from conformance.harness.worker import BackendWorker, WorkerUnavailable
from conformance.results.cases import SEARCH
from conformance.results.schema import UNEXPECTED, summarize_row

OPTION_DEFAULTS = {"features": "core", "examples": 10, "seed": 0, "size": 32, "out": ".conformance-pytest"}


def pytest_addoption(parser):
    group = parser.getgroup("conformance", "graphics pipeline conformance")
    group.addoption("--conformance-backend", default=None,
                    help="backend name(s) or package.module:Class to test (enables the plugin)")
    group.addoption("--conformance-driver", default=None,
                    help="driver(s), comma-separated, for the backends that take one (default: auto)")
    group.addoption("--conformance-features", default=OPTION_DEFAULTS["features"],
                    help="feature ids, patterns (depth.*) or families (core)")
    group.addoption("--conformance-examples", type=int, default=OPTION_DEFAULTS["examples"],
                    help="generated examples per feature")
    group.addoption("--conformance-seed", type=int, default=OPTION_DEFAULTS["seed"])
    group.addoption("--conformance-size", type=int, default=OPTION_DEFAULTS["size"], help="target size in pixels")
    group.addoption("--conformance-out", default=OPTION_DEFAULTS["out"],
                    help="folder for minimal failing scenes and hypothesis's database")
    group.addoption("--conformance-cases", default=None, metavar="PATTERN[,PATTERN]",
                    help="only these cases: shell patterns over FEATURE/CASE ids (`conformance list --cases`)")
    group.addoption("--conformance-profile", default="exact", metavar="P[,P]",
                    help="judging profiles (exact, gl); the first decides the test's outcome")
    group.addoption("--conformance-expectations", default=None, metavar="FILE",
                    help="TOML baseline of known failures (docs/expectations.md): an expected failure is "
                    "an xfail, one that passes fails the test (update the baseline)")


def pytest_configure(config):
    config.addinivalue_line("markers", "conformance: a conformance feature × backend test (this plugin)")


class ConformanceFailure(Exception):
    """A feature failed on a backend; the message carries the minimal scene and replay command."""


class ConformanceUsageError(Exception):
    """A backend, driver or feature that does not exist: reported as this collector's error."""


@pytest.hookimpl(wrapper=True)
def pytest_make_collect_report(collector):
    """The session's collection gets the `conformance` collector beside the user's own tests."""
    report = yield
    if isinstance(collector, pytest.Session) and collector.config.getoption("conformance_backend") \
            and report.passed:
        report.result.append(ConformanceCollector.from_parent(collector, name="conformance", nodeid="conformance"))
    return report


def _columns(config):
    from backends import registry
    from conformance.harness.runner import make_columns
    specs = [s.strip() for s in config.getoption("conformance_backend").split(",") if s.strip()]
    driver_option = config.getoption("conformance_driver")
    drivers = None if driver_option is None else [d.strip() for d in driver_option.split(",") if d.strip()]
    try:
        classes = {spec: registry.resolve(spec) for spec in specs}
        return make_columns(classes, drivers)
    except (registry.UnknownBackend, registry.UnknownDriver) as exc:
        raise ConformanceUsageError(str(exc)) from None


def _settings(config, selected) -> dict:
    """--conformance-cases, -profile and -expectations, read once; a bad one is a collection error."""
    from conformance import profiles
    from conformance.harness import cases
    from conformance.results import expectations
    try:
        patterns = config.getoption("conformance_cases")
        chosen = (cases.select(selected, cases.parse(patterns), config.getoption("conformance_size"))
                  if patterns else None)
        path = config.getoption("conformance_expectations")
        return {"cases": chosen, "profiles": profiles.parse(config.getoption("conformance_profile")),
                "expectations": expectations.load(path) if path else None}
    except (cases.UnknownCase, profiles.UnknownProfile, expectations.ExpectationsError) as exc:
        raise ConformanceUsageError(str(exc)) from None


class ConformanceCollector(pytest.Collector):
    """One test per feature × backend column, in catalogue order."""

    def collect(self):
        from conformance import features
        try:
            selected = features.select(self.config.getoption("conformance_features"))
        except features.UnknownFeature as exc:
            raise ConformanceUsageError(str(exc)) from None
        settings = _settings(self.config, selected)
        _STATE["settings"] = settings
        selected = [f for f in selected if settings["cases"] is None or f.id in settings["cases"]]
        columns = _columns(self.config)
        for feature in selected:
            for column in columns:
                label = f"{column.spec}/{column.driver}" if column.takes_driver else column.spec
                name = f"{feature.id}[{label}]"
                # The id is given as text so pytest parses it as it parses its cache's ids (--lf).
                yield ConformanceItem.from_parent(self, name=name, nodeid=f"{self.nodeid}::{name}",
                                                  feature=feature, column=column)

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, ConformanceUsageError):
            return f"conformance: {excinfo.value}"
        return super().repr_failure(excinfo)


class _Workers:
    """One worker per backend column per pytest process (xdist workers each get their own)."""

    def __init__(self):
        self.workers = {}
        self.references = ReferenceCache()

    def get(self, column):
        key = (column.spec, column.driver)
        if key not in self.workers:
            worker = BackendWorker(column.spec, column.options())
            try:
                worker.start()
            except WorkerUnavailable as exc:
                worker = exc
            self.workers[key] = worker
        return self.workers[key]

    def close(self):
        for worker in self.workers.values():
            if isinstance(worker, BackendWorker):
                worker.close()


_STATE: dict = {}


def _state() -> _Workers:
    if "workers" not in _STATE:
        _STATE["workers"] = _Workers()
    return _STATE["workers"]


def pytest_sessionfinish(session, exitstatus):
    if "workers" in _STATE:
        _STATE.pop("workers").close()


def _folder_name(backend: str, driver: str) -> str:
    """A cell's folder as `conformance run` names it (`numba-numba`, `moderngl-llvmpipe`, `mine-fast`),
    from the backend's own name, never its `module:Class` spec."""
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in f"{backend}-{driver}")


def _record(feature_id: str, identity: tuple, example, phase: str, name: str) -> dict:
    """An example as results.jsonl holds it, with what the row and case summaries read."""
    return {"feature": feature_id, "backend": identity[0], "driver": identity[1], "status": example.status,
            "reason": example.reason, "phase": phase, "name": name,
            "case": name if phase == "directed" else SEARCH, "metrics": example.metrics,
            "scene_hash": example.scene.content_hash(), "score": example.score,
            "triangles": example.scene.triangle_count(), "artefacts": {},
            "profiles": example.profiles or {}}


def _row(records: list, expected) -> dict:
    """The cell's feature row (the bias verdict included), mapped by the expectations as a run maps it."""
    from conformance.results.cases import summarize_cases
    from conformance.results.expectations import apply_with_cases
    row = summarize_row(records)
    if expected is None:
        return row
    rows, _ = apply_with_cases([row], summarize_cases(records), expected)
    return rows[0]


class ConformanceItem(pytest.Item):
    def __init__(self, *, feature, column, **kwargs):
        super().__init__(**kwargs)
        self.feature = feature
        self.column = column
        self.add_marker(pytest.mark.conformance)

    def runtest(self):
        worker = _state().get(self.column)
        if isinstance(worker, WorkerUnavailable):
            pytest.skip(f"backend unavailable: {worker}")
        if self.feature.id not in worker.hello.capabilities:
            pytest.skip(f"{worker.hello.name} does not declare {self.feature.id}")
        settings = _STATE["settings"]
        expected = settings["expectations"]
        backend, driver = worker.hello.name, str(worker.hello.describe.get("driver") or self.column.driver_name)
        if expected is not None and expected.skips(self.feature.id, backend, driver):
            pytest.skip(f"expected skip: {expected.match(self.feature.id, backend, driver).reason}")
        folder = _folder_name(backend, backend if driver == self.column.spec else driver)   # no `module:Class`
        out = Path(self.config.getoption("conformance_out")) / self.feature.id / folder
        failures, records = self._evaluate(worker, settings, out, (backend, driver))
        row = _row(records, expected)
        status = row["status"]
        if status in ("expected-fail", "flake"):
            pytest.xfail(f"{status} (recorded {row.get('actual_status', status)}): {row.get('expectation_reason')}")
        if status == "unexpected-pass":
            raise ConformanceFailure(f"{self.feature.id} on {self.label}: unexpected pass: {expected.path} says it "
                                     f"fails ({row.get('expectation_reason')}); update the baseline")
        if status not in UNEXPECTED:
            return
        if failures:
            example, name = failures[-1]
            raise ConformanceFailure(self._message(example, name, out))
        raise ConformanceFailure(f"{self.feature.id} on {self.label}: {status}: {row['reason']}")   # the bias verdict

    @property
    def label(self) -> str:
        """The column as node ids and headers name it: `moderngl/llvmpipe`, `numba`."""
        return f"{self.column.spec}/{self.column.driver}" if self.column.takes_driver else self.column.spec

    def _evaluate(self, worker, settings, out, identity):
        """Run the cell's selected cases as `conformance run` does: (failures to show, records)."""
        cfg = self.config
        size, examples = cfg.getoption("conformance_size"), cfg.getoption("conformance_examples")
        judging = [(p, self.feature.policy_for(p)) for p in settings["profiles"]]
        evaluate = Evaluator(worker, judging[0][1], _state().references, judging=judging, feature_id=self.feature.id)
        only = None if settings["cases"] is None else settings["cases"].get(self.feature.id, set())
        failures, records = [], []

        def record(example, phase, name):
            if example.failing and phase in ("directed", "minimal"):
                failures.append((example, name))
            records.append(_record(self.feature.id, identity, example, phase, name))

        run_directed(self.feature, size, evaluate, record, only)
        if examples > 0 and (only is None or SEARCH in only):
            run_search(self.feature, SearchConfig(examples, cfg.getoption("conformance_seed"), size,
                                                  out / "hypothesis"), evaluate, record)
        return failures, records

    def _message(self, example, name, out):
        stem = example.scene.content_hash()[:16]
        worker = _state().get(self.column)
        meta = dict(example.scene.meta, feature=self.feature.id, backend=self.column.spec,
                    driver=str(worker.hello.describe.get("driver") or self.column.driver_name),
                    status=example.status, name=name)
        if self.column.takes_driver:
            meta["requested_driver"] = self.column.driver
        if self.column.folder:
            meta["backend_folder"] = self.column.folder
        scene_path = Path(out) / artefacts.write_scene(out, "", example.scene.replace(meta=meta), stem)
        if example.expectation is not None:
            artefacts.write_images(out, "", stem, example.expectation, example.frame, example.verdict)
        replay = self.column.replay_command(scene_path)
        text = (f"{self.feature.id} on {self.label}: {example.status} ({name}): {example.reason}\n"
                f"minimal scene: {scene_path}\nreplay: {replay}")
        return text + (f"\nbackend traceback:\n{example.traceback}" if example.traceback else "")

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, ConformanceFailure):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, None, f"{self.feature.id} on {self.label} ({self.feature.section})"
