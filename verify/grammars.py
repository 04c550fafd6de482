"""Properties of the `grammar` declarations (Motion Grammars, read as context-free grammars by
`dsl.cfg.cfg_from_grammar`: guards are terminals, semantic actions are dropped).

Claims: ``productive``, ``reachable``, ``nullable`` (the start derives ε), ``nonempty``, ``ll1``,
``left_recursion_free``, ``unambiguous [N]`` (no string of length ≤ N with two parse trees; N defaults to
`DEFAULT_AMBIGUITY_BOUND`, and ``up_to_N`` reads the same) and ``within SPEC`` (every string of the grammar
is in the regular specification: an automaton's name or a regular expression).
"""
from __future__ import annotations

from typing import Iterable

from dsl.automata import Dfa, as_dfa
from dsl.cfg import (END, EPSILON, Cfg, cfg_from_grammar, first_follow, left_recursion, ll1_table, nullable,
                     productive, reachable, shortest_words, undefined)
from dsl.cfg import find_ambiguity
from dsl.cfg import cfg_counterexample
from dsl.core import MgError, Span
from dsl.core import Claim, GrammarDecl

from verify.automata import spec_automaton
from verify.context import Context, error_result, parse_bound, result
from verify.result import Artefact, Result, Rule

RULES = (
    Rule("grammar.productive", "every nonterminal derives some string of terminals", "check G productive"),
    Rule("grammar.reachable", "every nonterminal is reachable from the start symbol", "check G reachable"),
    Rule("grammar.nullable", "the start symbol derives the empty string", "check G nullable"),
    Rule("grammar.nonempty", "the grammar's language is not empty", "check G nonempty"),
    Rule("grammar.ll1", "the LL(1) table has no conflicts (the Motion Grammar runtime can parse online)",
         "check G ll1"),
    Rule("grammar.left_recursion_free", "no nonterminal derives itself at the left (directly or not)",
         "check G left_recursion_free"),
    Rule("grammar.unambiguous", "no string up to the bound has two parse trees", "check G unambiguous [N]"),
    Rule("grammar.within", "the grammar's language is included in a regular specification",
         "check G within SPEC"),
)

_ALIASES = {"LL1": "ll1", "ll_1": "ll1", "no_left_recursion": "left_recursion_free",
            "not_left_recursive": "left_recursion_free", "non_empty": "nonempty", "included_in": "within"}


def grammar_cfg(decl: GrammarDecl, ctx: Context) -> Cfg:
    return ctx.memo(("cfg", decl.name), lambda: cfg_from_grammar(decl))


def _show(word) -> str:
    return " ".join(word) if word else "ε"


