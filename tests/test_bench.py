"""`python -m bench --quick` runs end to end and writes what the README says it writes.

A smoke test: benchmarks are not tests, so no time is asserted, only that every part produced
its figures (positive rates, a fitted cost curve, a count of compilations) and the plot.
"""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_bench_quick_writes_json_and_plot(tmp_path):
    out = tmp_path / "bench"
    proc = subprocess.run([sys.executable, "-m", "bench", "--quick", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    result = json.loads((out / "bench.json").read_text())
    assert (out / "bench.png").stat().st_size > 1000
    assert result["quick"] is True and result["machine"]["cpus"] >= 1

    ren = result["renderers"]
    assert set(ren["renderers"]) == {"numba", "llvmpipe", "softpipe"}
    assert ren["scenes"] and {"grid", "issue"} == {p["set"] for p in ren["scenes"]}
    for p in ren["scenes"]:
        assert p["fragments"] > 0 and p["triangles_drawn"] > 0
        assert p["seconds"]["numba"] > 0 and p["fragments_per_s"]["numba"] > 0
        assert p["triangles_per_s"]["numba"] > 0
        if p["seconds"]["llvmpipe"]:
            assert p["rate_vs_llvmpipe"]["llvmpipe"] == 1.0
            assert p["rate_vs_llvmpipe"]["numba"] > 0

    ref = result["reference"]
    assert len(ref["points"]) >= 3 and all(p["seconds"] > 0 for p in ref["points"])
    assert {"a", "b", "c", "rms_log_error"} <= set(ref["fit"])

    rows = {r["backend"]: r for r in result["suite"]["backends"]}
    assert set(rows) == {"numba", "moderngl"}
    assert rows["numba"]["examples"] > 0 and rows["numba"]["examples_per_s"] > 0
    assert rows["numba"]["jax_compilations"] >= 1

    assert result["startup"]["numba"] == {"not_measured": "--quick"}    # minutes of compiling: full runs only
    for kind in ("cold", "warm"):
        m = result["startup"]["reference"][kind]
        assert "error" not in m, m
        assert m["start_s"] > 0
    assert result["startup"]["reference"]["warm"]["compilations"] >= 1
    assert "Renderers" in proc.stdout and "fit: t =" in proc.stdout and "numba      not measured with --quick" in proc.stdout

    goals = result["goals"]
    (ratio,) = goals["ratios"]
    assert ratio["value"] > 0 and ratio["met"] == ("met" if ratio["value"] <= 15.0 else "NOT met")
    tex = goals["texture"]
    assert tex["cases"] == 1 and tex["worst_case"] == "texture.bilinear/magnify_2x2" and tex["value"] > 0
    assert goals["catalogue"] == [] and "Goals (issue 20" in proc.stdout and "not measured" in proc.stdout


def test_bench_rejects_unknown_part(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "bench", "--only", "nonsense", "--out", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "nonsense" in proc.stderr


def test_bench_rejects_a_catalogue_size_without_a_goal(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "bench", "--only", "goals", "--catalogue", "128", "--out", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "--catalogue 128" in proc.stderr and "64, 256" in proc.stderr
