"""Properties of the `automaton` declarations: structure (deterministic, complete, minimal, trim,
deadlock-free) and language (empty, finite, inclusion in / equivalence with a specification).

Which automaton a claim is about: a declaration passes through the seed's pipeline (seed 001, Section V):
regular expression → NFA (McNaughton–Yamada–Thompson) → DFA (subset construction) → minimum DFA. Structural
claims take the stage as their argument — ``check fig8 deterministic nfa`` — and default to ``min``, the
automaton the runtime executes; ``dfa`` is the subset construction before minimization. Language claims
do not depend on the stage. A specification is another automaton's name or a regular expression.
"""
from __future__ import annotations

from collections import deque
from typing import Callable, Iterable

from dsl.automata import (Dfa, Nfa, Regex, accepts, determinize, equivalent, format_regex,
                          included, is_deterministic, is_minimal, minimize, parse_regex, shortest_word, thompson,
                          to_dot, word_regex, words)
from dsl.automata import regex_union
from dsl.core import LimitExceeded, MgError, Span, error
from dsl.core import AutomatonDecl, Claim
from dsl.learn import automaton_dfa, automaton_strings

from verify.context import Context, error_result, result
from verify.result import Artefact, Result, Rule

STAGES = {"nfa": "NFA", "dfa": "DFA (subset construction)", "min": "minimum DFA", "minimal": "minimum DFA"}

RULES = (
    Rule("automaton.deterministic", "one start state, no ε-move, at most one move per state and symbol",
         "check A deterministic [nfa|dfa|min]"),
    Rule("automaton.complete", "every reachable configuration has a move on every symbol of the alphabet",
         "check A complete [nfa|dfa|min]"),
    Rule("automaton.minimal", "deterministic, and no DFA with fewer states accepts the same language",
         "check A minimal [nfa|dfa|min]"),
    Rule("automaton.trim", "every state is reachable from the start and can reach acceptance",
         "check A trim [nfa|dfa|min]"),
    Rule("automaton.deadlock_free", "every reachable state can still reach acceptance",
         "check A deadlock_free [nfa|dfa|min]"),
    Rule("automaton.empty", "the language is empty", "check A empty"),
    Rule("automaton.nonempty", "the language has at least one string", "check A nonempty"),
    Rule("automaton.finite", "the language is finite", "check A finite"),
    Rule("automaton.infinite", "the language is infinite", "check A infinite"),
    Rule("automaton.within", "the language is included in the specification's", "check A within SPEC"),
    Rule("automaton.equivalent", "the language equals the specification's", "check A equivalent SPEC"),
)

_ALIASES = {"deadlock-free": "deadlock_free", "deadlockfree": "deadlock_free", "equals": "equivalent",
            "equivalent_to": "equivalent", "included_in": "within", "non_empty": "nonempty"}


# ----------------------------------------------------------------------------------------------- stages


def decl_regex(decl: AutomatonDecl, ctx: Context) -> Regex:
    """The regular expression a declaration stands for (the union of its strings, or its regex)."""
    if decl.source == "regex":
        span = decl.regex_span or decl.span
        return parse_regex(decl.regex or "", span.file, span.line, span.column)
    return regex_union(*(word_regex(w) for w in decl_strings(decl, ctx)))


def decl_strings(decl: AutomatonDecl, ctx: Context) -> tuple[tuple[str, ...], ...]:
    """The strings of a declaration (a demonstrations file read once per run; `dsl.learn.automaton_strings`)."""
    return ctx.memo(("strings", decl.name), lambda: automaton_strings(decl, ctx.base_dir))


def minimum(automaton: Dfa | Nfa) -> Dfa:
    """The canonical trim minimal DFA (Hopcroft, the project's default; Brzozowski's is the seed's)."""
    return minimize(automaton, method="hopcroft")


def _state_limit(exc: LimitExceeded, decl: AutomatonDecl, ctx: Context) -> LimitExceeded:
    """A state limit passed while building `decl`, said with the option that raises it *here*."""
    limit = ctx.options.max_states
    return LimitExceeded([error(d.code, f"automaton {decl.name}: the subset construction needs more than {limit} "
                                        "DFA states (MAX_SUBSET_STATES); raise the limit with mgc verify "
                                        "--max-states N", decl.span) if d.code == "E510" else d
                          for d in exc.diagnostics])


