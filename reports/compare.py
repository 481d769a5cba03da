"""Run against run: what got worse, what got better, what appeared, what went away.

piglit's categories, over the rows (feature × backend × driver) of two results folders A
(before) and B (after), by each row's recorded status (``actual_status`` when an expectations
file mapped it):

- regressions: both statuses are verdicts and B's is worse in the ranked order
  (pass < warn < fail < timeout < crash < error; conformance.results.rank);
- fixes: both are verdicts and B's is better;
- enabled / disabled: a row that went from unsupported/skip to a verdict, or back;
- new: a row only in B; removed: a row only in A;
- changed_metrics: the same status, but the worst SSIM or the bad-pixel count moved by more
  than the thresholds below.

A folder that is missing or malformed raises reports.ResultsError (a ValueError) with a one-line
message naming the file, so the CLI can exit 2; so do two runs with no row in common (nothing
was compared, which is not a clean comparison).
"""
from __future__ import annotations

import os
from pathlib import Path

from conformance.results import schema as cres
from reports import statuses as st
from reports.load import ResultsError, load_results  # noqa: F401  (ResultsError is part of this API)

# Worst SSIM moving by more than this is reported. Re-quantising a handful of edge pixels of a
# 64×64 target by one 8-bit step moves SSIM by about 0.001–0.005; 0.01 is a visible change of
# structure (a missing highlight, a shifted edge), worth a look even when the status holds.
SSIM_CHANGE = 0.01
# Bad pixels: a change is reported when it exceeds both an absolute count (a few pixels on a
# shared edge come and go with one sample's rounding) and a fraction of the larger count (a
# failing row's count varies with the examples generated; a quarter is a real shift).
BAD_PIXELS_CHANGE_ABS = 4
BAD_PIXELS_CHANGE_REL = 0.25

CATEGORIES = ("regressions", "fixes", "enabled", "disabled", "new", "removed", "changed_metrics")


def _raw(row: dict) -> str:
    return row.get("actual_status", row["status"])


def _judged(status: str) -> bool:
    return cres.rank(status) >= 0


def _metric_changes(a: dict, b: dict) -> dict:
    wa, wb = a.get("worst") or {}, b.get("worst") or {}
    changes = {}
    sa, sb = wa.get("ssim"), wb.get("ssim")
    if isinstance(sa, (int, float)) and isinstance(sb, (int, float)) and abs(sb - sa) > SSIM_CHANGE:
        changes["ssim"] = [sa, sb]
    pa, pb = wa.get("bad_pixels"), wb.get("bad_pixels")
    if isinstance(pa, (int, float)) and isinstance(pb, (int, float)):
        delta = abs(pb - pa)
        if delta > BAD_PIXELS_CHANGE_ABS and delta > BAD_PIXELS_CHANGE_REL * max(abs(pa), abs(pb)):
            changes["bad_pixels"] = [pa, pb]
    return changes


def _entry(key, a=None, b=None) -> dict:
    e = {"feature": key[0], "backend": key[1], "driver": key[2], "column": f"{key[1]}/{key[2]}"}
    if a is not None:
        e["before"] = _raw(a)
        e["before_worst"] = a.get("worst") or {}
    if b is not None:
        e["after"] = _raw(b)
        e["after_worst"] = b.get("worst") or {}
        e["reason"] = b.get("reason") or ""
        e["replay"] = b.get("replay")
    elif a is not None:
        e["reason"] = a.get("reason") or ""
    return e


def _side(res) -> dict:
    run = res.run
    return {"path": str(res.path), "started": run.get("started"), "seed": run.get("seed"),
            "examples": run.get("examples"), "size": run.get("size"), "rows": len(res.rows),
            "notes": list(res.notes)}


# Settings that change what a run judges: a row's status may move with them, not with the renderer.
SETTINGS = (("seed", "seed", "different examples"), ("examples", "examples", "different examples"),
            ("size", "size", "different examples"), ("profiles", "profile", "a different judging profile"),
            ("cases", "cases", "different cases"))


def _settings(res) -> dict:
    """What a folder was run with: seed, examples, size, profiles, cases and expectations."""
    config = res.run.get("config") or {}
    got = {k: res.run.get(k, config.get(k)) for k, _, _ in SETTINGS}
    got["profiles"] = ",".join(got["profiles"] or ["exact"])
    got["cases"] = ",".join(got["cases"]) if got["cases"] else "all"
    exp = res.summary.get("expectations") if isinstance(res.summary, dict) else None
    got["expectations"] = f"{exp.get('path')} ({exp.get('entries')} entries)" if isinstance(exp, dict) else "none"
    return got


def _notes(ra, rb) -> list:
    notes = []
    sa, sb = _settings(ra), _settings(rb)
    for k, label, why in SETTINGS:
        if sa[k] != sb[k]:
            notes.append(f"the runs differ in {label} ({sa[k]} → {sb[k]}): status and metric changes may come "
                         f"from {why}, not from the renderer")
    if sa["expectations"] != sb["expectations"]:
        notes.append(f"the runs differ in expectations ({sa['expectations']} → {sb['expectations']}); compare "
                     f"uses the recorded statuses, so this changes no category")
    va, vb = ra.run.get("versions") or {}, rb.run.get("versions") or {}
    for name in sorted(set(va) | set(vb)):
        if va.get(name) != vb.get(name):
            notes.append(f"version of {name}: {va.get(name)} → {vb.get(name)}")
    for backend, driver in rb.columns:
        da = (ra.column_info(backend, driver).get("describe") or {})
        db = (rb.column_info(backend, driver).get("describe") or {})
        for k in ("renderer", "version"):
            if da.get(k) and db.get(k) and da[k] != db[k]:
                notes.append(f"{backend}/{driver} {k}: {da[k]} → {db[k]}")
    return notes


