"""Shared helpers: run the CLI in-process and read what it wrote."""
import json
from pathlib import Path

import pytest

from conformance.harness.cli import main


def run_cli(*argv):
    """Run `conformance ARGV...` in this process; returns the exit code."""
    return main([str(a) for a in argv])


def load_summary(out) -> dict:
    return json.loads((Path(out) / "summary.json").read_text())


def rows_by_feature(summary) -> dict:
    return {(r["feature"], r["backend"], r["driver"]): r for r in summary["rows"]}


@pytest.fixture
def cli():
    return run_cli


@pytest.fixture(autouse=True, scope="session")
def _expectation_store(tmp_path_factory):
    """The session's own expectation store (conformance.harness.expectation_store): tests
    neither read what earlier runs left in ~/.cache nor write there."""
    import os
    from conformance.harness import expectation_store
    previous = os.environ.get(expectation_store.ENV)
    os.environ[expectation_store.ENV] = str(tmp_path_factory.mktemp("expectations"))
    yield
    if previous is None:
        os.environ.pop(expectation_store.ENV, None)
    else:
        os.environ[expectation_store.ENV] = previous
