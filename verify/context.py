"""Options of a verification run and the per-run context shared by the property providers.

The context memoizes what several properties need (an automaton's stages, a grammar's `Cfg`) for one run
only; nothing is kept between runs.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from dsl.automata import MAX_SUBSET_STATES
from dsl.cfg import MAX_AMBIGUITY_ENTRIES
from dsl.cfg import MAX_PRODUCT_ITEMS
from dsl.core import MgError, Span
from dsl.core import Claim, Domain

from verify.result import Result, Status

DEFAULT_AMBIGUITY_BOUND = 8
"""Longest string the bounded ambiguity search tries when a claim gives no bound (``unambiguous``)."""

DEFAULT_PLAN_LENGTH = 12
"""Longest plan (in actions) the dynamic-logic claims and decomposability consider: `[t] φ` is checked on
every plan of at most this many actions."""

DEFAULT_MAX_PLANS = 200
"""Most plans enumerated per task for `[t] φ` / `<t> φ`; past it the claim is an error (not decided),
since the enumeration is no longer exhaustive. ``mgc verify --max-plans`` raises it."""

DEFAULT_MAX_INSTANCES = 64
"""Most ground instances of one compound task tried when checking decomposability from ``init``."""


@dataclass(frozen=True)
class VerifyOptions:
    """Bounds and switches of a run; every bound has a CLI flag of the same name (``--plan-length``…)."""

    ambiguity_bound: int = DEFAULT_AMBIGUITY_BOUND
    ambiguity_limit: int = MAX_AMBIGUITY_ENTRIES
    product_limit: int = MAX_PRODUCT_ITEMS
    plan_length: int = DEFAULT_PLAN_LENGTH
    max_plans: int = DEFAULT_MAX_PLANS
    max_instances: int = DEFAULT_MAX_INSTANCES
    max_states: int = MAX_SUBSET_STATES
    """Most DFA states a subset construction of an automaton may create (``mgc verify --max-states``)."""
    builtins: bool = True
    strict: bool = False
    base_dir: str | None = None
    robot: Any = None
    """The arm (a `kinematics.Model`) for the placement and reach properties; without it and `kit` they are
    not evaluated. ``mgc verify`` passes the shipped LWA3."""
    kit: Any = None
    """The construction kit (a `dsl.assembly.Kit`) for the placement properties; ``mgc verify`` passes the
    shipped one."""


@dataclass
class Context:
    """The domain and options of one run, with a memo for values several properties share."""

    domain: Domain
    options: VerifyOptions
    _memo: dict = field(default_factory=dict)

    def memo(self, key: Any, build: Callable[[], Any]) -> Any:
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]

    @property
    def base_dir(self) -> Path:
        if self.options.base_dir:
            return Path(self.options.base_dir)
        src = self.domain.source
        return Path(src).parent if src and not src.startswith("<") else Path.cwd()


def result(rule: str, subject: str, ok: bool, message: str, span: Span, claim: Claim | None,
           counterexample=None, **details: Any) -> Result:
    """A pass/fail `Result` (the common case of every provider)."""
    return Result(rule, subject, Status.PASS if ok else Status.FAIL, message, span, claim,
                  tuple(counterexample) if counterexample is not None else None, details)


class Unavailable(MgError):
    """What a property needs was not passed in (the arm and the kit of the placement properties, see
    `VerifyOptions.robot`): the property is *not evaluated*, which is neither a pass nor an error."""


def error_result(rule: str, subject: str, exc: MgError | str, span: Span, claim: Claim | None) -> Result:
    """An ``error`` result: the property could not be decided (a limit, an unreadable input…); for
    `Unavailable` a ``skipped`` one."""
    message = exc if isinstance(exc, str) else "; ".join(d.message for d in exc.diagnostics)
    if isinstance(exc, Unavailable):
        return skipped_result(rule, subject, message, span, claim)
    return Result(rule, subject, Status.ERROR, message, span, claim)


def skipped_result(rule: str, subject: str, reason: str, span: Span, claim: Claim | None) -> Result:
    return Result(rule, subject, Status.SKIPPED, f"not evaluated: {reason}", span, claim)


_BOUND = re.compile(r"^\s*(?:up[\s_]*to[\s_]*)?(\d+)\s*$")


def parse_bound(argument: str | None, default: int) -> int | None:
    """``None`` → `default`; ``"8"``, ``"up to 8"``, ``"up_to_8"`` → 8; anything else → None (bad)."""
    if argument is None:
        return default
    m = _BOUND.match(argument)
    return int(m.group(1)) if m else None
