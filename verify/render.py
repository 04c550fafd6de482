"""Render a `Report` as text (for people), JSON, SARIF 2.1.0 or one self-contained HTML page."""
from __future__ import annotations

import json

from verify.result import Report, Result, Status

FORMATS = ("text", "json", "sarif", "html")

_MARK = {Status.PASS: "PASS", Status.FAIL: "FAIL", Status.ERROR: "ERROR", Status.SKIPPED: "SKIP"}


def _line(r: Result) -> list[str]:
    where = f"{r.span.file}:{r.span.line}:{r.span.column}"
    out = [f"{_MARK[r.status]:5} {where}: {r.claim_text}", f"      {r.message}"]
    if r.counterexample is not None and r.status is Status.FAIL:
        shown = " ".join(r.counterexample) if r.counterexample else "ε (the empty string)"
        out.append(f"      counterexample: {shown}")
    return out


def render_text(report: Report) -> str:
    """Claims first, then built-in properties; a summary line; failing built-ins do not fail the run
    unless it is strict."""
    lines = [f"verify {report.domain} ({report.source})"]
    claims = [r for r in report.results if r.origin == "claim"]
    builtins = [r for r in report.results if r.origin == "builtin"]
    if claims:
        lines.append("claims:")
        for r in claims:
            lines += ["  " + x for x in _line(r)]
    if builtins:
        lines.append("built-in properties:")
        for r in builtins:
            lines += ["  " + x for x in _line(r)]
    s = report.summary()
    lines.append(f"{len(report.results)} result(s): {s['pass']} passed, {s['fail']} failed, {s['error']} "
                 f"undecided, {s['skipped']} not evaluated — {'OK' if report.ok else 'FAILED'}")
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
