"""A task automaton on top of a Motion Grammar: the DFA as a right-linear grammar whose symbols expand.

For every state q of the DFA (numbered ``<task_q>``) and transition q —σ→ r the grammar has
``<task_q> -> σ E(σ) <task_r>``, where σ is a bare terminal (the task symbol read from the plan or the
operator) and E(σ) the nonterminal that performs it (Fig. 13's ``<connect(o_i, c_j, o_k, c_l)>``); an
accepting state also has ``<task_q> -> ε``. The result is LL(1) whenever the expansion grammar is, because a
DFA never has two transitions on one symbol. The expansion grammar's productions follow, so the start symbol
is the DFA's start state.
"""
from __future__ import annotations

from typing import Callable

from dsl.automata import Dfa
from dsl.core import GrammarDecl, NonterminalRef, Production, Terminal


def task_grammar(dfa: Dfa, expansion: GrammarDecl, expand: Callable[[str], NonterminalRef | None],
                 name: str = "task", prefix: str = "task_") -> GrammarDecl:
    """The combined grammar (see the module docstring); `expand(σ)` gives E(σ), or None for no expansion."""
    heads = {p.lhs for p in expansion.productions}
    while any(h.startswith(prefix) for h in heads):
        prefix = "_" + prefix
    order = [dfa.start] + [q for q in range(len(dfa.final)) if q != dfa.start]
    table = dfa.table
    prods: list[Production] = []
    for q in order:
        for sym, target in sorted(table[q].items()):
            rhs: list = [Terminal(sym)]
            ref = expand(sym)
            if ref is not None:
                rhs.append(ref)
            rhs.append(NonterminalRef(f"{prefix}{target}"))
            prods.append(Production(f"{prefix}{q}", (), tuple(rhs), expansion.span))
        if q in dfa.accepting:
            prods.append(Production(f"{prefix}{q}", (), (), expansion.span))
    return GrammarDecl(name, tuple(prods) + expansion.productions, expansion.span)