def stage(decl: AutomatonDecl, name: str, ctx: Context) -> Dfa | Nfa:
    """The automaton of `decl` at pipeline stage `name` (``nfa``, ``dfa``, ``min``), built once per run within
    ``ctx.options.max_states``."""
    name = "min" if name == "minimal" else name

    def build():
        if name == "nfa":
            return thompson(decl_regex(decl, ctx))
        try:
            if name == "dfa":
                return determinize(stage(decl, "nfa", ctx), max_states=ctx.options.max_states)
            if decl.source == "regex":  # the memoized NFA, minimized within this run's state limit
                return minimize(stage(decl, "nfa", ctx), method="hopcroft", max_states=ctx.options.max_states)
            return automaton_dfa(decl, ctx.base_dir, method="hopcroft")
        except LimitExceeded as exc:
            raise _state_limit(exc, decl, ctx) from None

    return ctx.memo(("automaton", decl.name, name), build)


def spec_automaton(text: str, ctx: Context, span: Span) -> tuple[str, Dfa | Nfa]:
    """A specification: the name of an automaton of the domain (its minimum DFA) or a regular expression."""
    decl = ctx.domain.automaton_map.get(text)
    if decl is not None:
        return text, stage(decl, "min", ctx)
    if text in ctx.domain.grammar_map:
        raise MgError([error("E702", f"{text} is a grammar: a specification must be regular (an automaton or a "
                                     "regular expression); inclusion in a context-free language is undecidable",
                             span)])
    try:
        regex = parse_regex(text, span.file, span.line, span.column)
    except MgError:
        if '"' in text:
            raise
        regex = parse_regex('"' + text + '"', span.file, span.line, span.column)
    return format_regex(regex), thompson(regex)


# ----------------------------------------------------------------------------------------------- graph helpers


def _graph(a: Dfa | Nfa) -> tuple[int, frozenset[int], frozenset[int], list[tuple[int, str | None, int]]]:
    if isinstance(a, Dfa):
        return a.n_states, frozenset({a.start}), a.accepting, list(a.edges())
    return a.n_states, a.starts, a.accepting, list(a.transitions)


def _paths(a: Dfa | Nfa) -> dict[int, tuple[str, ...]]:
    """A shortest word reaching each reachable state (0-1 BFS: ε-moves cost nothing)."""
    n, starts, _, edges = _graph(a)
    out: dict[int, list[tuple[int, str | None]]] = {}
    for q, s, d in edges:
        out.setdefault(q, []).append((d, s))
    best: dict[int, tuple[str, ...]] = {q: () for q in sorted(starts)}
    queue = deque(sorted(starts))
    while queue:
        q = queue.popleft()
        for d, s in out.get(q, ()):
            w = best[q] + ((s,) if s is not None else ())
            if d not in best or len(w) < len(best[d]):
                best[d] = w
                if s is None:
                    queue.appendleft(d)
                else:
                    queue.append(d)
    return best


def _coreachable(a: Dfa | Nfa) -> set[int]:
    n, _, accepting, edges = _graph(a)
    back: dict[int, list[int]] = {}
    for q, _, d in edges:
        back.setdefault(d, []).append(q)
    seen = set(accepting)
    stack = list(accepting)
    while stack:
        q = stack.pop()
        for p in back.get(q, ()):
            if p not in seen:
                seen.add(p)
                stack.append(p)
    return seen


def _show(word: Iterable[str]) -> str:
    w = list(word)
    return " ".join(w) if w else "ε"


# ----------------------------------------------------------------------------------------------- structure


def _deterministic(a: Dfa | Nfa, what: str) -> tuple[bool, str, tuple[str, ...] | None]:
    if isinstance(a, Dfa) or is_deterministic(a):
        return True, f"{what} is deterministic", None
    if len(a.starts) != 1:
        return False, f"{what} has {len(a.starts)} start states", None
    paths = _paths(a)
    seen: set[tuple[int, str]] = set()
    for q, s, _ in a.transitions:
        if s is None:
            return False, f"{what} has an ε-move at state {q} (reached by {_show(paths.get(q, ()))})", paths.get(q)
        if (q, s) in seen:
            return False, f"{what} has two moves on {s!r} at state {q} (reached by {_show(paths.get(q, ()))})", \
                paths.get(q)
        seen.add((q, s))
    return False, f"{what} is not deterministic", None  # pragma: no cover - is_deterministic disagrees


