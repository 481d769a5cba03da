"""The distribution plot of a feature page: SSIM and max-error histograms over the examples.

matplotlib's Agg canvas (no pyplot, no display, no global backend switch), PNG. A plot costs
about 0.1–0.2 s, so a report of a full run draws many of them in parallel: worker processes
started as ``python -m reports.plot_worker`` (fresh interpreters, so this is safe after threads —
JAX, numba — have started, and safe from scripts without a ``__main__`` guard). Each PNG
carries a key of its data in its metadata; a plot whose key is unchanged is not redrawn, so
re-running ``conformance report`` on a folder is quick.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import sys
from pathlib import Path

PLOT_VERSION = "2"          # bump when the drawing changes, so cached plots are redrawn
PLOT_SERIAL_MAX = 12        # up to this many plots per process; more are split over workers
PLOT_WORKERS_MAX = 8
KEY_FIELD = "conformance-plot-key"
COLOURS = {"good": "#3d9a48", "bad": "#d2463c"}
TITLES = {"ssim": "worst-channel SSIM per example (1 = identical)",
          "max_abs": "max absolute colour error per example"}


def plot_series(records: list) -> dict:
    """{"ssim": [passing, other], "max_abs": [passing, other]}: finite values per example."""
    series = {"ssim": ([], []), "max_abs": ([], [])}
    for r in records:
        m = r.get("metrics") or {}
        ok = r.get("status") in ("pass", "warn")
        for name, (good, bad) in series.items():
            v = m.get(name)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                (good if ok else bad).append(float(v))
    return {k: [list(g), list(b)] for k, (g, b) in series.items()}


# The narrowest histogram range: wide enough for plain tick labels with two to three decimals.
MIN_SPAN = 0.01


def plot_key(series: dict, ssim_min) -> str:
    text = json.dumps([PLOT_VERSION, series, ssim_min], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _cached(path: Path, key: str) -> bool:
    if not path.is_file():
        return False
    try:
        from PIL import Image
        with Image.open(path) as img:
            return img.text.get(KEY_FIELD) == key
    except Exception:  # noqa: BLE001 - an unreadable old plot is redrawn
        return False


def _span(parts) -> tuple:
    """The x range of a histogram: the data's, at least MIN_SPAN wide (SSIMs of 0.99999 and 1.0
    would otherwise give ticks that only an offset such as `1e−6+9.9999e−1` can label)."""
    lo = min(min(d) for d, _, _ in parts)
    hi = max(max(d) for d, _, _ in parts)
    if hi - lo < MIN_SPAN:          # both metrics lie in [0, 1]: widen away from the nearer end
        lo, hi = (lo, lo + MIN_SPAN) if lo < 0.5 else (hi - MIN_SPAN, hi)
    return lo, hi


def figure(series: dict, ssim_min=None):
    """The plot's matplotlib Figure (histograms side by side, plain tick labels, no offset)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator, ScalarFormatter
    fig = Figure(figsize=(7.2, 2.3), dpi=100)
    FigureCanvasAgg(fig)
    for i, (name, (good, bad)) in enumerate(series.items()):
        ax = fig.add_subplot(1, 2, i + 1)
        parts = [(d, COLOURS[c], lab) for d, c, lab in ((good, "good", "pass/warn"), (bad, "bad", "other")) if d]
        if parts:
            span = _span(parts)
            if name == "ssim" and isinstance(ssim_min, (int, float)) and ssim_min < span[0]:
                span = (ssim_min - MIN_SPAN / 2, span[1])        # the gate stays in view
            ax.hist([d for d, _, _ in parts], bins=20, range=span, stacked=True,
                    color=[c for _, c, _ in parts], label=[lab for _, _, lab in parts])
            ax.set_xlim(*span)
            ax.legend(fontsize=7, frameon=False)
        if name == "ssim" and isinstance(ssim_min, (int, float)):
            ax.axvline(ssim_min, color="#333", linestyle="--", linewidth=1)
        ax.set_title(TITLES[name], fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_ylabel("examples", fontsize=7)
        ax.xaxis.set_major_formatter(ScalarFormatter(useOffset=False))
        ax.xaxis.set_major_locator(MaxNLocator(nbins=5))
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.12, top=0.89, wspace=0.2)
    return fig


def draw_plot(series: dict, path, ssim_min=None) -> bool:
    """Draw one plot to ``path``; False (nothing written) when no example has either metric."""
    if not any(good or bad for good, bad in series.values()):
        return False
    path = Path(path)
    key = plot_key(series, ssim_min)
    if _cached(path, key):
        return True
    fig = figure(series, ssim_min)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    fig.savefig(tmp, format="png", metadata={KEY_FIELD: key})
    os.replace(tmp, path)
    return True


def _draw_all(jobs) -> list:
    return [draw_plot(series, path, ssim_min) for series, path, ssim_min in jobs]


def draw_plots(jobs: list, workers: int | None = None) -> list:
    """draw_plot over (series, path, ssim_min) jobs, in worker processes when there are many.
    Returns one bool per job. A worker that fails leaves its share to this process."""
    jobs = [(s, str(p), m) for s, p, m in jobs]
    if workers is None:
        workers = min(PLOT_WORKERS_MAX, os.cpu_count() or 1, math.ceil(len(jobs) / PLOT_SERIAL_MAX))
    if workers <= 1:
        return _draw_all(jobs)
    chunks = [jobs[i::workers] for i in range(workers)]
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join(filter(None, [str(Path(__file__).resolve().parent.parent),
                                                        os.environ.get("PYTHONPATH")])))
    procs = []
    for chunk in chunks:
        try:
            proc = subprocess.Popen([sys.executable, "-m", "reports.plot_worker"], stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env, text=True)
        except OSError:
            proc = None
        procs.append(proc)
    for proc, chunk in zip(procs, chunks):
        if proc is not None:
            try:
                proc.stdin.write(json.dumps(chunk))
                proc.stdin.close()
            except OSError:
                pass
    answers = {}
    for i, (proc, chunk) in enumerate(zip(procs, chunks)):
        result = None
        if proc is not None:
            out = proc.stdout.read()
            proc.wait()
            try:
                result = json.loads(out) if proc.returncode == 0 else None
            except json.JSONDecodeError:
                result = None
        if not (isinstance(result, list) and len(result) == len(chunk)):
            result = _draw_all(chunk)
        for j, value in enumerate(result):
            answers[(i, j)] = bool(value)
    return [answers[(i % workers, i // workers)] for i in range(len(jobs))]


def main() -> int:
    """The worker's body (reports.plot_worker)."""
    jobs = json.loads(sys.stdin.read())
    sys.stdout.write(json.dumps(_draw_all(jobs)))
    return 0

