"""The values a verification run produces: statuses, rules, results, artefacts and the report.

A `Result` says whether one property holds of one subject (an automaton, a grammar, the HTN domain or a task):
``pass``, ``fail`` (with a counterexample where one exists), ``error`` (it could not be decided: a limit, bad
input) or ``skipped`` (not evaluated, with the reason — never counted as passing). Results of ``check``
claims carry the `Claim`; built-in properties have ``claim=None`` and point at the declaration they are about.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Mapping

from dsl.core import Span
from dsl.core import Claim


class Status(str, Enum):
    PASS = "pass"
    FAIL = "fail"
    ERROR = "error"
    SKIPPED = "skipped"


@dataclass(frozen=True)
class Rule:
    """A property the verifier knows, e.g. ``automaton.deterministic``; SARIF lists these as its rules."""

    id: str
    summary: str
    claim_form: str = ""


@dataclass(frozen=True)
class Result:
    """One property of one subject, decided (or not) with the evidence."""

    rule: str
    subject: str
    status: Status
    message: str
    span: Span
    claim: Claim | None = None
    counterexample: tuple[str, ...] | None = None
    details: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False)

    @property
    def origin(self) -> str:
        return "claim" if self.claim is not None else "builtin"

    @property
    def claim_text(self) -> str:
        """The claim as written in `.mg` syntax (for built-ins, the property they stand for)."""
        c = self.claim
        if c is None:
            return f"{self.subject} {self.rule.split('.', 1)[-1]}"
        if c.property == "box":
            return f"[{c.subject}] {c.argument}"
        if c.property == "diamond":
            return f"<{c.subject}> {c.argument}"
        return " ".join(x for x in (c.subject, c.property, c.argument) if x)

    def to_json(self) -> dict:
        return {
            "rule": self.rule,
            "origin": self.origin,
            "claim": self.claim_text,
            "subject": self.subject,
            "status": self.status.value,
            "message": self.message,
            "counterexample": list(self.counterexample) if self.counterexample is not None else None,
            "span": span_json(self.span),
            "details": dict(self.details),
        }


def span_json(span: Span) -> dict:
    return {"file": span.file, "line": span.line, "column": span.column,
            "end_line": span.end_line, "end_column": span.end_column}


@dataclass(frozen=True)
class Artefact:
    """Something the report shows beside the results: an automaton (states, transitions, DOT), a grammar
    (FIRST/FOLLOW, LL(1) table) or the HTN domain's tasks. `data` is JSON-ready."""

    kind: str
    name: str
    data: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False)

    def to_json(self) -> dict:
        return {"kind": self.kind, "name": self.name, **dict(self.data)}


@dataclass(frozen=True)
class Report:
    """Every result of one run, in order: claims in source order first, then built-in properties."""

    domain: str
    source: str
    results: tuple[Result, ...]
    rules: tuple[Rule, ...] = ()
    artefacts: tuple[Artefact, ...] = ()
    strict: bool = False

    def count(self, status: Status, origin: str | None = None) -> int:
        return sum(1 for r in self.results if r.status is status and (origin is None or r.origin == origin))

    @property
    def failures(self) -> tuple[Result, ...]:
        """The results that make `mgc verify` exit 1: a claim that fails or cannot be decided; with `strict`
        also failing built-ins and anything not evaluated."""
        bad = []
        for r in self.results:
            if r.origin == "claim" and r.status in (Status.FAIL, Status.ERROR):
                bad.append(r)
            elif self.strict and r.status is not Status.PASS:
                bad.append(r)
        return tuple(bad)

    @property
    def ok(self) -> bool:
        return not self.failures

    @property
    def exit_code(self) -> int:
        return 0 if self.ok else 1

    def summary(self) -> dict:
        return {s.value: self.count(s) for s in Status}

    def to_json(self) -> dict:
        return {
            "domain": self.domain,
            "source": self.source,
            "ok": self.ok,
            "summary": self.summary(),
            "results": [r.to_json() for r in self.results],
            "artefacts": [a.to_json() for a in self.artefacts],
        }
