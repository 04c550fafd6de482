"""Finite automata over opaque symbols: regex ↔ NFA ↔ DFA, minimization, operations and decisions.

Seed 001, Section V: demonstration strings → union regex → NFA (McNaughton–Yamada–Thompson) → minimum
DFA (Brzozowski's double reversal). Here every stage is a plain function over frozen values:

Values
    `Nfa`         states ``0..n-1``, several starts, ε-moves labelled `EPS` (None)
    `Dfa`         partial (missing move = implicit dead state), transitions in numpy CSR arrays;
                  ``dfa.table[q]`` is ``{symbol: target}``, ``dfa.accepting`` a frozenset,
                  ``dfa.n_states`` / ``dfa.n_transitions`` / ``dfa.edges()`` / ``dfa.to_json()``
    `Regex`       `Sym`, `Eps`, `Empty`, `Concat`, `Union`, `Star`, `Plus`, `Optional` (frozen)
    `Word`        a tuple of symbols

Regular expressions
    ``parse_regex(text, path, line, column) -> Regex``   tokens are "quoted" or identifiers; ``eps`` is ε
    ``format_regex(regex) -> str``                        round-trips with `parse_regex`

Constructions
    ``thompson(regex) -> Nfa``                            McNaughton–Yamada–Thompson
    ``determinize(nfa, max_states=MAX_SUBSET_STATES) -> Dfa``   subset construction with ε-closure
    ``minimize(dfa_or_nfa, method="hopcroft"|"brzozowski") -> Dfa``   canonical trim minimal DFA
    ``from_strings(strings, method="levels"|"incremental") -> Dfa``   minimal acyclic DFA, linear time
    ``canonical(dfa)``                                    BFS renumbering by sorted symbols, trimmed
    ``to_regex(dfa) -> Regex``                            state elimination
    ``to_dot(automaton, name) -> str``                    Graphviz

Operations (each returns the canonical trim minimal `Dfa`; arguments may be Dfa, Nfa or Regex)
    ``intersection``, ``union``, ``difference``, ``symmetric_difference``, ``complement(a, alphabet)``,
    ``concatenate``, ``star``, ``reversal``

Decisions (shortest, then least, counterexamples)
    ``accepts(automaton, word)``, ``is_empty``, ``shortest_word``, ``is_finite``,
    ``included(a, b) -> (bool, Word | None)``, ``equivalent(a, b) -> (bool, Word | None)``,
    ``words(a, max_length, limit)`` (bounded enumeration)

Properties of a `Dfa`: ``is_trim``, ``is_complete(dfa, alphabet)``, ``is_minimal``;
of an `Nfa`: ``is_deterministic``.

Limits: `MAX_SUBSET_STATES`, `MAX_BRZOZOWSKI_STATES` and `MAX_REGEX_SIZE`; passing one raises
`dsl.core.diagnostics.LimitExceeded` naming the option that raises it (``max_states``, ``max_size``).

>>> dfa = minimize(thompson(parse_regex("(a | b)* a b b")))
>>> dfa.n_states, accepts(dfa, "b a b b".split()), accepts(dfa, ["a", "b"])
(4, True, False)
"""
from __future__ import annotations

import numpy as np

from dsl.automata.acyclic import from_strings
from dsl.automata.construct import MAX_SUBSET_STATES, determinize, epsilon_closure, thompson
from dsl.automata.decide import equivalent, included, is_empty, is_finite, shortest_word, words
from dsl.automata.dot import to_dot
from dsl.automata.eliminate import MAX_REGEX_SIZE, to_regex
from dsl.automata.fa import EPS, Dfa, Nfa, Word, accepts, dfa_to_nfa
from dsl.automata.minimization import MAX_BRZOZOWSKI_STATES, brzozowski, canonical, coreachable, hopcroft, minimize, reverse
from dsl.automata.ops import (as_dfa, complement, concatenate, difference, intersection, reversal, star,
                  symmetric_difference, union, with_alphabet)
from dsl.automata.regex import (Concat, Empty, Eps, Optional, Plus, Regex, Star, Sym, Union, format_regex,
                    format_symbol, parse_regex, word_regex)


def is_trim(dfa: Dfa) -> bool:
    """Every state reachable from the start and (but the start) able to reach acceptance; no dead state."""
    return canonical(dfa).n_states == dfa.n_states


def is_complete(dfa: Dfa, alphabet=()) -> bool:
    """Every state has a move on every symbol of the alphabet (with `alphabet` added)."""
    k = len(set(dfa.alphabet) | set(alphabet))
    return bool(np.all(np.diff(dfa.offsets) == k))


def is_minimal(dfa: Dfa) -> bool:
    """No smaller partial DFA has the same language (the trim minimal DFA has as many states)."""
    return hopcroft(dfa).n_states == canonical(dfa).n_states == dfa.n_states


def is_deterministic(nfa: Nfa) -> bool:
    """One start state, no ε-move and at most one move per state and symbol."""
    if len(nfa.starts) != 1:
        return False
    seen = set()
    for q, s, _ in nfa.transitions:
        if s is EPS or (q, s) in seen:
            return False
        seen.add((q, s))
    return True


__all__ = [
    "Concat", "Dfa", "EPS", "Empty", "Eps", "MAX_BRZOZOWSKI_STATES", "MAX_REGEX_SIZE", "MAX_SUBSET_STATES", "Nfa", "Optional",
    "Plus", "Regex", "Star", "Sym", "Union", "Word", "accepts", "as_dfa", "brzozowski", "canonical",
    "complement", "concatenate", "coreachable", "determinize", "dfa_to_nfa", "difference", "epsilon_closure",
    "equivalent", "format_regex", "format_symbol", "from_strings", "hopcroft", "included", "intersection",
    "is_complete", "is_deterministic", "is_empty", "is_finite", "is_minimal", "is_trim", "minimize",
    "parse_regex", "reversal", "reverse", "shortest_word", "star", "symmetric_difference", "thompson",
    "to_dot", "to_regex", "union", "with_alphabet", "word_regex", "words",
]
