"""junit.xml for CI: one testsuite per backend × driver column, one testcase per case.

    <testsuites name="conformance" tests= failures= errors= skipped= time=>
      <testsuite name="conformance.moderngl.llvmpipe" ...>
        <properties> backend, driver, renderer, version, seed </properties>
        <testcase classname="conformance.moderngl.llvmpipe.depth.test" name="search" time=...>
          <failure message="fail: 12 bad px, worst ssim 0.9123, ...; replay: conformance replay ...">
            reason, metrics, replay command, minimal scene, feature page
          </failure>

A case is a directed case, the search or the bias verdict of a cell (conformance.results.cases);
its classname is the column's followed by the feature id, so the feature is the class and CI tools
that ignore suite names still keep columns apart. A folder without records (a bare summary) gets
one testcase per feature row, classname the column's, as before cases existed.

A case judged under several profiles (--profile exact,gl) gets <properties> on its testcase,
`profile.NAME` = that profile's verdict, and its reason starts "[exact fail · gl pass]"; the
testcase's outcome is the primary (first) profile's.

Mapping (docs/reports.md): fail, timeout, crash, unexpected-pass → <failure> (type = the status);
error (the harness failed) → <error>; unsupported, skip → <skipped>; pass, warn, flake and
expected-fail pass, the last three with a <system-out> note saying what was recorded.
"""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

from reports.html import _row_replay, feature_page_name
from reports.load import load_results
from reports.statuses import profile_verdicts, verdict_line
from conformance.results.cases import record_case

FAILURE = ("fail", "timeout", "crash", "unexpected-pass")
ERROR = ("error",)
SKIPPED = ("unsupported", "skip")
NOTED = ("warn", "flake", "expected-fail")

# XML 1.0 forbids most control characters even when escaped; a reason that carries a backend's
# raw stderr may contain them.
_INVALID_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def clean(text) -> str:
    return _INVALID_XML.sub("\ufffd", "" if text is None else str(text))


