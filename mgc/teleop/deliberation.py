"""Deliberation: an operator's command (or "finish") → a reading, a question, or a verified plan — off the control loop.

`deliberate(domain, request)` is a pure function of the domain and a `Request` (the text, the actions executed
so far, the answers given), so it can run in another process (`Deliberator`, with a hard time limit) or inline,
and a replayed session decides exactly as the live one did. The symbolic state is not sent: it is the domain's
``init`` with the executed actions' STRIPS effects applied (`state_after`).

*Commands* go through `dsl.request.task_request` against the domain *at the current state* (noun phrases are
resolved against the facts that hold now: after the block is lifted, "the block from the ground" matches
nothing) and are planned with `dsl.htn.plan` from that state. Several readings, or a definite noun phrase that
several objects satisfy, come back as a `question` whose choices carry the request to resume with.

*Finish* (seed 000's mixed initiative): the goal task is planned from the state in which its first step was
executed, and the plan whose prefix the executed actions match furthest (as a subsequence: the operator may
have done other things in between) is kept; only its remaining actions are executed, and they must be
applicable now — that remainder is planned from the current state as a sequence of primitive tasks, so the
planner's checker verifies it. Without a done prefix the goal is planned afresh from the current state.
"""
from __future__ import annotations

import dataclasses
from typing import Iterable, NamedTuple, Sequence

from dsl.core import Atom, Diagnostic, Domain, MgError, TaskInstance, TaskNetwork
from dsl.ccg import derivation_to_json, format_derivation
from dsl.core import format_term
from dsl.htn import (GroundAction, NoPlan, Plan, PlanLimitExceeded, State, apply_action, enumerate_plans, parse_task,
                     plan, task_network)
from dsl.request import task_request

from mgc.teleop.vocabulary import base_form

MAX_FINISH_PLANS = 64
"""Most plans of the goal enumerated per candidate start when matching what is done (their number grows with
the interleavings a partial order allows); past it the best match found so far is used."""

MAX_FINISH_LOOKBACK = 64
"""Most recent executed actions searched for the goal's first step: a goal whose steps began longer ago is
planned afresh from the current state."""


class Request(NamedTuple):
    """What to deliberate: `kind` ``command`` or ``finish``; the text (for finish, the COMMAND naming the goal,
    or empty); the actions executed so far; for finish, the recognized goals (task terms); the operator's answers:
    the reading chosen (1-based) and the objects chosen for ambiguous noun phrases (column, object); `together`:
    the goals are one interrupted command's tasks, finished in order (not alternatives to choose from)."""

    kind: str
    text: str
    history: tuple[tuple[str, tuple[str, ...]], ...] = ()
    goals: tuple[str, ...] = ()
    reading: int | None = None
    referents: tuple[tuple[int, str], ...] = ()
    together: bool = False


class Choice(NamedTuple):
    """One answer to a question: what the operator reads, and the request that answering it resumes."""

    text: str
    resume: Request


class Decision(NamedTuple):
    """What deliberation decided: `kind` ``plan``, ``question`` or ``error``.

    `reading`: the reading event's fields (command, chosen reading, λ-term, derivation); `plan`: the plan event's
    fields; `actions`: ((name, args), origin) to execute, origin ``operator`` for a primitive the command named
    itself and ``robot`` for the planner's choices; `goals`: the task terms of the network planned (what a later
    "finish" resumes); `question`/`choices`: the question; `errors`: diagnostics."""

    kind: str
    reading: dict | None = None
    plan: dict | None = None
    actions: tuple[tuple[tuple[str, tuple[str, ...]], str], ...] = ()
    question: str = ""
    choices: tuple[Choice, ...] = ()
    errors: tuple[dict, ...] = ()
    goals: tuple[str, ...] = ()


def state_after(domain: Domain, history: Iterable[tuple[str, Sequence[str]]]) -> State:
    """The STRIPS state after the executed actions, from the domain's ``init``."""
    state = State.from_atoms((a.predicate, tuple(a.args)) for a in domain.init if not a.negated)
    for name, args in history:
        state = apply_action(state, domain.operator_map[name], tuple(args))
    return state


