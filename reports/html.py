"""The HTML report: index.html (the matrix), one page per feature × column, run.html.

Everything is offline and relative: inline CSS, a few lines of inline JS to sort tables, images
linked by paths relative to the results folder, so the folder can be moved, zipped or served
as static files. What each page shows: docs/reports.md.
"""
from __future__ import annotations

import json
import re
import shlex
import statistics
from pathlib import Path
from urllib.parse import quote

import jinja2

from conformance.results import pictures
from conformance.results import schema as cres
from conformance.results.cases import record_case
from conformance.results.expectations import is_unexpected
from reports import lecture
from reports import statuses as st
from reports.catalogue import feature_metadata
from reports.load import Results, load_results
from reports.plots import draw_plots, plot_series

TEMPLATES = Path(__file__).parent / "templates"
FEATURES_DIR = "features"
PLOTS_DIR = "features/plots"
IMAGE_KINDS = ("reference", "output", "diff", "mask")
IMAGE_CAPTIONS = {"reference": "reference (ideal)", "output": "backend output",
                  "diff": "error heat map (bad pixels cyan)", "mask": "tolerance (colour scale) and ambiguity (white)"}
WORST_SHOWN = 3              # worst examples with pictures on a feature page
SCENE_JSON_LIMIT = 200_000   # characters of scene JSON embedded in a page; the file is linked anyway
TABLE_METRICS = ("ssim", "bad_pixels", "max_abs", "mean_abs", "psnr")


# ---------------------------------------------------------------- formatting