def _part(text: str) -> str:
    """A classname component: dots would split the hierarchy CI tools show."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", text) or "_"


def classname(backend: str, driver: str) -> str:
    return f"conformance.{_part(backend)}.{_part(driver)}"


def metric_summary(row: dict) -> str:
    w = row.get("worst") or {}
    parts = []
    if "bad_pixels" in w:
        parts.append(f"{w['bad_pixels']:g} bad px")
    if "ssim" in w:
        parts.append(f"worst ssim {w['ssim']:.4f}")
    if "max_abs" in w:
        parts.append(f"max abs {w['max_abs']:.4f}")
    if "depth_bad_pixels" in w:
        parts.append(f"{w['depth_bad_pixels']:g} bad depth px")
    return ", ".join(parts)


def _row_seconds(records) -> float:
    total = 0.0
    for r in records:
        for v in (r.get("timings") or {}).values():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                total += v
    return total


def _worst(records) -> dict:
    """The worst of the metrics the failure message names, over some records."""
    worst = {}
    for r in records:
        for name, value in (r.get("metrics") or {}).items():
            if name in ("bad_pixels", "ssim", "max_abs", "depth_bad_pixels") and isinstance(value, (int, float)):
                worst[name] = min(worst.get(name, value), value) if name == "ssim" else max(worst.get(name, value), value)
    return worst


def _testcase(suite, cname: str, name: str, row: dict, seconds: float, metrics: str, replay, page: str, counts: dict):
    """One testcase for a case row (or, for a folder without records, a feature row)."""
    case = ET.SubElement(suite, "testcase", classname=cname, name=name, time=f"{seconds:.3f}")
    counts["tests"] += 1
    counts["time"] += seconds
    props = ET.SubElement(case, "properties")
    if row.get("actual_status"):   # mapped by an expectation: the reported status and the truth
        ET.SubElement(props, "property", name="status", value=clean(row["status"]))
        ET.SubElement(props, "property", name="recorded", value=clean(row["actual_status"]))
    for name, verdict in profile_verdicts(row):      # judged under several profiles: each one's verdict
        ET.SubElement(props, "property", name=f"profile.{name}", value=clean(verdict))
        why = ((row.get("profiles") or {}).get(name) or {}).get("reason") or ""
        if verdict == "fail" and "[gl rule:" in why:       # the rule a gl failure breaks
            ET.SubElement(props, "property", name=f"profile.{name}.rule", value=clean(why))
    if not len(props):
        case.remove(props)
    status = row["status"]
    reason = clean(row.get("reason") or "")
    if verdict_line(row):
        reason = clean(f"[{verdict_line(row)}] ") + reason
    if status in FAILURE:
        head = status if status != "unexpected-pass" else \
            "unexpected pass (the expectations file says it fails: update it)"
        message = "; ".join(p for p in (f"{head}: {metrics}" if metrics else head, reason,
                                        f"replay: {replay}" if replay else "") if p)
        body = "\n".join(p for p in (
            f"status: {status}" + (f" (recorded {row['actual_status']})" if row.get("actual_status") else ""),
            f"reason: {reason}" if reason else "", f"metrics: {metrics}" if metrics else "",
            f"examples: {row.get('examples')}", f"replay: {replay}" if replay else "",
            f"minimal scene: {row['minimal_scene']}" if row.get("minimal_scene") else "",
            f"expectation: {clean(row['expectation_reason'])}" if row.get("expectation_reason") else "",
            f"report: {page}") if p)
        el = ET.SubElement(case, "failure", message=clean(message), type=status)
        el.text = clean(body)
        counts["failures"] += 1
    elif status in ERROR:
        el = ET.SubElement(case, "error", message=clean(f"harness error: {reason}"), type="error")
        el.text = clean("\n".join(p for p in (reason, f"replay: {replay}" if replay else "",
                                               f"report: {page}") if p))
        counts["errors"] += 1
    elif status in SKIPPED:
        ET.SubElement(case, "skipped", message=clean(f"{status}: {reason}" if reason else status))
        counts["skipped"] += 1
    elif status in NOTED:
        note = {"warn": "quality warning (relaxed tier)",
                "flake": f"flaky: recorded {row.get('actual_status') or status}",
                "expected-fail": f"expected failure: recorded {row.get('actual_status') or 'fail'}"}[status]
        out = ET.SubElement(case, "system-out")
        out.text = clean("\n".join(p for p in (
            note, f"expectation: {row['expectation_reason']}" if row.get("expectation_reason") else "",
            f"reason: {reason}" if reason else "", f"metrics: {metrics}" if metrics else "",
            f"replay: {replay}" if replay else "", f"report: {page}") if p))


def build_junit(res) -> ET.Element:
    root = ET.Element("testsuites", name="conformance")
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0, "time": 0.0}
    features = res.feature_ids
    for backend, driver in res.columns:
        cname = classname(backend, driver)
        suite = ET.SubElement(root, "testsuite", name=cname)
        info = res.column_info(backend, driver)
        props = ET.SubElement(suite, "properties")
        describe = info.get("describe") or {}
        for k, v in (("backend", backend), ("driver", driver), ("renderer", describe.get("renderer")),
                     ("version", describe.get("version")), ("seed", res.run.get("seed")),
                     ("unavailable", info.get("unavailable"))):
            if v not in (None, ""):
                ET.SubElement(props, "property", name=k, value=clean(v))
        counts = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0, "time": 0.0}
        for fid in features:
            key = (fid, backend, driver)
            row = res.rows.get(key)
            if row is None:
                continue          # not run in this column: nothing to report (the HTML says "not run")
            records = res.records.get(key, [])
            page = feature_page_name(*key)
            case_rows = res.cases.get(key)
            if not case_rows:     # a folder without records: the feature row is the one testcase
                seconds = _row_seconds(records)
                _testcase(suite, cname, fid, row, seconds, metric_summary(row), _row_replay(res, key), page, counts)
                continue
            for case in case_rows:
                mine = [r for r in records if record_case(r) == case["name"]]
                seconds = _row_seconds(mine)
                replay = case.get("replay") or next((r.get("replay") for r in mine if r.get("status") == case.get(
                    "actual_status", case["status"]) and r.get("replay")), None)
                _testcase(suite, f"{cname}.{fid}", case["name"], case, seconds, metric_summary({"worst": _worst(mine)}),
                          replay, page, counts)
        for k in ("tests", "failures", "errors", "skipped"):
            suite.set(k, str(counts[k]))
            totals[k] += counts[k]
        suite.set("time", f"{counts['time']:.3f}")
        totals["time"] += counts["time"]
        if res.run.get("started"):
            suite.set("timestamp", clean(res.run["started"]))
        if res.run.get("host"):
            suite.set("hostname", clean(res.run["host"]))
        if not len(props):
            suite.remove(props)
    for k in ("tests", "failures", "errors", "skipped"):
        root.set(k, str(totals[k]))
    root.set("time", f"{totals['time']:.3f}")
    return root


def write_junit(out_dir, expectations=None, path=None) -> Path:
    """Write ``junit.xml`` into the results folder (or to ``path``); returns the path written."""
    res = load_results(out_dir, expectations=expectations)
    root = build_junit(res)
    ET.indent(root)
    target = Path(path) if path else Path(out_dir) / "junit.xml"
    tmp = target.with_name(target.name + ".tmp")
    ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    tmp.replace(target)
    return target
