"""The online predictive parser of a Motion Grammar: a controller that parses the sensor stream (Fig. 2).

Each control tick, `OnlineParser.tick(sensors, events)`:

1. re-evaluates the *rule in force* — the assignments of the last semantic action reached (Fig. 12's
   ``x_r = …; v_r = …``) — with the current sensor values, so that guards see this tick's reference;
2. reads this tick's tokens: the sensor *events* (bare terminals, e.g. assembly symbols or an emergency
   stop) and the *guards* the parse expects next whose predicates hold (``[t >= t1]``, ``[|x - x_r| < eps]``);
3. advances the LL(1) parse as far as those tokens allow: a nonterminal on top is expanded by the production
   its look-ahead predicts (alternatives are told apart by the guard or terminal each begins with, evaluated
   with the head's parameters bound to the call's arguments); a semantic action on top runs — its calls
   once, its assignments becoming the rule in force; a guard or terminal on top is consumed when it holds or
   arrives, after the supervisor (if any) has allowed it;
4. returns the controller's variables (the rule's outputs, e.g. ``x_r`` and ``v_r``) for Eq. (2).

The parser waits — keeping the rule in force — while the guard it expects does not hold yet. An event the
grammar does not expect, a token the supervisor forbids, an action that refuses (`Refusal`), an expression
that cannot be evaluated, or a guard that has not held for `GUARD_TIMEOUT` seconds is a *fault*: the
parser stops (``status == "fault"``), keeps the `Fault` with the parse stack, and every later tick returns
None, which the application turns into zero joint velocity. Nothing raises to the caller.

Time: the name ``t`` is the time since the variable ``clock`` was last set (by an action such as
``{trapezoid(x_g)}``), so Fig. 12's formulas read as printed; ``time`` is the sensor's absolute time.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

from dsl.cfg import END
from dsl.mg.compile import ACTION, GUARD, NT, TERM, CompiledAction, CompiledGrammar
from dsl.mg.expr import EvalError, Scope, is_finite
from dsl.mg.supervisor import Supervisor

GUARD_TIMEOUT = 20.0
"""Seconds the parser waits for an expected guard before it reports a fault: a stage of Fig. 12 lasts a few
seconds and a settling arm reaches ε well within one; a longer wait means the plant is stuck."""

MAX_STEPS_PER_TICK = 10_000
"""Parse steps (expansions, actions, tokens) within one tick before a fault: a grammar that loops without
consuming tokens (``<A> -> {a} <A>``) would otherwise never give the control loop back."""


class Refusal(Exception):
    """Raised by a registry action that will not do what it is asked (a colliding placement or path): the
    parser faults with its message and the objects it names."""

    def __init__(self, message: str, objects: Sequence[str] = ()):
        super().__init__(message)
        self.message = message
        self.objects = tuple(objects)


@dataclass(frozen=True)
class TraceEntry:
    """One parse event: ``expand`` (production predicted by `token`), ``token`` (consumed), ``action``
    (a semantic action reached; `rule` is its text), ``accept`` or ``fault``."""

    tick: int
    time: float
    event: str
    production: str = ""
    token: str | None = None
    rule: str = ""

    def to_json(self) -> dict:
        return {"tick": self.tick, "time": self.time, "event": self.event, "production": self.production,
                "token": self.token, "rule": self.rule}

    def __str__(self) -> str:
        parts = [f"{self.tick:6d} {self.time:8.3f}s {self.event:7s}"]
        if self.production:
            parts.append(self.production)
        if self.token is not None:
            parts.append(f"token {self.token}")
        if self.rule:
            parts.append(f"rule {{{self.rule}}}")
        return "  ".join(parts)


@dataclass(frozen=True)
class Fault:
    """Why the parser stopped: `kind` is unexpected_token | supervisor | refused | timeout | eval | limit |
    incomplete; `expected` the tokens it could have read; `stack` the parse stack, top first."""

    kind: str
    tick: int
    time: float
    message: str
    token: str | None
    expected: tuple[str, ...]
    stack: tuple[str, ...]
    objects: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {"kind": self.kind, "tick": self.tick, "time": self.time, "message": self.message,
                "token": self.token, "expected": list(self.expected), "stack": list(self.stack),
                "objects": list(self.objects)}

    def __str__(self) -> str:
        text = f"fault ({self.kind}) at tick {self.tick}, t = {self.time:.3f} s: {self.message}"
        if self.expected:
            text += f"; expected {', '.join(self.expected)}"
        return text + f"; parse stack (top first): {' '.join(self.stack) or 'empty'}"


class _Halt(Exception):
    pass


class OnlineParser:
    """The controller of one Motion Grammar run (see the module docstring).

    `args` are the values of the start nonterminal's parameters; `constants` are names every expression
    sees (``eps``…); `supervisor` is consulted before each token is consumed. The parser is the one stateful
    object of the runtime: it owns its stack, variables and trace, and nothing else."""

    def __init__(self, grammar: CompiledGrammar, *, start: str | None = None, args: Sequence[Any] = (),
                 constants: Mapping[str, Any] | None = None, supervisor: Supervisor | None = None,
                 guard_timeout: float = GUARD_TIMEOUT, trace: bool = True):
        self.grammar = grammar
        self.constants = dict(constants or {})
        self.variables: dict[str, Any] = {}
        self.supervisor = supervisor
        self.guard_timeout = guard_timeout
        self.keep_trace = trace
        self.trace: list[TraceEntry] = []
        self.status = "running"
        self.fault: Fault | None = None
        self.ticks = 0
        self.time = 0.0
        self.tokens = 0
        self._ended = False
        self._rule: tuple[CompiledAction, dict] | None = None
        self._wait: tuple[int, float] | None = None
        self._sensors: dict[str, Any] = {}
        name = start or grammar.start
        values = tuple(args)
        self.stack: list[tuple] = [(NT, name, tuple((lambda _s, v=v: v) for v in values), f"<{name}>", {})]

    # ------------------------------------------------------------------ public

    @property
    def running(self) -> bool:
        return self.status == "running"

    def finish(self) -> None:
        """No more events will come: the end-of-input marker becomes the look-ahead."""
        self._ended = True

    def stack_text(self) -> tuple[str, ...]:
        return tuple(entry[3] for entry in reversed(self.stack))

    def expected(self) -> tuple[str, ...]:
        """The tokens the parser could consume next (for the nonterminal on top: its row of the table)."""
        if not self.stack:
            return (END,)
        kind, what = self.stack[-1][0], self.stack[-1][1]
        if kind == NT:
            return tuple(dict.fromkeys(t for t, _ in self.grammar.rows.get(what, ())))
        if kind in (TERM, GUARD):
            return (what,)
        return ()

    def wants_event(self) -> bool:
        """True when the next token must be an event (a bare terminal), not a guard: the moment to feed
        the next symbol of a task string."""
        return any(t != END and t not in self.grammar.guards for t in self.expected())

    def tick(self, sensors: Mapping[str, Any], events: Iterable[str] = ()) -> dict[str, Any] | None:
        """One control tick; the controller's variables (rule outputs), or None once stopped."""
        events = tuple(events)
        if self.status == "accepted" and events:
            self.status = "running"  # a token after the end of the input: _advance reports the fault
        if self.status != "running":
            return None if self.status == "fault" else self.variables
        self.ticks += 1
        self.time = float(sensors.get("time", self.time))
        self._sensors = dict(sensors)
        self._sensors["t"] = self.time - float(self.variables.get("clock", 0.0))
        pending = list(events)
        try:
            try:
                self._apply_rule()
                self._advance(pending)
            except Refusal as exc:  # raised by a registry function inside a guard or an argument
                self._stop("refused", exc.message, None, exc.objects)
        except _Halt:
            return None
        return self.variables if self.status != "fault" else None

    # ------------------------------------------------------------------ internals

    def _scope(self, frame: Mapping[str, Any]) -> Scope:
        return Scope(frame, self.variables, self._sensors, self.constants)

    def _record(self, event: str, production: str = "", token: str | None = None, rule: str = "") -> None:
        if self.keep_trace:
            self.trace.append(TraceEntry(self.ticks, self.time, event, production, token, rule))

    def _stop(self, kind: str, message: str, token: str | None = None, objects: Sequence[str] = ()) -> None:
        self.status = "fault"
        self.fault = Fault(kind, self.ticks, self.time, message, token, self.expected(), self.stack_text(),
                           tuple(objects))
        self._record("fault", "", token, message)
        raise _Halt()

    def _apply_rule(self) -> None:
        if self._rule is None:
            return
        action, frame = self._rule
        scope = self._scope(frame)
        try:
            for target, fn in action.assigns:
                value = fn(scope)
                if not is_finite(value):
                    self._stop("eval", f"rule {{{action.text}}} gives a non-finite {target}")
                self.variables[target] = value
        except EvalError as exc:
            self._stop("eval", f"rule {{{action.text}}}: {exc}")

    def _holds(self, fn, frame, term: str) -> bool:
        try:
            return bool(fn(self._scope(frame)))
        except EvalError as exc:
            self._stop("eval", f"guard {term}: {exc}", term)
        return False  # pragma: no cover - _stop raises

    def _supervise(self, token: str) -> None:
        sup = self.supervisor
        if sup is None or not sup.supervises(token):
            return
        if not sup.allows(token):
            allowed = ", ".join(sup.allowed()) or "nothing"
            self._stop("supervisor", f"supervisor {sup.name} forbids {token} in state {sup.state} "
                                     f"(it allows {allowed})", token)
        self.supervisor = sup.advance(token)

    def _consume(self, token: str) -> None:
        self._supervise(token)
        self.stack.pop()
        self.tokens += 1
        self._wait = None
        self._record("token", "", token, self._rule[0].text if self._rule else "")
        self._sensors["t"] = self.time - float(self.variables.get("clock", 0.0))

    def _waiting(self, entry: tuple) -> None:
        key = id(entry)
        if self._wait is None or self._wait[0] != key:
            self._wait = (key, self.time)
        elif self.time - self._wait[1] > self.guard_timeout:
            self._stop("timeout", f"waited {self.time - self._wait[1]:.1f} s for {entry[3]}")

    def _advance(self, pending: list[str]) -> None:
        g = self.grammar
        for _ in range(MAX_STEPS_PER_TICK):
            if not self.stack:
                if pending:
                    self._stop("unexpected_token", f"token {pending[0]} after the end of the input", pending[0])
                if self.status == "running":
                    self.status = "accepted"
                    self._record("accept")
                return
            entry = self.stack[-1]
            kind = entry[0]
            if kind == ACTION:
                self.stack.pop()
                self._run_action(entry[1], entry[4])
                continue
            if kind == TERM:
                if pending and pending[0] == entry[1]:
                    self._consume(pending.pop(0))
                    continue
                if pending:
                    self._stop("unexpected_token", f"unexpected token {pending[0]}", pending[0])
                if self._ended:
                    self._stop("incomplete", f"the input ended where {entry[1]} was expected")
                self._waiting(entry)
                return
            if kind == GUARD:
                if pending:
                    self._stop("unexpected_token", f"unexpected token {pending[0]}", pending[0])
                if self._holds(entry[2], entry[4], entry[1]):
                    self._consume(entry[1])
                    continue
                self._waiting(entry)
                return
            # a nonterminal: pick the production
            name, arg_fns, frame = entry[1], entry[2], entry[4]
            try:
                values = [fn(self._scope(frame)) for fn in arg_fns]
            except EvalError as exc:
                self._stop("eval", f"arguments of {entry[3]}: {exc}")
            head = g.heads.get(name, ())
            new_frame = dict(zip(head, values))
            choice, token = self._predict(name, new_frame, pending)
            if choice is None:
                if pending:
                    self._stop("unexpected_token", f"unexpected token {pending[0]} for {entry[3]}", pending[0])
                if self._ended and not any(t in g.guards for t in self.expected()):
                    # only events could continue the parse, and none will come
                    self._stop("incomplete", f"the input ended where {entry[3]} needs more")
                self._waiting(entry)
                return
            self.stack.pop()
            prod = g.productions[choice]
            for item in reversed(prod.items):
                self.stack.append(item + (new_frame,))
            self._record("expand", prod.text, token, prod.rule)
        self._stop("limit", f"more than {MAX_STEPS_PER_TICK} parse steps in one tick without waiting for a "
                            "token (MAX_STEPS_PER_TICK)")

    def _predict(self, name: str, frame: dict, pending: list[str]) -> tuple[int | None, str | None]:
        g = self.grammar
        alternatives = g.alternatives(name)
        if pending:
            e = pending[0]
            for key in (e, f'"{e}"'):
                if (name, key) in g.table:
                    if self.supervisor is not None and not self.supervisor.allows(e):
                        self._supervise(e)  # refuses: the supervisor forbids the symbol
                    return g.table[(name, key)], e
            return None, None
        if len(alternatives) == 1:
            return alternatives[0], None
        for term, index in g.rows.get(name, ()):
            if term == END:
                continue
            fn = g.guards.get(term)
            if fn is None:
                continue  # a bare terminal: only an event predicts it
            if self.supervisor is not None and not self.supervisor.allows(term):
                continue
            if self._holds(fn, frame, term):
                return index, term
        if self._ended and (name, END) in g.table:
            return g.table[(name, END)], END
        return None, None

    def _run_action(self, action: CompiledAction, frame: dict) -> None:
        scope = self._scope(frame)
        for name, arg_fns, fn in action.calls:
            try:
                result = fn(*[a(scope) for a in arg_fns])
            except Refusal as exc:
                self._stop("refused", f"{name}: {exc.message}", None, exc.objects)
            except EvalError as exc:
                self._stop("eval", f"{name}: {exc}")
            except (TypeError, ValueError, KeyError, ArithmeticError) as exc:
                self._stop("eval", f"{name}: {exc}")
            if isinstance(result, Mapping):
                self.variables.update(result)
                self._sensors["t"] = self.time - float(self.variables.get("clock", 0.0))
        if action.assigns:
            self._rule = (action, frame)
            self._apply_rule()
        self._record("action", "", None, action.text)


def run_offline(parser: OnlineParser, samples: Iterable[Mapping[str, Any]]) -> list[dict[str, Any] | None]:
    """Feed a sequence of sensor readings (each may carry ``"events"``) and collect the outputs; a helper for
    tests and for grammars without a plant, such as Fig. 12's profile on its own."""
    out = []
    for s in samples:
        reading = {k: v for k, v in s.items() if k != "events"}
        result = parser.tick(reading, s.get("events", ()))
        out.append(None if result is None else dict(result))
    return out
