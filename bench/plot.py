"""bench.png: the renderers' fragment rates, the reference's cost curve, the suite's rate."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import reference_cost  # noqa: E402


def write(result: dict, path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    ren, ref, su = axes
    res = result.get("renderers")
    if res:
        grid = [p for p in res["scenes"] if p["set"] == "grid"]
        for label in res["renderers"]:
            for size in sorted({p["size"] for p in grid}):
                pts = [(p["triangles"], p["fragments_per_s"][label]) for p in grid
                       if p["size"] == size and p["fragments_per_s"][label]]
                if pts:
                    x, y = zip(*pts)
                    ren.plot(x, y, marker="o", label=f"{label} {size}²")
        ren.set(xscale="log", yscale="log", xlabel="triangles", ylabel="shaded fragments / s",
                title=f"renderers, {res['threads']} threads")
        ren.legend(fontsize=7)
    r = result.get("reference")
    if r and r["points"]:
        work = np.array([p["pixels"] * p["triangles"] for p in r["points"]], dtype=float)
        ref.plot(work, [p["seconds"] for p in r["points"]], "o", label="measured")
        if r["fit"]:
            order = np.argsort(work)
            pred = [reference_cost.predict(r["fit"], p["pixels"], p["triangles"]) for p in r["points"]]
            ref.plot(work[order], np.array(pred)[order], "-", label=f"fit: pixels^{r['fit']['b']:.2f}·tris^{r['fit']['c']:.2f}")
        ref.set(xscale="log", yscale="log", xlabel="pixels × triangles", ylabel="seconds (warm)", title="reference")
        ref.legend(fontsize=7)
    s = result.get("suite")
    if s:
        rows = [b for b in s["backends"] if "error" not in b]
        su.bar([b["backend"] for b in rows], [b["examples_per_s"] for b in rows])
        su.set(ylabel="examples / s", title=f"suite: --features {s['features']} --examples {s['examples']}")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
