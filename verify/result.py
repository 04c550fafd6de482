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

    def fails_run(self, r: Result) -> bool:
        """Whether `r` makes the run FAILED (exit 1): a property that fails — a claim or a built-in, for a failed
        property is a failure, whoever asked for it —, a claim that cannot be decided, and with `strict` anything
        not passing."""
        if r.status is Status.FAIL:
            return True
        if r.status is Status.ERROR and r.origin == "claim":
            return True
        return self.strict and r.status is not Status.PASS

    @property
    def failures(self) -> tuple[Result, ...]:
        """The results that make `mgc verify` exit 1 (`fails_run`)."""
        return tuple(r for r in self.results if self.fails_run(r))

    @property
    def warnings(self) -> tuple[Result, ...]:
        """The results that neither pass nor fail the run: built-in properties left undecided or not evaluated,
        and claims not evaluated (``--strict`` makes them failures)."""
        return tuple(r for r in self.results if r.status is not Status.PASS and not self.fails_run(r))

    def verdict(self, r: Result) -> str:
        """How `r` counts for the run: ``pass``, ``failure`` or ``warning`` (every format shows the same)."""
        if self.fails_run(r):
            return "failure"
        return "pass" if r.status is Status.PASS else "warning"

    def ordered(self) -> tuple[Result, ...]:
        """The results with failures first, then warnings, then passes (source order within each)."""
        rank = {"failure": 0, "warning": 1, "pass": 2}
        return tuple(sorted(self.results, key=lambda r: rank[self.verdict(r)]))

    @property
    def ok(self) -> bool:
        return not self.failures

    @property
    def exit_code(self) -> int:
        return 0 if self.ok else 1

    def summary(self) -> dict:
        return {s.value: self.count(s) for s in Status}

    def headline(self) -> str:
        """``OK``, ``OK (2 warnings)`` or ``FAILED (1 failure)``: the one verdict every format prints."""
        f, w = len(self.failures), len(self.warnings)
        if f:
            return f"FAILED ({f} failure{'s' * (f != 1)}" + (f", {w} warning{'s' * (w != 1)})" if w else ")")
        return "OK" + (f" ({w} warning{'s' * (w != 1)})" if w else "")

    def to_json(self) -> dict:
        return {
            "domain": self.domain,
            "source": self.source,
            "ok": self.ok,
            "verdict": self.headline(),
            "summary": self.summary(),
            "failures": len(self.failures),
            "warnings": len(self.warnings),
            "results": [dict(r.to_json(), verdict=self.verdict(r)) for r in self.results],
            "artefacts": [a.to_json() for a in self.artefacts],
        }
