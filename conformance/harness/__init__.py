"""The harness: everything that runs the suite, on top of every other layer (docs/architecture.md).

    cli.py            the `conformance` command (run, replay, report, compare, merge, baseline, list, backends)
    runner.py         `conformance run`: features × backend columns, recorded as it goes
    worker.py         the crash boundary: each backend renders in its own process
    search.py         directed cases, then hypothesis search and shrinking
    cases.py          which cases a run runs (`--cases`), and `conformance list --cases`
    evaluate.py       one example end to end: backend, reference, judge (the verdict is profiles.judge_as's)
    expectation_store.py  the reference's answers kept on disk between runs, by scene hash
    parallel.py       `conformance run --jobs N`: shard processes on this machine, merged
    artefacts.py      scene files, pictures and the backend's debug sections of the examples
    merge.py          `conformance merge`: shard folders joined into one
    backends_info.py  `conformance backends`: what each backend and driver says about itself
    pytest_plugin.py  the same runs as pytest tests (entry point `pytest11: conformance`)

It may import everything below it — the contract, the judge, the catalogue, the results
layer, the reference, the backends and the reports; only bench/ imports it.
"""
