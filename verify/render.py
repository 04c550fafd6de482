"""Render a `Report` as text (for people), JSON, SARIF 2.1.0 or one self-contained HTML page."""
from __future__ import annotations

import json

from verify.result import Report, Result, Status

FORMATS = ("text", "json", "sarif", "html")

_MARK = {"pass": "PASS", "failure": "FAIL", "warning": "WARN"}
"""The mark of a result is how it counts for the run (`Report.verdict`): a line marked FAIL always makes the
run FAILED, and a WARN line never does."""

_STATUS = {Status.PASS: "", Status.FAIL: "", Status.ERROR: "undecided: ", Status.SKIPPED: "not evaluated: "}


def _line(report: Report, r: Result) -> list[str]:
    where = f"{r.span.file}:{r.span.line}:{r.span.column}"
    out = [f"{_MARK[report.verdict(r)]:5} {where}: {r.claim_text}", f"      {_STATUS[r.status]}{r.message}"]
    if r.counterexample is not None and r.status is Status.FAIL:
        shown = " ".join(r.counterexample) if r.counterexample else "ε (the empty string)"
        out.append(f"      counterexample: {shown}")
    return out


def render_text(report: Report) -> str:
    """Claims first, then built-in properties (source order); each marked PASS, FAIL or WARN by how it counts
    for the run; a summary line with the one verdict (`Report.headline`)."""
    lines = [f"verify {report.domain} ({report.source})"]
    claims = [r for r in report.results if r.origin == "claim"]
    builtins = [r for r in report.results if r.origin == "builtin"]
    if claims:
        lines.append("claims:")
        for r in claims:
            lines += ["  " + x for x in _line(report, r)]
    if builtins:
        lines.append("built-in properties:")
        for r in builtins:
            lines += ["  " + x for x in _line(report, r)]
    s = report.summary()
    lines.append(f"{len(report.results)} result(s): {s['pass']} passed, {s['fail']} failed, {s['error']} "
                 f"undecided, {s['skipped']} not evaluated — {report.headline()}")
    return "\n".join(lines) + "\n"


def render_json(report: Report) -> str:
    return json.dumps(report.to_json(), ensure_ascii=False, indent=2) + "\n"


def render(report: Report, fmt: str = "text") -> str:
    """The report in format `fmt` (one of `FORMATS`)."""
    if fmt == "text":
        return render_text(report)
    if fmt == "json":
        return render_json(report)
    if fmt == "sarif":
        from verify.sarif import render_sarif
        return render_sarif(report)
    if fmt == "html":
        from verify.html import render_html
        return render_html(report)
    raise ValueError(f"unknown report format {fmt!r} (known: {', '.join(FORMATS)})")
