"""The command line: run, replay, report, compare, merge, baseline, list, backends (`conformance`, and
`python -m conformance` through conformance/__main__.py).

Exit codes: 0 nothing unexpected, 1 unexpected results, 2 bad usage or bad input (with a
one-line message naming what is wrong, and no partial output passed off as a result).
"""
from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import sys
import tempfile
from pathlib import Path

EXIT_OK, EXIT_UNEXPECTED, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """Bad input from the user; printed as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """Errors become UsageError; no abbreviated options, so a typo such as `--feature core` for
    `--features` is an error, not a silent guess (replay has a real `--feature`)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):
        raise UsageError(message)


def _positive(kind, lo=0, hi=None):
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if value < lo:
            raise argparse.ArgumentTypeError(f"must be >= {lo}, got {text}")
        if hi is not None and value > hi:
            raise argparse.ArgumentTypeError(f"must be <= {hi}, got {text}")
        return value
    return parse


def _shard(text):
    try:
        index, count = (int(x) for x in text.split("/"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected I/N such as 2/4, got {text!r}") from None
    if not 1 <= index <= count:
        raise argparse.ArgumentTypeError(f"need 1 <= I <= N, got {text}")
    return index, count


def build_parser() -> argparse.ArgumentParser:
    from conformance.contract.scene import MAX_TARGET_SIDE
    parser = _Parser(prog="conformance", epilog="`conformance COMMAND --help` for a command's options.",
                     description="A differential conformance suite for the classic 3D graphics pipeline: "
                     "render scenes on a backend and on an exact reference, judge every pixel, report.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    run = sub.add_parser("run", help="run features against backends and write a report folder")
    run.add_argument("--backend", default="numba", help="comma-separated backend names or package.module:Class")
    run.add_argument("--driver", default=None, help="comma-separated drivers for the backends that take one "
                     "(moderngl: llvmpipe, softpipe, auto; default auto: the backend's own choice)")
    run.add_argument("--features", default=None, help="comma-separated ids, shell patterns (depth.*) or families "
                     "(default: core; with --cases, every family)")
    run.add_argument("--cases", default=None, metavar="PATTERN[,PATTERN]",
                     help="run only these cases: shell patterns over FEATURE/CASE ids, e.g. "
                     "'raster.coverage/shared_*,depth.test/search' (`conformance list --cases`)")
    run.add_argument("--examples", type=_positive(int), default=25,
                     help="generated examples per feature and backend, after the feature's directed cases "
                     "(0: the directed cases only)")
    run.add_argument("--seed", type=_positive(int), default=0)
    run.add_argument("--size", type=_positive(int, 1, MAX_TARGET_SIDE), default=64,
                     help=f"target width and height in pixels (at most {MAX_TARGET_SIDE})")
    run.add_argument("--out", default="conformance-out", help="output folder (new or empty)")
    run.add_argument("--overwrite", action="store_true",
                     help="replace the results of an earlier run in --out (only a results folder is replaced)")
    run.add_argument("--skip-unavailable", action="store_true",
                     help="a backend or driver that cannot start here is a skip, not an unexpected result "
                     "(exit 1); for matrices run where some drivers are absent")
    run.add_argument("--timeout", type=_positive(float, 0.001), default=60.0, help="seconds per example")
    run.add_argument("--memory-limit", type=_positive(int, 64), default=None, help="MiB of address space per worker")
    run.add_argument("--no-shrink", action="store_true", help="do not shrink failures")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--retries", type=_positive(int), default=0,
                     help="rerun a failing example up to K times; a changed verdict is a flake")
    run.add_argument("--shard", type=_shard, default=(1, 1), metavar="I/N",
                     help="run only shard I of N (feature × backend cells split deterministically)")
    run.add_argument("--jobs", type=_positive(int, 1), default=1, metavar="N",
                     help="run as N shard processes side by side on this machine, then merge (default 1)")
    run.add_argument("--resume", default=None, metavar="DIR",
                     help="finish an interrupted run in DIR with its recorded settings")
    run.add_argument("--expectations", default=None, help="TOML baseline of known failures (docs/expectations.md)")
    run.add_argument("--write-expectations", default=None, metavar="FILE",
                     help="write this run's failures as a starting baseline")
    run.add_argument("--profile", default="exact", metavar="P[,P…]",
                     help="judging profiles, evaluated on the same renders: exact (the spec's pipeline, "
                     "default), gl (only what OpenGL mandates); the first is the primary verdict that "
                     "statuses, exit code and expectations use")

    merge = sub.add_parser("merge", help="join shard folders into one results folder and report")
    merge.add_argument("dirs", nargs="+")
    merge.add_argument("--out", required=True)
    merge.add_argument("--expectations", default=None)

    report = sub.add_parser("report", help="re-render index.html, feature pages and junit.xml from a results folder")
    report.add_argument("dir")
    report.add_argument("--expectations", default=None)

    comp = sub.add_parser("compare", help="what changed from run A to run B: regressions, fixes, new, removed")
    comp.add_argument("dir_a")
    comp.add_argument("dir_b")
    comp.add_argument("--html", default=None, help="also write the comparison as an HTML page")

    replay = sub.add_parser("replay", help="render one scene on the reference and a backend, print the verdict")
    replay.add_argument("scene")
    replay.add_argument("--backend", default=None, help="default: the scene's meta.backend (else numba)")
    replay.add_argument("--driver", default=None, help="default: the scene's recorded driver (else auto)")
    replay.add_argument("--feature", default=None, help="policy to judge by (default: the scene's meta.feature)")
    replay.add_argument("--out", default=None, help="write reference/output/diff PNGs here")
    replay.add_argument("--dump-gl", action="store_true",
                        help="print what the backend gave its driver: generated GLSL, GL state, driver identity "
                        "(the backend's Frame.debug sections; moderngl attaches them)")
    replay.add_argument("--profile", default="exact", metavar="P[,P…]",
                        help="judging profiles (exact, gl); the first gives the exit code")

    base = sub.add_parser("baseline", help="write a run's unexpected results as an expectations file to review "
                          "and commit (deqp-runner's baseline)")
    base.add_argument("dir", help="a results folder")
    base.add_argument("-o", "--output", required=True, metavar="FILE", help="the expectations file to write")
    base.add_argument("--expectations", default=None, metavar="OLD",
                      help="an existing baseline: its entries that still hold are kept, stale ones dropped")

    lst = sub.add_parser("list", help="the feature catalogue with § sections and backend support")
    lst.add_argument("--cases", nargs="?", const="*", default=None, metavar="PATTERN[,PATTERN]",
                     help="list case ids (FEATURE/CASE), one a line, optionally only those matching")
    backends = sub.add_parser("backends", help="backends with driver identity and precision")
    backends.add_argument("--json", action="store_true")
    return parser


def run_options() -> list:
    """The `run` subcommand's options (argparse actions, --help left out), for what must pass every
    one of them on: `--jobs`'s shards (conformance.harness.parallel)."""
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return [a for a in sub.choices["run"]._actions if a.option_strings and a.dest != "help"]


def _backend_classes(spec_list: str, folders=()) -> dict:
    from backends import registry
    specs = [s.strip() for s in spec_list.split(",") if s.strip()]
    if not specs:
        raise UsageError("--backend: empty backend list")
    try:
        return {spec: registry.resolve(spec, folders) for spec in specs}
    except registry.UnknownBackend as exc:
        raise UsageError(str(exc)) from None


def _drivers(text):
    """--driver's names, or None when it was not given (each backend's own choice)."""
    if text is None:
        return None
    names = [d.strip() for d in text.split(",") if d.strip()]
    if not names:
        raise UsageError("--driver: empty driver list")
    return names


def _columns(classes: dict, drivers):
    """The run's columns; a driver no backend knows is a usage error."""
    from backends import registry
    from conformance.harness.runner import make_columns
    try:
        return make_columns(classes, drivers)
    except registry.UnknownDriver as exc:
        raise UsageError(str(exc)) from None


def _writable_folder(folder: Path, flag: str) -> Path:
    """Create `folder` (if needed) and prove a file can be written in it; else a usage error."""
    for parent in [folder, *folder.parents]:
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"{flag}: {parent} is a file, not a folder")
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise UsageError(f"{flag}: cannot write to {folder}: {exc.strerror or exc}") from None
    return folder


def _fresh_out(out: Path, overwrite: bool) -> Path:
    """The run's --out: new or empty, or (with --overwrite) an earlier run's folder, emptied."""
    from conformance.results import schema
    if out.is_dir() and any(out.iterdir()):
        if not overwrite:
            raise UsageError(f"--out: {out} is not empty (choose a new folder, --overwrite to replace "
                             f"the run in it, or --resume {out} to finish it)")
        if not (out / schema.RUN).is_file():
            raise UsageError(f"--overwrite: {out} is not a results folder (no {schema.RUN}); not deleting it")
        try:
            shutil.rmtree(out)
        except OSError as exc:
            raise UsageError(f"--overwrite: cannot empty {out}: {exc.strerror or exc}") from None
    return _writable_folder(out, "--out")


def _features(spec: str):
    from conformance import features
    try:
        return features.select(spec)
    except features.UnknownFeature as exc:
        raise UsageError(str(exc)) from None


def _profiles(spec):
    from conformance import profiles
    try:
        return profiles.parse(spec)
    except profiles.UnknownProfile as exc:
        raise UsageError(str(exc)) from None


def _expectations(path):
    if path is None:
        return None
    from conformance.results import expectations
    try:
        return expectations.load(path)
    except expectations.ExpectationsError as exc:
        raise UsageError(str(exc)) from None


def cmd_run(args) -> int:
    from conformance.harness import runner
    exp = _expectations(args.expectations)
    if args.resume:
        if args.overwrite:
            raise UsageError("--overwrite and --resume: choose one (replace the run, or finish it)")
        if args.jobs > 1:
            raise UsageError("--jobs and --resume: a resumed run continues in one process")
        return _resume(Path(args.resume), exp, args)
    classes = _backend_classes(args.backend)
    feats = _features(args.features or ("core" if args.cases is None else ",".join(_families())))
    patterns = None
    if args.cases is not None:
        patterns = _case_patterns(args.cases)
        from conformance.results.cases import SEARCH
        chosen = _select_cases(feats, patterns, args.size)
        if args.examples == 0 and all(names == {SEARCH} for names in chosen.values()):
            raise UsageError(f"--cases {args.cases}: selects only search cases, and --examples 0 generates none")
        feats = [f for f in feats if f.id in chosen]
    judging = _profiles(args.profile)
    drivers = _drivers(args.driver)
    _columns(classes, drivers)
    _check_scenes(feats, args.size)
    out = _fresh_out(Path(args.out), args.overwrite)
    if args.jobs > 1:
        if args.shard != (1, 1):
            raise UsageError("--jobs and --shard: choose one (--jobs shards this machine's run itself)")
        from conformance.harness import parallel
        plan = [[f"{f.id} on {c.spec}/{c.driver_name}" for f, c in runner.cells(feats, _columns(classes, drivers),
                                                                                (i, args.jobs))]
                for i in range(1, args.jobs + 1)]
        return _report_run(parallel.run_jobs(args, out, args.jobs, exp, plan), out, args)
    cfg = runner.RunConfig(backends=list(classes), features=feats, out=out, drivers=drivers,
                           examples=args.examples, seed=args.seed, size=args.size, timeout_s=args.timeout,
                           memory_limit_mb=args.memory_limit, shrink=not args.no_shrink,
                           progress=not args.quiet, expectations=exp, retries=args.retries,
                           shard=args.shard, skip_unavailable=args.skip_unavailable, profiles=judging,
                           argv=sys.argv[1:], cases=patterns)
    return _report_run(runner.run(cfg, classes), out, args)


def _check_scenes(feats, size: int):
    """Build every feature's directed scenes at --size before anything is written: a size the
    contract refuses (a supersampled target over its limit) is a usage error naming --size, and
    leaves no half-made folder that `--resume` could not finish."""
    from conformance.contract.scene import SceneError
    for feature in feats:
        try:
            feature.directed(size)
        except SceneError as exc:
            raise UsageError(f"--size {size}: {feature.id}'s scenes are refused ({exc})") from None


def _families():
    from conformance import features
    return features.FAMILIES


def _case_patterns(text: str) -> list:
    from conformance.harness import cases
    try:
        return cases.parse(text)
    except cases.UnknownCase as exc:
        raise UsageError(str(exc)) from None


def _select_cases(feats, patterns, size) -> dict:
    from conformance.harness import cases
    try:
        return cases.select(feats, patterns, size)
    except cases.UnknownCase as exc:
        raise UsageError(str(exc)) from None


def _resume(out: Path, exp, args) -> int:
    from conformance.harness import runner
    from conformance.results import schema
    config = schema.read_run(out).get("config")
    if not config:
        raise UsageError(f"--resume: {out} has no run.json with a run's settings")
    classes = _backend_classes(",".join(config["backends"]))
    drivers = config["drivers"]
    _columns(classes, drivers)
    skip = bool(config.get("skip_unavailable")) or args.skip_unavailable
    cfg = runner.RunConfig(backends=config["backends"], features=_features(",".join(config["features"])),
                           out=out, drivers=drivers, examples=config["examples"], seed=config["seed"],
                           size=config["size"], timeout_s=config["timeout_s"],
                           memory_limit_mb=config["memory_limit_mb"], shrink=config["shrink"],
                           progress=not args.quiet, expectations=exp, retries=config["retries"],
                           shard=tuple(config["shard"]), skip_unavailable=skip,
                           profiles=_profiles(",".join(config.get("profiles", ["exact"]))), argv=sys.argv[1:],
                           cases=config.get("cases"))
    return _report_run(runner.run(cfg, classes, resume=True), out, args)


def _table_and_exit(summary: dict, out) -> int:
    """The per-feature table, where the report is, and the exit code for unexpected results."""
    from conformance.harness import runner
    from conformance.results import schema
    print(runner.format_table(summary))
    print(f"report: {out}/index.html")
    return EXIT_UNEXPECTED if schema.exits_unexpected(summary) else EXIT_OK


def _report_run(summary: dict, out: Path, args) -> int:
    code = _table_and_exit(summary, out)
    if args.write_expectations:
        from conformance.results import baseline
        _, count = baseline.write(out, args.write_expectations)
        print(f"wrote {count} expectation(s) to {args.write_expectations}")
    print(f"results: {out}/summary.json, {out}/junit.xml; {summary['run']['duration_s']:.1f} s, "
          f"{summary['run']['reference']['compilations']} reference compilations")
    return code


def cmd_merge(args) -> int:
    from conformance.harness import merge
    exp = _expectations(args.expectations)
    out = Path(args.out)
    if not (out.is_dir() and any(out.iterdir())):
        _writable_folder(out, "--out")
    try:
        summary = merge.merge([Path(d) for d in args.dirs], out, exp)
    except merge.MergeError as exc:
        raise UsageError(str(exc)) from None
    return _table_and_exit(summary, args.out)


def _replay_column(args, meta: dict):
    """The backend and driver to replay on: the scene's recorded ones unless a flag overrides.

    Returns (column, folders, note): folders is where the recorded `module:Class` backend's module
    was found, note says how the choice relates to the record.
    """
    from backends import registry
    recorded = meta.get("backend") if isinstance(meta.get("backend"), str) else None
    spec = args.backend or recorded or "numba"
    same_backend = spec == recorded
    folders = [meta["backend_folder"]] if same_backend and isinstance(meta.get("backend_folder"), str) else []
    classes = _backend_classes(spec, folders)
    if len(classes) != 1:
        raise UsageError("--backend: replay takes exactly one backend")
    spec, cls = next(iter(classes.items()))
    given = _drivers(args.driver)
    if given and len(given) != 1:
        raise UsageError("--driver: replay takes exactly one driver")
    driver = None
    if registry.takes_driver(cls):
        driver = args.driver or (_recorded_driver(cls, meta) if same_backend else None) or registry.AUTO
    column = _columns({spec: cls}, [driver] if driver else given)[0]
    label = f"{spec}/{driver}" if driver else spec
    if recorded is None:
        note = f"replaying on {label} (no backend recorded in the scene)"
    else:
        was = f"{recorded}/{meta['driver']}" if isinstance(meta.get("driver"), str) else recorded
        overridden = (args.backend and not same_backend) or (args.driver and args.driver != meta.get("driver"))
        note = f"replaying on {label} ({'recorded' if overridden else 'as recorded'}: {was})"
    return column, folders, note


def _recorded_driver(cls, meta: dict):
    """The --driver that reproduces the recorded column: the driver that ran when the backend knows
    its name (auto that picked llvmpipe replays on llvmpipe), else the --driver the run was given."""
    from backends import registry
    known = registry.known_drivers(cls)
    ran, asked = meta.get("driver"), meta.get("requested_driver")
    if known is not None and ran in known:
        return ran
    return asked if isinstance(asked, str) else None


class Heartbeat:
    """A long command's sign of life on stderr: `replay: 10 s, rendering on …` every EVERY_S
    seconds while the block runs; a quick one prints nothing."""

    EVERY_S = 5.0

    def __init__(self, what: str):
        import threading
        self.what, self._stop = what, threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)

    def _beat(self):
        import time
        started = time.monotonic()
        while not self._stop.wait(self.EVERY_S):
            print(f"replay: {time.monotonic() - started:.0f} s, {self.what}", file=sys.stderr, flush=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def cmd_replay(args) -> int:
    from conformance import features
    from conformance.harness.evaluate import Evaluator, ReferenceCache
    from conformance.contract.scene import load_scene
    from conformance.harness.worker import BackendWorker, WorkerUnavailable
    scene = load_scene(args.scene)
    column, folders, note = _replay_column(args, scene.meta)
    recorded_feature = scene.meta.get("feature")
    feature_id = args.feature or recorded_feature
    if not feature_id:
        raise UsageError(f"{args.scene}: meta.feature is missing; pass --feature to choose the policy")
    try:
        feature = features.get(feature_id)
    except features.UnknownFeature as exc:
        raise UsageError(str(exc)) from None
    if args.feature and recorded_feature and args.feature != recorded_feature:
        note += f"; judged as {feature.id} (recorded: {recorded_feature})"
    judging = [(p, feature.policy_for(p)) for p in _profiles(args.profile)]
    if args.out:
        _writable_folder(Path(args.out), "--out")
    print(note)
    worker = BackendWorker(column.spec, column.options(), folders=folders)
    with Heartbeat(f"starting {column.spec}") as beat:
        try:
            worker.start()
        except WorkerUnavailable as exc:
            print(f"conformance: backend {column.spec} unavailable: {exc}", file=sys.stderr)
            return EXIT_UNEXPECTED
        beat.what = (f"rendering on {worker.hello.name} and on the reference, then judging (a first reference "
                     f"render compiles its programs)")
        try:
            example = Evaluator(worker, judging[0][1], ReferenceCache(), judging=judging, feature_id=feature.id)(scene)
        finally:
            worker.close()
    recorded = scene.meta.get("status")
    print(f"{feature.id} on {worker.hello.name}/{worker.hello.describe.get('driver', column.spec)}: {example.status}"
          + (f" (recorded: {recorded})" if recorded else ""))
    if example.reason:
        print(f"  {example.reason}")
    for name, verdict in list(example.profiles.items())[1:]:
        print(f"  profile {name}: {verdict['status']}" + (f" ({verdict['reason']})" if verdict["status"] != "pass" else ""))
    if example.traceback:
        print("  " + example.traceback.replace("\n", "\n  "))
    if "bias_pixels" in example.metrics:       # the bias verdict is a cell's; here, this scene's part
        from conformance.judge import CHANNELS, bias_verdict
        m = example.metrics
        b = bias_verdict(m["bias_pixels"], m["bias_sum"], m["bias_range_sq"])
        parts = [f"{CHANNELS[c]} {b['mean'][c]:+.3f} (±{b['bound'][c]:.3f})" for c in range(4) if b["mean"][c] is not None]
        if parts:
            print("  mean signed error of this scene alone, 8-bit steps (the bias verdict adds up a run's "
                  "examples): " + ", ".join(parts))
    if example.metrics:
        print("  " + json.dumps(example.metrics, sort_keys=True))
    if args.dump_gl:
        debug = getattr(example.frame, "debug", None) or {}
        if not debug:
            print(f"--dump-gl: {worker.hello.name} attached nothing about what it gave its driver "
                  f"(Frame.debug is empty{'; the backend gave no frame' if example.frame is None else ''})")
        for title, text in debug.items():
            print(f"=== {title} ===")
            print(str(text).rstrip("\n"))
    if args.out and example.expectation is not None:
        from conformance.harness import artefacts
        paths = artefacts.write_images(Path(args.out), "replay", scene.content_hash()[:16],
                                       example.expectation, example.frame, example.verdict)
        print("  images: " + ", ".join(str(Path(args.out) / p) for p in paths.values()))
    return EXIT_UNEXPECTED if example.failing else EXIT_OK


def cmd_report(args) -> int:
    import reports
    from conformance.harness import runner
    exp = _expectations(args.expectations)
    folder = Path(args.dir)
    if not (folder / "results.jsonl").is_file():
        raise UsageError(f"{folder}: not a results folder (no results.jsonl)")
    try:
        reports.load_results(folder)            # validates every record before anything is written
        summary = runner.finish(folder, exp)
    except reports.ResultsError as exc:
        raise UsageError(str(exc)) from None
    return _table_and_exit(summary, args.dir)


def cmd_compare(args) -> int:
    import reports
    try:
        result = reports.compare_runs(args.dir_a, args.dir_b)
    except reports.ResultsError as exc:
        raise UsageError(str(exc)) from None
    if args.html:
        try:
            reports.write_compare_html(result, args.html)
        except OSError as exc:
            raise UsageError(f"--html: cannot write {args.html}: {exc.strerror or exc}") from None
    print(reports.format_comparison(result))
    if args.html:
        print(f"comparison: {args.html}")
    return EXIT_UNEXPECTED if result["counts"]["regressions"] else EXIT_OK


def cmd_baseline(args) -> int:
    """`conformance baseline DIR -o FILE`: the run's unexpected results as expectations to commit."""
    from conformance.results import baseline, schema
    folder = Path(args.dir)
    if not (folder / schema.RESULTS).is_file():
        raise UsageError(f"{folder}: not a results folder (no {schema.RESULTS})")
    old = _expectations(args.expectations)
    output = Path(args.output)
    _writable_folder(output.parent if str(output.parent) else Path("."), "--output")
    kept, new = baseline.write(folder, output, old)
    print(f"wrote {kept + new} expectation(s) to {output}" + (f" ({kept} kept from {args.expectations}, {new} new)"
                                                             if old is not None else ""))
    print(f"review the reasons, commit it, then: conformance run ... --expectations {output}")
    return EXIT_OK


def cmd_list(args) -> int:
    from backends.registry import known_names, resolve
    from conformance import features
    if args.cases is not None:
        from conformance.harness import cases
        feats = features.all_features()
        chosen = _select_cases(feats, _case_patterns(args.cases), cases.LIST_SIZE)
        for f in feats:
            for name in cases.feature_cases(f):
                if name in chosen.get(f.id, ()):
                    print(f"{f.id}/{name}")
        return EXIT_OK
    supported = {}
    for name in known_names():
        try:
            declared = getattr(resolve(name), "CAPABILITIES", None)
        except Exception:  # noqa: BLE001 - a backend that cannot load supports nothing here
            declared = ()
        supported[name] = None if declared is None else set(declared)
    names = list(supported)
    feats = features.all_features()
    rows = [[f.id, f.family, f.section] + ["?" if supported[n] is None else "yes" if f.id in supported[n] else "-"
                                           for n in names] for f in feats]
    header = ["feature", "family", "§ section"] + names
    widths = [max(len(r[i]) for r in rows + [header]) for i in range(len(header))]
    line = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()
    print(line(header))             # two spaces between columns, as the run's table has
    for f, row in zip(feats, rows):
        print(line(row))
        print(f"{'':{widths[0]}}  {f.description}")
    if any(v is None for v in supported.values()):
        print("? = the backend declares no CAPABILITIES class attribute; `conformance backends` starts it and asks")
    return EXIT_OK


def cmd_backends(args) -> int:
    from conformance.harness.backends_info import describe_all
    info = describe_all()
    if args.json:
        print(json.dumps(info, indent=1))
        return EXIT_OK
    for entry in info:
        if not entry.get("available", True):
            print(f"{entry['backend']}/{entry['driver']}: unavailable — {entry['reason']}")
            continue
        p = entry.get("precision", {})
        extra = "".join(f", {k} {entry[k]}" for k in ("max_anisotropy", "max_samples") if entry.get(k) is not None)
        named = f" (class {entry['class']}, name {entry['name']!r})" if entry.get("name") != entry["backend"] else ""
        print(f"{entry['backend']}/{entry['driver']}{named}: {entry.get('renderer', '')} | {entry.get('version', '')} | "
              f"subpixel bits {p.get('subpixel_bits')}, depth {','.join(p.get('depth_formats', []))}{extra}")
    return EXIT_OK


COMMANDS = {"run": cmd_run, "replay": cmd_replay, "report": cmd_report, "compare": cmd_compare, "merge": cmd_merge,
            "baseline": cmd_baseline, "list": cmd_list, "backends": cmd_backends}


def _resume_hint(args) -> str:
    """What continues an interrupted run: `--resume DIR` when DIR holds a run's settings."""
    if getattr(args, "command", None) != "run":
        return ""
    from conformance.results import schema
    out = Path(args.resume or args.out)
    if not (schema.read_run(out).get("config")):
        return f"; nothing recorded in {out} to resume"
    return f"; continue with: conformance run --resume {shlex.quote(str(out))}"


def main(argv=None) -> int:
    from conformance.contract.scene import SceneError
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            # Like a missing required argument: argparse's convention is usage on stderr and exit 2.
            parser.print_help(sys.stderr)
            return EXIT_USAGE
        return COMMANDS[args.command](args)
    except (UsageError, SceneError) as exc:
        print(f"conformance: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("conformance: interrupted" + _resume_hint(args if "args" in locals() else None), file=sys.stderr)
        return 130
    except BrokenPipeError:                     # `conformance list | head`: the reader left
        sys.stdout = open(os.devnull, "w")
        return EXIT_OK