def fmt(value, digits: int = 4) -> str:
    """A metric for people: '–' when absent, integers as integers, floats to ``digits``."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if value != value:
            return "nan"
        if value in (float("inf"), float("-inf")):
            return "∞" if value > 0 else "−∞"
        if value == 0:
            return "0"
        if value.is_integer() and abs(value) >= 1 and digits <= 0:
            return str(int(value))
        return f"{value:.{digits}f}"
    return str(value)


def pct(fraction) -> str:
    return "n/a" if fraction is None else f"{100.0 * fraction:.0f}%"


def pct1(fraction) -> str:
    """A fraction as a percentage with one decimal, '–' when absent."""
    return "–" if not isinstance(fraction, (int, float)) else f"{100.0 * fraction:.1f}%"


def sort_key(value) -> str:
    """data-sort attribute: numbers as numbers, absent as empty (sorted last)."""
    if isinstance(value, bool) or value is None:
        return ""
    if isinstance(value, (int, float)):
        return repr(float(value)) if value == value else ""
    return str(value)


def _json_value(value) -> str:
    """A JSON value on one line when short, indented when long."""
    text = json.dumps(value, sort_keys=True, default=str)
    return text if len(text) <= 80 else json.dumps(value, indent=1, sort_keys=True, default=str)


def environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)),
                             autoescape=jinja2.select_autoescape(["html"], default=True),
                             trim_blocks=True, lstrip_blocks=True)
    env.filters.update(fmt=fmt, pct=pct, pct1=pct1, sortkey=sort_key, label=lambda s: st.LABELS.get(s, s),
                       stclass=st.css_class, severity=st.severity,
                       tojson_pretty=_json_value)
    env.globals.update(LABELS=st.LABELS, MEANING=st.MEANING, LEGEND=LEGEND)
    return env


LEGEND = ("pass", "warn", "fail", "timeout", "crash", "error", "expected-fail", "unexpected-pass", "flake",
          "unsupported", "skip", st.NOT_RUN)


# ---------------------------------------------------------------- names and links

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_name(text: str) -> str:
    return _UNSAFE.sub("_", text).strip("._") or "_"


def feature_page_name(feature: str, backend: str, driver: str) -> str:
    """Path of a feature page relative to the results folder:
    ``features/FEATURE__BACKEND-DRIVER.html`` with unsafe characters replaced by ``_``."""
    return f"{FEATURES_DIR}/{safe_name(feature)}__{safe_name(backend)}-{safe_name(driver)}.html"


def page_names(keys) -> dict:
    """{(feature, backend, driver): page path}, unique even when sanitised names collide."""
    names, used = {}, set()
    for key in keys:
        base = feature_page_name(*key)
        name, n = base, 1
        while name in used:
            n += 1
            name = base[:-len(".html")] + f"-{n}.html"
        used.add(name)
        names[key] = name
    return names


def href(rel_path: str, from_dir: str = "") -> str:
    """A URL for a path relative to the results folder, seen from a page in ``from_dir``."""
    up = "../" * (len(Path(from_dir).parts) if from_dir else 0)
    return up + quote(str(rel_path).replace("\\", "/"))


def column_id(backend: str, driver: str) -> str:
    return f"{backend}/{driver}"


# ---------------------------------------------------------------- the model

def _column_header(res: Results, backend: str, driver: str, row_statuses: list) -> dict:
    info = res.column_info(backend, driver)
    describe = info.get("describe") or {}
    ok, judged, frac = st.conformance(row_statuses)
    counts = {}
    for s in row_statuses:
        counts[s] = counts.get(s, 0) + 1
    title = " | ".join(str(x) for x in (describe.get("renderer"), describe.get("version")) if x)
    if info.get("unavailable"):
        title = f"unavailable: {info['unavailable']}"
    return {"backend": backend, "driver": driver, "id": column_id(backend, driver), "title": title,
            "conforming": ok, "judged": judged, "fraction": frac,
            "counts": sorted(counts.items(), key=lambda kv: -st.severity(kv[0])),
            "unavailable": info.get("unavailable") or ""}


def _cell(res: Results, pages: dict, key: tuple, from_dir: str = "") -> dict:
    row = res.rows.get(key)
    if row is None:
        return {"status": st.NOT_RUN, "href": None, "examples": None, "ssim": None, "title": st.MEANING[st.NOT_RUN],
                "bad_pixels": None}
    worst = cres.shown_worst(row)
    title = f"{key[0]} on {key[1]}/{key[2]}: {st.LABELS.get(row['status'], row['status'])}"
    if row.get("actual_status"):
        title += f" (actually {row['actual_status']})"
    if st.verdict_line(row):
        title += f" ({st.verdict_line(row)})"
    if row.get("reason"):
        title += f" — {row['reason']}"
    high = row.get("high_ambiguity_examples") or 0
    if high:
        title += (f" — {high} of {row.get('examples')} examples tested little (over "
                  f"{pct(_ambiguous_high(res))} of their pixels ambiguous; most: {pct(worst.get('ambiguous_fraction'))})")
    return {"status": row["status"], "href": href(pages[key], from_dir) if key in pages else None,
            "examples": row.get("examples"), "ssim": worst.get("ssim"), "bad_pixels": worst.get("bad_pixels"),
            "high_ambiguity": high, "title": title, "profiles": st.profile_verdicts(row)}


def _ambiguous_high(res: Results) -> float:
    """The threshold the summary was written with (today's for an older folder)."""
    value = res.summary.get("ambiguous_high")
    return value if isinstance(value, (int, float)) else cres.AMBIGUOUS_HIGH


def build_index(res: Results, metas: dict, pages: dict, anchors: set = frozenset()) -> dict:
    columns = res.columns
    families, unexpected = [], []
    by_family: dict = {}
    for fid, meta in metas.items():
        by_family.setdefault(meta["family"], []).append(fid)
    for family, fids in by_family.items():
        feats = []
        for fid in fids:
            cells = [_cell(res, pages, (fid, b, d)) for b, d in columns]
            feats.append({"id": fid, "section": metas[fid]["section"], "description": metas[fid]["description"],
                          "sections": lecture.links(metas[fid]["section"], anchors), "cells": cells})
        roll = []
        for ci in range(len(columns)):
            child = [f["cells"][ci]["status"] for f in feats]
            status = st.rollup(child)
            bad = sum(1 for s in child if s != st.NOT_RUN and st.severity(s) > st.severity("pass"))
            roll.append({"status": status, "features": len(child), "not_ok": bad})
        families.append({"name": family, "features": feats, "rollup": roll,
                         "sections": sorted({metas[f]["section"] for f in fids if metas[f]["section"]})})
    for key, row in res.rows.items():
        if is_unexpected(row["status"]) or row["status"] in ("flake", "expected-fail"):
            unexpected.append({"feature": key[0], "column": column_id(key[1], key[2]), "status": row["status"],
                               "reason": row.get("reason") or "", "expectation_reason": row.get("expectation_reason"),
                               "actual_status": row.get("actual_status"),
                               "replay": _row_replay(res, key), "href": href(pages[key]) if key in pages else None,
                               "minimal_triangles": row.get("minimal_triangles"),
                               "unexpected": is_unexpected(row["status"])})
    unexpected.sort(key=lambda u: (not u["unexpected"], -st.severity(u["status"]), u["feature"], u["column"]))
    headers = [_column_header(res, b, d, [res.rows[(fid, b, d)]["status"] if (fid, b, d) in res.rows else st.NOT_RUN
                                          for fid in metas]) for b, d in columns]
    return {"columns": headers, "families": families, "problems": unexpected,
            "ambiguous_high": _ambiguous_high(res), "lecture": bool(anchors)}


def _row_replay(res: Results, key: tuple):
    row = res.rows.get(key) or {}
    if row.get("replay"):
        return row["replay"]
    raw = row.get("actual_status", row.get("status"))
    for rec in res.records.get(key, []):
        if rec.get("status") == raw and rec.get("replay"):
            return rec["replay"]
    return None


def _local_replay(record: dict):
    """The replay command with the scene path relative to the results folder."""
    cmd, scene = record.get("replay"), (record.get("artefacts") or {}).get("scene")
    if not cmd or not scene:
        return None
    try:
        tokens = shlex.split(cmd)
    except ValueError:
        return None
    changed = [scene if t.replace("\\", "/").endswith(scene) else t for t in tokens]
    return shlex.join(changed) if changed != tokens else None


def _images(res: Results, record: dict, from_dir: str, suffix: str = "") -> list:
    """The example's pictures (suffix "_zoom": the crops around its bad pixels)."""
    arts = record.get("artefacts") or {}
    out = []
    for kind in IMAGE_KINDS:
        rel = arts.get(kind + suffix)
        if not rel:
            continue
        exists = (res.path / rel).is_file()
        out.append({"kind": kind + suffix, "caption": IMAGE_CAPTIONS[kind], "path": rel,
                    "href": href(rel, from_dir) if exists else None})
    return out


def _zoom(record: dict):
    """The crop's box for the page: caption and the outline drawn over the full pictures (in %)."""
    zoom = record.get("zoom")
    if not isinstance(zoom, dict) or not isinstance(zoom.get("box"), list) or len(zoom["box"]) != 4:
        return None
    x0, y0, x1, y1 = zoom["box"]
    w, h = (zoom.get("size") or [None, None])[:2]
    view = {"box": zoom["box"], "scale": zoom.get("scale"), "around": zoom.get("around") or "bad pixels",
            "caption": f"columns {x0}–{x1 - 1}, rows {y0}–{y1 - 1}"}
    if isinstance(w, int) and isinstance(h, int) and w > 0 and h > 0:
        view["outline"] = (f"left:{100 * x0 / w:.3f}%;top:{100 * y0 / h:.3f}%;"
                           f"width:{100 * (x1 - x0) / w:.3f}%;height:{100 * (y1 - y0) / h:.3f}%")
    return view


def _scene_json(res: Results, rel):
    if not rel:
        return None, None
    path = res.path / rel
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None, f"{rel}: missing"
    try:
        text = json.dumps(json.loads(text), indent=1)
    except json.JSONDecodeError:
        pass
    note = None
    if len(text) > SCENE_JSON_LIMIT:
        text, note = text[:SCENE_JSON_LIMIT], f"first {SCENE_JSON_LIMIT} characters shown; the file has all of it"
    return text, note


def _debug(res: Results, record: dict, from_dir: str):
    """What the backend gave its driver for this example (artefacts' debug, Frame.debug): a list
    of (title, text) and the file's link, or None where the backend attached nothing."""
    rel = (record.get("artefacts") or {}).get("debug")
    if not rel:
        return None
    try:
        sections = json.loads((res.path / rel).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return {"sections": [], "href": None, "missing": rel}
    if not isinstance(sections, dict):
        return {"sections": [], "href": None, "missing": rel}
    return {"sections": [(str(k), str(v)[:SCENE_JSON_LIMIT]) for k, v in sections.items()],
            "href": href(rel, from_dir), "missing": None}


def _example_view(res: Results, record: dict, from_dir: str, index: int) -> dict:
    metrics = record.get("metrics") or {}
    scene = (record.get("artefacts") or {}).get("scene")
    return {"index": index, "status": record.get("status", ""), "phase": record.get("phase", ""),
            "name": record.get("name", ""), "reason": record.get("reason") or "", "score": record.get("score"),
            "traceback": record.get("traceback") or "",
            "metrics": {m: metrics.get(m) for m in TABLE_METRICS}, "all_metrics": metrics,
            "scene": scene, "scene_href": href(scene, from_dir) if scene and (res.path / scene).is_file() else None,
            "scene_hash": record.get("scene_hash", ""), "replay": record.get("replay"),
            "local_replay": _local_replay(record), "images": _images(res, record, from_dir),
            "zoom_images": _images(res, record, from_dir, "_zoom"), "zoom": _zoom(record),
            "ambiguous": metrics.get("ambiguous_fraction"), "high_ambiguity": cres.high_ambiguity(record),
            "debug": _debug(res, record, from_dir), "case": record_case(record), "labels": []}


def _minimal_record(row: dict, records: list):
    want = row.get("minimal_scene")
    if want:
        for rec in reversed(records):
            if (rec.get("artefacts") or {}).get("scene") == want:
                return rec
    minimal = [r for r in records if r.get("phase") == "minimal"]
    return minimal[-1] if minimal else None


def build_feature_page(res: Results, key: tuple, meta: dict, plot_rel, anchors: set = frozenset()) -> dict:
    row = res.rows[key]
    records = res.records.get(key, [])
    examples = [_example_view(res, r, FEATURES_DIR, i + 1) for i, r in enumerate(records)]
    minimal_rec = _minimal_record(row, records)
    minimal = None
    if minimal_rec is not None:
        minimal = _example_view(res, minimal_rec, FEATURES_DIR, records.index(minimal_rec) + 1)
        minimal["scene_json"], minimal["scene_note"] = _scene_json(res, minimal["scene"])
    # The worst examples that have pictures, worst status first, then the judge's score; then the
    # lowest-SSIM and the most ambiguous example, which always have pictures (scores tie among
    # passes, so the score alone would often show neither). One block per scene, with every
    # label that applies.
    ranked = sorted((e for e in examples if e["images"]),
                    key=lambda e: (-st.severity(e["status"]), -(e["score"] or 0.0), e["index"]))
    worst, shown = [], {minimal["scene_hash"]: minimal} if minimal else {}
    for e in ranked:
        if e["scene_hash"] in shown:
            continue
        shown[e["scene_hash"]] = e
        e["labels"].append(f"worst {len(worst) + 1}")
        worst.append(e)
        if len(worst) == WORST_SHOWN:
            break
    for label, rec in (("lowest SSIM", cres.lowest_ssim_record(records)),
                       ("most ambiguous", cres.most_ambiguous_record(records))):
        if rec is None:
            continue
        e = examples[next(i for i, r in enumerate(records) if r is rec)]
        if e["scene_hash"] not in shown:
            shown[e["scene_hash"]] = e
            worst.append(e)
        shown[e["scene_hash"]]["labels"].append(label)
    if minimal is None and worst:
        worst[0]["scene_json"], worst[0]["scene_note"] = _scene_json(res, worst[0]["scene"])
    info = res.column_info(key[1], key[2])
    policy = meta.get("policy")
    policy_rows = []
    if policy:
        policy_rows = [(k, v) for k, v in policy.items() if k != "reasons"]
    timings = {}
    for r in records:
        for k, v in (r.get("timings") or {}).items():
            if isinstance(v, (int, float)):
                timings[k] = timings.get(k, 0.0) + v
    amb = [e["ambiguous"] for e in examples if isinstance(e["ambiguous"], (int, float))]
    ambiguity = {"median": statistics.median(amb) if amb else None, "max": max(amb) if amb else None,
                 "high": sum(1 for e in examples if e["high_ambiguity"]), "judged": len(amb),
                 "threshold": _ambiguous_high(res)}
    return {"feature": key[0], "backend": key[1], "driver": key[2], "column": column_id(key[1], key[2]),
            "sections": lecture.links(meta.get("section", ""), anchors, FEATURES_DIR),
            "ambiguity": ambiguity, "mask_legend": pictures.mask_legend(), "heat_scale": pictures.HEAT_SCALE,
            "heat_gradient": "linear-gradient(to right, " + ", ".join(pictures.heat_legend()) + ")",
            "meta": meta, "row": row, "status": row["status"], "actual_status": row.get("actual_status"),
            "profiles": [dict(row["profiles"][name], name=name) for name, _ in st.profile_verdicts(row)],
            "policy_rows": policy_rows, "policy_reasons": (policy or {}).get("reasons") or "",
            "examples": examples, "minimal": minimal, "worst": worst, "counts": sorted(
                (row.get("counts") or {}).items(), key=lambda kv: -st.severity(kv[0])),
            "worst_metrics": row.get("worst") or {}, "median_metrics": row.get("median") or {},
            "plot": href(plot_rel, FEATURES_DIR) if plot_rel else None, "column_info": info,
            "replay": _row_replay(res, key), "timings": timings, "cases": res.cases.get(key, [])}


# ---------------------------------------------------------------- the plot


# ---------------------------------------------------------------- run page

def build_run_page(res: Results) -> dict:
    run = res.run
    columns = []
    for c in run.get("columns", []) or []:
        if isinstance(c, dict):
            columns.append({"id": column_id(str(c.get("backend")), str(c.get("driver"))), "spec": c.get("spec"),
                            "describe": c.get("describe") or {}, "precision": c.get("precision") or {},
                            "unavailable": c.get("unavailable") or ""})
    known = {c["id"] for c in columns}
    for b, d in res.columns:
        if column_id(b, d) not in known:
            columns.append({"id": column_id(b, d), "spec": None, "describe": {}, "precision": {}, "unavailable": ""})
    facts = [(k, run.get(k)) for k in ("started", "finished", "duration_s", "seed", "examples", "size",
                                       "timeout_s", "host", "platform") if k in run]
    argv = run.get("argv")
    command = ("conformance " + shlex.join(str(a) for a in argv)) if isinstance(argv, list) else None
    return {"run": run, "facts": facts, "versions": sorted((run.get("versions") or {}).items()),
            "columns": columns, "command": command, "features": run.get("features") or [],
            "reference": run.get("reference") or {}, "notes": res.notes,
            "expectations": res.summary.get("expectations")}


# ---------------------------------------------------------------- writing

def _write(path: Path, text: str):
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def write_html(out_dir, features: dict | None = None, expectations=None, plots: bool = True) -> list:
    """Write index.html, run.html and features/*.html (with features/plots/*.png) into the
    results folder ``out_dir``; returns the paths written, relative to it.

    features: {id: {"family", "section", "description", "policy" (dict)}} to use instead of the
        registry (conformance.features); features it lacks get a guessed family.
    expectations: a conformance.results.expectations.Expectations to map statuses by (a report of an
        old run against a new baseline).
    Raises reports.ResultsError when the folder is not a readable results folder.
    """
    out = Path(out_dir)
    res = load_results(out, expectations=expectations)
    metas = feature_metadata(res.feature_ids, features)
    pages = page_names(list(res.rows))
    env = environment()
    common = {"title_run": _run_title(res), "notes": res.notes}
    written = []
    lecture_html, anchors = lecture.render()
    if lecture_html is not None:
        _write(out / lecture.PAGE, env.get_template("lecture.html").render(
            page="lecture", root="", body=lecture_html, **common))
        written.append(lecture.PAGE)
    index = build_index(res, metas, pages, anchors)
    _write(out / "index.html", env.get_template("index.html").render(
        page="index", root="", index=index, run=res.run, summary=res.summary, **common))
    written.append("index.html")
    _write(out / "run.html", env.get_template("run.html").render(page="run", root="", info=build_run_page(res),
                                                                  **common))
    written.append("run.html")
    plot_rels = {}
    if plots:
        jobs = [(plot_series(res.records.get(key, [])), str(out / f"{PLOTS_DIR}/{Path(page).stem}.png"),
                 ((metas.get(key[0]) or {}).get("policy") or {}).get("ssim_min")) for key, page in pages.items()]
        for key, page, drawn in zip(pages, pages.values(), draw_plots(jobs)):
            if drawn:
                plot_rels[key] = f"{PLOTS_DIR}/{Path(page).stem}.png"
                written.append(plot_rels[key])
    for key, page in pages.items():
        meta = metas.get(key[0])
        model = build_feature_page(res, key, meta, plot_rels.get(key), anchors)
        _write(out / page, env.get_template("feature.html").render(page="feature", root="../", f=model, **common))
        written.append(page)
    return written


def _run_title(res: Results) -> str:
    run = res.run
    parts = [f"seed {run['seed']}" if "seed" in run else None,
             f"{run['examples']} examples" if "examples" in run else None,
             str(run.get("started", "")) or None]
    return " · ".join(p for p in parts if p)
