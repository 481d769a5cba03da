"""Regenerate the README's quick-start output from a real run: `python -m tests.update_readme [--cold]`.

Runs the README's quick-start command exactly as the README writes it, in a scratch folder and a
process of its own (as a user runs it), and puts what it prints on stdout in place of the README's
example output block; the run's reported and wall-clock seconds and the load average around it
(`os.getloadavg`, the 1-minute figure before and after) go into the sentence about the warm run.
With --cold, a first run with empty compilation caches (fresh XDG_CACHE_HOME and NUMBA_CACHE_DIR,
so JAX, numba and the expectation store start from nothing) gives the cold sentence's figures.

tests/test_docs.py checks the block against a fresh run, every row and every column: after a
change of any renderer's numerics, run this, review `git diff README.md`, commit.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
RESULTS_LINE = re.compile(r"; ([0-9.]+) s, (\d+) reference compilations$", re.M)
# "a **warm** run (…) reported 23.3 s, 27.6 s wall clock at load average 2.1–2.4"
FIGURES = r"([Aa]\s\*\*{kind}\*\* run \([^)]*\) reported )[0-9.]+ s, [0-9.]+ s wall clock at load average [0-9.–]+"


def quick_start_argv(text: str) -> list:
    """The `conformance ...` words of the README's first sh block (the quick start)."""
    block = re.findall(r"```sh\n(.*?)```", text, re.S)[0].replace("\\\n", " ")
    for part in re.split(r"&&|\n", block):
        words = part.split()
        for i, word in enumerate(words):
            if word.endswith("conformance"):
                return words[i + 1:]
    raise SystemExit("README: no conformance command in the quick start")


def output_span(text: str) -> tuple:
    """Where the example output block after the quick-start command starts and ends in `text`."""
    block = re.findall(r"```sh\n(.*?)```", text, re.S)[0]
    after = text.index(block) + len(block) + len("```")
    match = re.compile(r"\n```\n(.*?)```\n", re.S).search(text, after)
    if not match:
        raise SystemExit("README: no example output after the quick-start command")
    return match.start(1), match.end(1)


def run(argv: list, cold: bool) -> dict:
    """The quick start in a scratch folder: stdout, reported and wall seconds, load before/after."""
    with tempfile.TemporaryDirectory() as scratch:
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
        env.pop("CONFORMANCE_EXPECTATION_CACHE", None)
        if cold:
            env.update(XDG_CACHE_HOME=f"{scratch}/cache", NUMBA_CACHE_DIR=f"{scratch}/numba")
        load = os.getloadavg()[0]
        started = time.monotonic()
        done = subprocess.run([sys.executable, "-m", "conformance", *argv], cwd=scratch, env=env,
                              capture_output=True, text=True)
        wall = time.monotonic() - started
    if done.returncode != 0:
        raise SystemExit(f"the quick start exited {done.returncode}:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
    reported = float(RESULTS_LINE.search(done.stdout).group(1))
    return {"stdout": done.stdout, "reported": reported, "wall": wall, "load": (load, os.getloadavg()[0])}


def with_figures(text: str, kind: str, result: dict) -> str:
    lo, hi = sorted(result["load"])
    load = f"{lo:.1f}" if f"{lo:.1f}" == f"{hi:.1f}" else f"{lo:.1f}–{hi:.1f}"
    new, count = re.subn(FIGURES.format(kind=kind),
                         lambda m: f"{m.group(1)}{result['reported']:.1f} s, {result['wall']:.1f} s wall clock "
                                   f"at load average {load}", text)
    if count != 1:
        raise SystemExit(f"README: no sentence 'a **{kind}** run (...) reported N s, N s wall clock at load average N'")
    return new


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.update_readme", description=__doc__.splitlines()[0])
    parser.add_argument("--cold", action="store_true", help="also measure a run with empty compilation caches")
    args = parser.parse_args(argv)
    text = README.read_text(encoding="utf-8")
    command = quick_start_argv(text)
    if args.cold:
        text = with_figures(text, "cold", run(command, cold=True))
    warm = run(command, cold=False)
    start, end = output_span(text)
    text = with_figures(text[:start] + warm["stdout"] + text[end:], "warm", warm)
    README.write_text(text, encoding="utf-8")
    print(f"README.md: quick-start output and figures from a run of `conformance {' '.join(command)}` "
          f"({warm['reported']:.1f} s reported, {warm['wall']:.1f} s wall clock, load {warm['load'][1]:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