def _complete(a: Dfa | Nfa, what: str) -> tuple[bool, str, tuple[str, ...] | None]:
    dfa = a if isinstance(a, Dfa) else determinize(a)
    paths = _paths(dfa)
    for q in sorted(paths, key=lambda s: (len(paths[s]), paths[s])):
        missing = [s for s in dfa.alphabet if s not in dfa.table[q]]
        if missing:
            blocked = paths[q] + (missing[0],)
            return False, f"{what} is not complete: after {_show(paths[q])} there is no move on {missing[0]!r}", \
                blocked
    return True, f"{what} is complete over {len(dfa.alphabet)} symbol(s)", None


def _minimal(a: Dfa | Nfa, what: str) -> tuple[bool, str, tuple[str, ...] | None]:
    ok, why, cex = _deterministic(a, what)
    if not ok:
        return False, f"{why}, so it is not a minimal DFA", cex
    dfa = a if isinstance(a, Dfa) else determinize(a)
    smallest = minimum(dfa).n_states
    if is_minimal(dfa):
        return True, f"{what} is minimal ({dfa.n_states} states)", None
    return False, f"{what} has {a.n_states} states; the minimal DFA of its language has {smallest}", None


def _trim(a: Dfa | Nfa, what: str) -> tuple[bool, str, tuple[str, ...] | None]:
    paths = _paths(a)
    co = _coreachable(a)
    unreachable = [q for q in range(a.n_states) if q not in paths]
    if unreachable:
        return False, f"{what} is not trim: state {unreachable[0]} is unreachable", None
    useless = [q for q in range(a.n_states) if q not in co]
    if useless:
        q = min(useless, key=lambda s: (len(paths[s]), paths[s]))
        return False, f"{what} is not trim: state {q} (after {_show(paths[q])}) cannot reach acceptance", paths[q]
    return True, f"{what} is trim ({a.n_states} states)", None


def _deadlock_free(a: Dfa | Nfa, what: str) -> tuple[bool, str, tuple[str, ...] | None]:
    paths = _paths(a)
    co = _coreachable(a)
    dead = [q for q in paths if q not in co]
    if dead:
        q = min(dead, key=lambda s: (len(paths[s]), paths[s]))
        return False, f"{what} deadlocks: after {_show(paths[q])} (state {q}) acceptance is out of reach", paths[q]
    return True, f"every reachable state of {what} can reach acceptance", None


STRUCTURAL: dict[str, Callable[[Dfa | Nfa, str], tuple[bool, str, tuple[str, ...] | None]]] = {
    "deterministic": _deterministic, "complete": _complete, "minimal": _minimal, "trim": _trim,
    "deadlock_free": _deadlock_free,
}


# ----------------------------------------------------------------------------------------------- language


def _long_word(dfa: Dfa, at_least: int) -> tuple[str, ...] | None:
    """The shortest accepted word of length ≥ `at_least` (exists iff the language is infinite, for
    `at_least` = the number of states)."""
    start = (dfa.start, 0)
    parent: dict[tuple[int, int], tuple | None] = {start: None}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        q, k = node
        if k == at_least and dfa.final[q]:
            out = []
            while parent[node] is not None:
                node, sym = parent[node]
                out.append(sym)
            return tuple(reversed(out))
        for sym, d in dfa.table[q].items():
            nxt = (d, min(k + 1, at_least))
            if nxt not in parent:
                parent[nxt] = (node, sym)
                queue.append(nxt)
    return None