def compare_runs(dir_a, dir_b) -> dict:
    """Compare results folder A (before) with B (after); see the module docstring.

    Returns {"a": {...}, "b": {...}, "notes": [...], "regressions": [...], "fixes": [...],
    "enabled": [...], "disabled": [...], "new": [...], "removed": [...],
    "changed_metrics": [...], "unchanged": int, "counts": {category: n}}. Every entry has
    feature, backend, driver, column and, where they apply, before/after statuses, the worst
    metrics of each side, reason, replay and (changed_metrics) changes = {metric: [a, b]}.
    """
    ra, rb = load_results(dir_a), load_results(dir_b)
    if not set(ra.rows) & set(rb.rows):
        common = set(ra.columns) & set(rb.columns)
        names = lambda res: ", ".join(f"{b}/{d}" for b, d in res.columns) or "none"
        what = (f"no feature in common on {', '.join(sorted(f'{b}/{d}' for b, d in common))}" if common else
                f"no backend/driver column in common ({dir_a}: {names(ra)}; {dir_b}: {names(rb)})")
        raise ResultsError(f"compare: nothing to compare, {what}")
    out = {c: [] for c in CATEGORIES}
    unchanged = 0
    for key in list(dict.fromkeys(list(ra.rows) + list(rb.rows))):
        a, b = ra.rows.get(key), rb.rows.get(key)
        if a is None:
            out["new"].append(_entry(key, b=b))
            continue
        if b is None:
            out["removed"].append(_entry(key, a=a))
            continue
        sa, sb = _raw(a), _raw(b)
        if sa == sb:
            changes = _metric_changes(a, b)
            if changes:
                e = _entry(key, a, b)
                e["changes"] = changes
                out["changed_metrics"].append(e)
            else:
                unchanged += 1
        elif _judged(sa) and _judged(sb):
            out["regressions" if cres.rank(sb) > cres.rank(sa) else "fixes"].append(_entry(key, a, b))
        elif _judged(sb):
            out["enabled"].append(_entry(key, a, b))
        else:
            out["disabled"].append(_entry(key, a, b))
    out["regressions"].sort(key=lambda e: (-cres.rank(e["after"]), e["feature"], e["column"]))
    out["fixes"].sort(key=lambda e: (cres.rank(e["after"]), e["feature"], e["column"]))
    out.update(a=_side(ra), b=_side(rb), notes=_notes(ra, rb), unchanged=unchanged,
               counts={c: len(out[c]) for c in CATEGORIES})
    return out


def _metrics_text(e: dict) -> str:
    wa, wb = e.get("before_worst") or {}, e.get("after_worst") or {}
    parts = []
    one_side = "before" not in e or "after" not in e
    for name, fmt in (("ssim", "{:.4f}"), ("bad_pixels", "{:g}")):
        if name in wa or name in wb:
            va = fmt.format(wa[name]) if name in wa else "–"
            vb = fmt.format(wb[name]) if name in wb else "–"
            label = "worst ssim" if name == "ssim" else "bad px"
            if one_side:
                parts.append(f"{label} {vb if 'after' in e else va}")
            else:
                parts.append(f"{label} {va} → {vb}" if va != vb else f"{label} {vb}")
    return ", ".join(parts)


def format_comparison(result: dict) -> str:
    """The comparison for a terminal: counts, then one line per changed row, worst first."""
    c = result["counts"]
    lines = [f"compare {result['a']['path']} → {result['b']['path']}",
             "  " + "   ".join(f"{name.replace('_', ' ')}: {c[name]}" for name in CATEGORIES)
             + f"   unchanged: {result['unchanged']}"]
    for note in result["notes"]:
        lines.append(f"  note: {note}")
    rows = [e for cat in CATEGORIES for e in result[cat]]
    fw = max([len(e["feature"]) for e in rows] + [7])
    cw = max([len(e["column"]) for e in rows] + [14])
    for cat in CATEGORIES:
        entries = result[cat]
        if not entries:
            continue
        lines.append(f"{cat.replace('_', ' ')} ({len(entries)}):")
        for e in entries:
            if cat == "new":
                change = f"new: {e['after']}"
            elif cat == "removed":
                change = f"was: {e['before']}"
            else:
                change = f"{e['before']} → {e['after']}" if e["before"] != e["after"] else e["after"]
            line = f"  {e['feature']:<{fw}}  {e['column']:<{cw}}  {change:<18}  {_metrics_text(e)}".rstrip()
            lines.append(line)
            if cat == "regressions" and e.get("replay"):
                lines.append(f"  {'':<{fw}}  replay: {e['replay']}")
    if not rows:
        lines.append("no differences")
    return "\n".join(lines)


def write_compare_html(result: dict, path) -> Path:
    """Write the comparison as one offline HTML page; links to each side's feature pages are
    relative to where the page is written."""
    from reports.html import environment, feature_page_name, href
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)

    def link(side: str, e: dict):
        folder = Path(result[side]["path"])
        page = feature_page_name(e["feature"], e["backend"], e["driver"])
        if not (folder / page).is_file():
            return None
        rel = os.path.relpath((folder / page).resolve(), path.parent.resolve())
        return href(rel)

    sections = []
    for cat in CATEGORIES:
        entries = []
        for e in result[cat]:
            entries.append(dict(e, href_a=link("a", e) if "before" in e else None,
                                href_b=link("b", e) if "after" in e else None, metrics=_metrics_text(e)))
        sections.append({"name": cat, "title": cat.replace("_", " "), "entries": entries})
    html = environment().get_template("compare.html").render(page="compare", root=None, notes=result["notes"],
                                                             result=result, sections=sections,
                                                             status_class=st.css_class)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(html, encoding="utf-8")
    tmp.replace(path)
    return path