STATE_DOMAINS = 8
"""Domains at recent states kept per domain (`at_state`), so that commands at the same state share the parser's
and planner's per-domain tables instead of rebuilding them."""


def at_state(domain: Domain, state: State) -> Domain:
    """The domain with `state` as its ``init``: what the parser resolves noun phrases against and the planner
    starts from (the same object for the same state while it is among the last `STATE_DOMAINS`)."""
    init = tuple(Atom(p, tuple(args)) for p, args in state.atoms())
    recent: dict = domain.memo("teleop.at_state", lambda d: {})
    found = recent.pop(init, None)
    if found is None:
        found = dataclasses.replace(domain, init=init)
        if len(recent) >= STATE_DOMAINS:
            del recent[next(iter(recent))]
    recent[init] = found
    return found


def _errors(diagnostics: Iterable[Diagnostic]) -> tuple[dict, ...]:
    return tuple(dict(d.to_json(), notes=list(d.notes)) for d in diagnostics)


def _error(code: str, message: str, *notes: str) -> Decision:
    return Decision("error", errors=({"severity": "error", "code": code, "message": message, "notes": list(notes),
                                      "line": 1, "column": 1, "end_line": 1, "end_column": 1},))


def _origins(found: Plan) -> dict[int, str]:
    """Plan step → who decided it: ``operator`` for a primitive task of the command's own network, ``robot`` for
    the actions the planner chose by decomposing a compound task."""
    return {node.step: "operator" for node in found.tree if node.step is not None and node.method is None}


def deliberate(domain: Domain, request: Request) -> Decision:
    """Decide what to do about one request (see the module docstring); never raises for bad input."""
    try:
        if request.kind == "finish":
            return _finish(domain, request)
        return _command(domain, request)
    except NoPlan as exc:
        return Decision("error", errors=_errors(exc.diagnostics))
    except PlanLimitExceeded as exc:
        return Decision("error", errors=_errors(exc.diagnostics))
    except MgError as exc:
        return Decision("error", errors=_errors(exc.diagnostics))


def _command(domain: Domain, request: Request) -> Decision:
    now = at_state(domain, state_after(domain, request.history))
    asked = task_request(now, request.text, reading=request.reading, referents=dict(request.referents))
    parsed = asked.parse
    if not asked.ok and parsed is not None and len(parsed.readings) > 1 and request.reading is None:
        choices = tuple(Choice(f"{r.paraphrase} := {format_term(r.lf)}", request._replace(reading=n))
                        for n, r in enumerate(parsed.readings, start=1))
        return Decision("question", question=f"'{request.text}' has {len(choices)} readings: which one?",
                        choices=choices)
    if not asked.ok and parsed is not None and parsed.selected is not None:
        chosen = parsed.readings[parsed.selected]
        if chosen.ambiguities:
            which = chosen.ambiguities[0]
            reading = request.reading if request.reading is not None else (1 if len(parsed.readings) == 1 else None)
            choices = tuple(Choice(o, request._replace(reading=reading,
                                                       referents=request.referents + ((which.column, o),)))
                            for o in which.candidates)
            return Decision("question", question=f"'{which.phrase}': which one — {', '.join(which.candidates)}?",
                            choices=choices)
    if not asked.ok:
        return Decision("error", errors=_errors(asked.diagnostics))
    found = plan(now, asked.network)
    who = _origins(found)
    reading = _reading_fields(request, parsed)
    actions = tuple(((a.name, tuple(a.args)), who.get(i, "robot")) for i, a in enumerate(found.actions))
    return Decision("plan", reading=reading, plan=_plan_fields(found, actions, ()), actions=actions,
                    goals=_goal_terms(asked.network))


def _reading_fields(request: Request, parsed) -> dict:
    r = parsed.readings[parsed.selected]
    return {"text": request.text, "reading": request.reading or 1, "readings": len(parsed.readings),
            "tokens": [t.text for t in parsed.tokens], "logical_form": format_term(r.lf),
            "derivation": format_derivation(r.derivation, parsed.tokens),
            "tree": derivation_to_json(r.derivation, parsed.tokens), "network": r.network.to_json()}


