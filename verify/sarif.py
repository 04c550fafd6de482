"""SARIF 2.1.0 for CI systems and editors: one run, one rule per property, one result per claim or
built-in property, located at its source span (lines and columns in Unicode code points).

Status → SARIF: pass → kind ``pass``; fail → kind ``fail`` with level ``error`` for a claim and ``warning``
for a built-in property; error (undecided) → kind ``fail``, level ``warning``; skipped → kind ``notApplicable``
(the property was not evaluated; the message says why). Kinds other than ``fail`` carry level ``none``, as
the standard requires. Each result's ``properties`` repeat the verifier's own status and counterexample.
"""
from __future__ import annotations

import json
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path, PurePosixPath
from urllib.parse import quote

from verify.result import Report, Result, Status

SARIF_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"


def _version() -> str:
    try:
        return version("motion-grammar")
    except PackageNotFoundError:  # pragma: no cover - source tree without installation
        return "0+unknown"


def artifact_uri(path: str) -> str:
    """A URI reference for a source path: relative paths stay relative (POSIX), absolute become file URIs."""
    p = Path(path)
    if p.is_absolute():
        return p.as_uri()
    return quote(str(PurePosixPath(*p.parts)) if p.parts else path, safe="/:@-._~")


def _level_kind(r: Result) -> tuple[str, str]:
    if r.status is Status.PASS:
        return "none", "pass"
    if r.status is Status.SKIPPED:
        return "none", "notApplicable"
    if r.status is Status.FAIL and r.origin == "claim":
        return "error", "fail"
    return "warning", "fail"


def to_sarif(report: Report) -> dict:
    rules = list(report.rules)
    known = {r.id for r in rules}
    for res in report.results:  # a provider may report a rule it did not declare (an unknown property)
        if res.rule not in known:
            from verify.result import Rule
            rules.append(Rule(res.rule, f"property {res.rule}"))
            known.add(res.rule)
    index = {r.id: i for i, r in enumerate(rules)}
    results = []
    for res in report.results:
        level, kind = _level_kind(res)
        text = res.message
        if res.counterexample is not None and res.status is Status.FAIL:
            text += f" (counterexample: {' '.join(res.counterexample) or 'ε'})"
        span = res.span
        results.append({
            "ruleId": res.rule,
            "ruleIndex": index[res.rule],
            "kind": kind,
            "level": level,
            "message": {"text": text},
            "locations": [{"physicalLocation": {
                "artifactLocation": {"uri": artifact_uri(span.file)},
                "region": {"startLine": span.line, "startColumn": span.column,
                           "endLine": span.end_line, "endColumn": max(span.end_column, span.column)},
            }}],
            "properties": {"status": res.status.value, "origin": res.origin, "claim": res.claim_text,
                           "subject": res.subject,
                           "counterexample": list(res.counterexample) if res.counterexample is not None else None},
        })
    driver = {
        "name": "mgc verify",
        "version": _version(),
        "rules": [{"id": r.id, "name": r.id.replace(".", "_"), "shortDescription": {"text": r.summary},
                   "fullDescription": {"text": f"{r.summary}. Claim form: {r.claim_form}" if r.claim_form
                                       else r.summary},
                   "defaultConfiguration": {"level": "error"}} for r in rules],
    }
    return {
        "$schema": SARIF_SCHEMA,
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": driver},
            "columnKind": "unicodeCodePoints",
            "artifacts": [{"location": {"uri": artifact_uri(report.source)}}],
            "results": results,
        }],
    }


def render_sarif(report: Report) -> str:
    return json.dumps(to_sarif(report), ensure_ascii=False, indent=2) + "\n"