def _evaluate(prop: str, decl: GrammarDecl, ctx: Context, claim: Claim | None, span: Span) -> Result:
    cfg = grammar_cfg(decl, ctx)
    rule = f"grammar.{prop}"
    name = decl.name
    if prop == "productive":
        bad = [n for n in cfg.nonterminals if n not in productive(cfg)]
        missing = set(undefined(cfg))
        if not bad:
            return result(rule, name, True, f"all {len(cfg.nonterminals)} nonterminals of {name} are productive",
                          span, claim)
        parts = [f"{n} (no production)" if n in missing else n for n in bad]
        return result(rule, name, False, f"unproductive nonterminals of {name}: {', '.join(parts)}", span, claim,
                      unproductive=bad, undefined=sorted(missing))
    if prop == "reachable":
        reach = reachable(cfg)
        bad = [n for n in cfg.nonterminals if n not in reach]
        return result(rule, name, not bad, f"every nonterminal of {name} is reachable from {cfg.start}" if not bad
                      else f"unreachable from {cfg.start}: {', '.join(bad)}", span, claim, unreachable=bad)
    if prop == "nullable":
        ok = cfg.start in nullable(cfg)
        return result(rule, name, ok, f"{cfg.start} derives ε" if ok else f"{cfg.start} does not derive ε",
                      span, claim)
    if prop == "nonempty":
        words = shortest_words(cfg)
        if cfg.start in words:
            return result(rule, name, True, f"L({name}) contains {_show(words[cfg.start])}", span, claim)
        return result(rule, name, False, f"L({name}) is empty: {cfg.start} is unproductive", span, claim)
    if prop == "ll1":
        _, conflicts = ll1_table(cfg)
        if not conflicts:
            return result(rule, name, True, f"{name} is LL(1)", span, claim)
        recs = left_recursion(cfg)
        text = f"{name} is not LL(1): " + "; ".join(str(c) for c in conflicts)
        if recs:
            text += f" (caused by {recs[0]})"
        return result(rule, name, False, text, span, claim, conflicts=[c.to_json() for c in conflicts],
                      left_recursion=[r.to_json() for r in recs])
    if prop == "left_recursion_free":
        recs = left_recursion(cfg)
        return result(rule, name, not recs, f"{name} has no left recursion" if not recs
                      else "; ".join(str(r) for r in recs), span, claim, left_recursion=[r.to_json() for r in recs])
    if prop == "unambiguous":
        bound = parse_bound(claim.argument if claim else None, ctx.options.ambiguity_bound)
        if bound is None:
            return error_result(rule, name, f"bad bound {claim.argument!r}: write `unambiguous`, "
                                            "`unambiguous 8` or `unambiguous up_to_8`", span, claim)
        amb = find_ambiguity(cfg, bound, ctx.options.ambiguity_limit)
        if amb is None:
            return result(rule, name, True, f"no string of length ≤ {bound} has two parse trees in {name}",
                          span, claim, bound=bound)
        return result(rule, name, False, f"{name} is ambiguous: {amb}", span, claim, amb.word, bound=bound,
                      trees=[str(t) for t in amb.trees], cyclic=amb.cyclic)
    if prop == "within":
        if claim is None or not claim.argument:
            return error_result(rule, name, f"`check {name} within` needs a specification", span, claim)
        spec_name, spec = spec_automaton(claim.argument, ctx, span)
        dfa: Dfa = as_dfa(spec)
        w = cfg_counterexample(cfg, dfa, ctx.options.product_limit)
        if w is None:
            return result(rule, name, True, f"L({name}) ⊆ L({spec_name})", span, claim)
        return result(rule, name, False, f"L({name}) ⊄ L({spec_name}): {name} derives {_show(w)}, which "
                                         f"{spec_name} rejects", span, claim, w)
    known = ", ".join(r.id.split(".", 1)[1] for r in RULES)
    return error_result(rule, name, f"unknown property {prop!r} of grammar {name} (known: {known})", span, claim)


def evaluate(claim: Claim, ctx: Context) -> Result | None:
    decl = ctx.domain.grammar_map.get(claim.subject)
    if decl is None or claim.property in ("box", "diamond"):
        return None
    prop = _ALIASES.get(claim.property, claim.property)
    try:
        return _evaluate(prop, decl, ctx, claim, claim.span)
    except MgError as exc:
        return error_result(f"grammar.{prop}", decl.name, exc, claim.span, claim)


def builtins(ctx: Context) -> Iterable[Result]:
    """Useful symbols and LL(1)-ness, which the Motion Grammar runtime relies on."""
    for decl in ctx.domain.grammars:
        for prop in ("productive", "reachable", "ll1"):
            try:
                yield _evaluate(prop, decl, ctx, None, decl.span)
            except MgError as exc:
                yield error_result(f"grammar.{prop}", decl.name, exc, decl.span, None)


def _sorted(symbols, order: dict[str, int]) -> list[str]:
    return sorted(symbols, key=lambda s: order.get(s, len(order)))


def artefacts(ctx: Context) -> Iterable[Artefact]:
    for decl in ctx.domain.grammars:
        try:
            cfg = grammar_cfg(decl, ctx)
        except MgError:
            continue
        first, follow = first_follow(cfg)
        table, conflicts = ll1_table(cfg)
        order = {s: i for i, s in enumerate(cfg.terminals + (END, EPSILON))}
        yield Artefact("grammar", decl.name, {
            "start": cfg.start,
            "productions": [str(p) for p in cfg.productions],
            "nonterminals": list(cfg.nonterminals),
            "terminals": list(cfg.terminals),
            "nullable": [n for n in cfg.nonterminals if n in nullable(cfg)],
            "first": {n: _sorted(first[n], order) for n in cfg.nonterminals},
            "follow": {n: _sorted(follow[n], order) for n in cfg.nonterminals},
            "ll1_table": [{"nonterminal": a, "terminal": t, "production": str(p)} for (a, t), p in table.items()],
            "conflicts": [c.to_json() for c in conflicts],
        })