def _language(prop: str, decl: AutomatonDecl, ctx: Context, claim: Claim | None, span: Span) -> Result:
    rule = f"automaton.{prop}"
    dfa = stage(decl, "min", ctx)
    name = decl.name
    if prop in ("empty", "nonempty"):
        w = shortest_word(dfa)
        if prop == "empty":
            return result(rule, name, w is None, f"L({name}) is empty" if w is None
                          else f"L({name}) is not empty: it accepts {_show(w)}", span, claim, w)
        return result(rule, name, w is not None, f"L({name}) accepts {_show(w)}" if w is not None
                      else f"L({name}) is empty", span, claim)
    if prop in ("finite", "infinite"):
        w = _long_word(dfa, dfa.n_states)
        finite = w is None
        if finite:
            count = sum(1 for _ in words(dfa, dfa.n_states))
            text = f"L({name}) is finite ({count} string(s))"
        else:
            text = f"L({name}) is infinite: {_show(w)} is accepted and its loop can be pumped"
        ok = finite if prop == "finite" else not finite
        return result(rule, name, ok, text, span, claim, None if finite or prop == "infinite" else w)
    if claim is None or not claim.argument:
        return error_result(rule, name, f"`check {name} {prop}` needs a specification: an automaton or a "
                                        "regular expression", span, claim)
    spec_name, spec = spec_automaton(claim.argument, ctx, span)
    if prop == "within":
        ok, w = included(dfa, spec)
        text = (f"L({name}) ⊆ L({spec_name})" if ok else
                f"L({name}) ⊄ L({spec_name}): {_show(w)} is accepted by {name} but not by {spec_name}")
        return result(rule, name, ok, text, span, claim, w)
    ok, w = equivalent(dfa, spec)
    if ok:
        return result(rule, name, True, f"L({name}) = L({spec_name})", span, claim)
    side = name if accepts(dfa, w) else spec_name
    other = spec_name if side == name else name
    return result(rule, name, False, f"L({name}) ≠ L({spec_name}): {_show(w)} is accepted by {side} but not "
                                     f"by {other}", span, claim, w)


# ----------------------------------------------------------------------------------------------- provider

LANGUAGE = ("empty", "nonempty", "finite", "infinite", "within", "equivalent")


def evaluate(claim: Claim, ctx: Context) -> Result | None:
    """The result of a claim about an automaton, or None when the subject is not one."""
    decl = ctx.domain.automaton_map.get(claim.subject)
    if decl is None or claim.property in ("box", "diamond"):
        return None
    prop = _ALIASES.get(claim.property, claim.property)
    span = claim.span
    rule = f"automaton.{prop}"
    try:
        if prop in STRUCTURAL:
            which = claim.argument or "min"
            if which not in STAGES:
                return error_result(rule, decl.name, f"unknown stage {which!r}: use nfa, dfa or min", span, claim)
            what = f"{decl.name} ({STAGES[which]})"
            ok, text, cex = STRUCTURAL[prop](stage(decl, which, ctx), what)
            return result(rule, decl.name, ok, text, span, claim, cex, stage=which)
        if prop in LANGUAGE:
            return _language(prop, decl, ctx, claim, span)
    except MgError as exc:
        return error_result(rule, decl.name, exc, span, claim)
    known = ", ".join(sorted(STRUCTURAL) + list(LANGUAGE))
    return error_result(f"automaton.{prop}", decl.name, f"unknown property {claim.property!r} of automaton "
                                                        f"{decl.name} (known: {known})", span, claim)


def builtins(ctx: Context) -> Iterable[Result]:
    """Every automaton accepts something (an empty task language is almost always a mistake)."""
    for decl in ctx.domain.automata:
        try:
            yield _language("nonempty", decl, ctx, None, decl.span)
        except MgError as exc:
            yield error_result("automaton.nonempty", decl.name, exc, decl.span, None)


def artefacts(ctx: Context) -> Iterable[Artefact]:
    for decl in ctx.domain.automata:
        try:
            nfa = stage(decl, "nfa", ctx)
            dfa = stage(decl, "min", ctx)
            regex = format_regex(decl_regex(decl, ctx))
        except MgError:
            continue
        yield Artefact("automaton", decl.name, {
            "source": decl.source,
            "regex": regex if len(regex) <= 2000 else regex[:2000] + "…",
            "nfa": {"states": nfa.n_states, "transitions": nfa.n_transitions},
            "dfa": dfa.to_json() if dfa.n_states <= 500 else
            {"states": dfa.n_states, "transitions": dfa.n_transitions, "accepting": len(dfa.accepting)},
            "dot": to_dot(dfa, decl.name) if dfa.n_states <= 500 else None,
        })
