"""SARIF 2.1.0 for CI systems and editors: one run, one rule per property, one result per claim or
built-in property, located at its source span (lines and columns in Unicode code points).

Levels follow how a result counts for the run (`Report.verdict`), as in the text and HTML reports: a failure
(a failed property, an undecided claim, with ``--strict`` anything not passing) is kind ``fail``, level
``error``; a warning (an undecided built-in) is kind ``fail``, level ``warning``; a property not evaluated is
``notApplicable`` and a pass ``pass``, both level ``none`` as the standard requires. Relative paths are
relative to the base id ``SRCROOT`` (`originalUriBaseIds`: the working directory of the run, as a file URI),
so a viewer finds the file wherever the log is opened. A counterexample is also a `codeFlows` thread flow:
one location per symbol or action (at the result's span), with the state it leads to where known. Each
result's ``properties`` repeat the verifier's own status, verdict and counterexample.
"""
from __future__ import annotations

import json
import os
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path, PurePosixPath
from urllib.parse import quote

from verify.result import Report, Result, Rule, Status

SARIF_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
BASE_ID = "SRCROOT"
"""The `uriBaseId` of relative artifact paths."""


def _version() -> str:
    try:
        return version("motion-grammar")
    except PackageNotFoundError:  # pragma: no cover - source tree without installation
        return "0+unknown"


def artifact_location(path: str) -> dict:
    """A SARIF artifactLocation: a relative path stays relative (POSIX) to `BASE_ID`; an absolute one is a file
    URI."""
    p = Path(path)
    if p.is_absolute():
        return {"uri": p.as_uri()}
    return {"uri": quote(str(PurePosixPath(*p.parts)) if p.parts else path, safe="/:@-._~"), "uriBaseId": BASE_ID}


def artifact_uri(path: str) -> str:
    """The URI reference of `artifact_location`."""
    return artifact_location(path)["uri"]


_LEVEL_KIND = {"failure": ("error", "fail"), "warning": ("warning", "fail"), "pass": ("none", "pass")}


def _level_kind(report: Report, r: Result) -> tuple[str, str]:
    verdict = report.verdict(r)
    if verdict == "warning" and r.status is Status.SKIPPED:
        return "none", "notApplicable"
    return _LEVEL_KIND[verdict]


def _code_flow(report: Report, r: Result, location: dict) -> list[dict]:
    """The counterexample as one thread flow (a step per symbol or action)."""
    if r.counterexample is None or r.status is not Status.FAIL:
        return []
    trace = r.details.get("trace") if hasattr(r.details, "get") else None
    steps = []
    if trace:
        for step in trace:
            change = [f"+{a}" for a in step.get("add", ())] + [f"-{d}" for d in step.get("del", ())]
            steps.append((step["action"], ", ".join(change)))
    else:
        steps = [(sym, "") for sym in r.counterexample] or [("ε (the empty string)", "")]
    flows = []
    for i, (what, state) in enumerate(steps):
        text = f"{i + 1}. {what}" + (f" → {state}" if state else "")
        flows.append({"location": {"physicalLocation": location, "message": {"text": text}},
                      "nestingLevel": 0, "executionOrder": i})
    return [{"message": {"text": f"counterexample of {r.claim_text}"},
             "threadFlows": [{"locations": flows}]}]


def to_sarif(report: Report) -> dict:
    rules = list(report.rules)
    known = {r.id for r in rules}
    for res in report.results:  # a provider may report a rule it did not declare (an unknown property)
        if res.rule not in known:
            rules.append(Rule(res.rule, f"property {res.rule}"))
            known.add(res.rule)
    index = {r.id: i for i, r in enumerate(rules)}
    results = []
    for res in report.results:
        level, kind = _level_kind(report, res)
        text = res.message
        if res.counterexample is not None and res.status is Status.FAIL:
            text += f" (counterexample: {' '.join(res.counterexample) or 'ε'})"
        span = res.span
        location = {"artifactLocation": artifact_location(span.file),
                    "region": {"startLine": span.line, "startColumn": span.column,
                               "endLine": span.end_line, "endColumn": max(span.end_column, span.column)}}
        entry = {
            "ruleId": res.rule,
            "ruleIndex": index[res.rule],
            "kind": kind,
            "level": level,
            "message": {"text": text},
            "locations": [{"physicalLocation": location}],
            "properties": {"status": res.status.value, "verdict": report.verdict(res), "origin": res.origin,
                           "claim": res.claim_text,
                           "subject": res.subject,
                           "counterexample": list(res.counterexample) if res.counterexample is not None else None},
        }
        flows = _code_flow(report, res, location)
        if flows:
            entry["codeFlows"] = flows
        results.append(entry)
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
            "originalUriBaseIds": {BASE_ID: {"uri": Path(os.getcwd()).as_uri() + "/",
                                             "description": {"text": "the working directory of the run"}}},
            "artifacts": [{"location": artifact_location(report.source)}],
            "results": results,
        }],
    }


def render_sarif(report: Report) -> str:
    return json.dumps(to_sarif(report), ensure_ascii=False, indent=2) + "\n"