def _goal_terms(network: TaskNetwork) -> tuple[str, ...]:
    return tuple(f"{t.name}({', '.join(t.args)})" for t in (network.alpha[label] for label in network.labels))


def _plan_fields(found: Plan, actions, done: Sequence[GroundAction], goal: str | None = None) -> dict:
    fields = {"actions": [f"{n}({', '.join(a)})" for (n, a), _ in actions],
              "origins": [o for _, o in actions], "tree": [n.to_json() for n in found.tree],
              "verified": found.verified}
    if goal is not None:
        fields.update(goal=goal, done=[str(a) for a in done])
    return fields


# ------------------------------------------------------------------------------------------------ finish


def _finish(domain: Domain, request: Request) -> Decision:
    if request.text:
        known = {w for e in domain.lexicon for w in e.text.lower().split(" ")}
        text = base_form(request.text, known)
        asked = task_request(at_state(domain, state_after(domain, request.history)), text,
                             reading=request.reading, referents=dict(request.referents))
        if not asked.ok:
            inner = _command(domain, request._replace(kind="command", text=text))
            if inner.kind == "question":        # answering resumes the finish, not a plain command
                return inner._replace(choices=tuple(Choice(c.text, c.resume._replace(kind="finish"))
                                                    for c in inner.choices))
            return inner
        network = asked.network
    else:
        if not request.goals:
            return _error("E974", "nothing to finish: no goal is pending",
                          "give the task: finish COMMAND, or a command")
        if len(request.goals) > 1 and not request.together:
            return Decision("question", question="finish which goal?", choices=tuple(
                Choice(g, request._replace(goals=(g,))) for g in request.goals))
        network = task_network(domain, [parse_task(g, "the goal") for g in request.goals])
    return _finish_network(domain, request, network)


def _finish_network(domain: Domain, request: Request, network: TaskNetwork) -> Decision:
    history = [GroundAction(n, tuple(a)) for n, a in request.history]
    states = [state_after(domain, ())]
    for a in history:
        states.append(apply_action(states[-1], domain.operator_map[a.name], a.args))
    now = at_state(domain, states[-1])
    goal = ", ".join(str(network.alpha[t]) for t in network.labels)
    best: tuple[int, Plan, tuple[GroundAction, ...], tuple[GroundAction, ...]] | None = None
    first = max(0, len(history) - MAX_FINISH_LOOKBACK)
    for k in range(first, len(history)):
        try:
            candidates = enumerate_plans(at_state(domain, states[k]), network, MAX_FINISH_PLANS)
            for found in candidates:
                if not found.actions or found.actions[0] != history[k]:
                    continue
                done = _matched_prefix(found.actions, history[k:])
                rest = found.actions[len(done):]
                if best is not None and len(done) <= best[0]:
                    continue
                if _applicable(now, rest):
                    best = (len(done), found, done, rest)
        except (NoPlan, PlanLimitExceeded):
            continue
        if best is not None and best[0] == len(history) - k:
            break
    if best is None:
        found = plan(now, network)
        done, rest = (), found.actions
    else:
        _, found, done, rest = best
        if not rest:
            return _error("E975", f"{goal} is already done", "nothing remains to execute")
        found = dataclasses.replace(found, verified=_applicable(now, rest))
    actions = tuple(((a.name, tuple(a.args)), "robot") for a in rest)
    return Decision("plan", reading=None, plan=_plan_fields(found, actions, done, goal), actions=actions,
                    goals=_goal_terms(network))


def _matched_prefix(planned: Sequence[GroundAction], executed: Sequence[GroundAction]) -> tuple[GroundAction, ...]:
    """The longest prefix of `planned` that occurs in `executed` as a subsequence (greedy, in order)."""
    i = 0
    for a in executed:
        if i < len(planned) and a == planned[i]:
            i += 1
    return tuple(planned[:i])


def _applicable(now: Domain, rest: Sequence[GroundAction]) -> bool:
    if not rest:
        return True
    try:
        return plan(now, task_network(now, [TaskInstance(a.name, a.args) for a in rest], ordered=True)).verified
    except (NoPlan, PlanLimitExceeded, MgError):
        return False
