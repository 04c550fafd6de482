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

Public names:

- `Concat`: regex concatenation of `items`
- `Dfa`: A partial deterministic automaton
- `EPS`: The label of an ε-transition in an `Nfa`
- `Empty`: The empty language ∅ (written ``∅``)
- `Eps`: The empty word ε (written ``eps``)
- `MAX_BRZOZOWSKI_STATES`: Most states either determinization of Brzozowski's double reversal may create
- `MAX_REGEX_SIZE`: Most symbols and operators the expressions on the edges may hold together while states are eliminated
- `MAX_SUBSET_STATES`: Most DFA states a subset construction may create
- `Nfa`: A nondeterministic automaton with ε-moves
- `Optional`: regex ``item?``
- `Plus`: regex ``item+``
- `Regex`: a regular expression over opaque symbols (any of the regex values)
- `Star`: regex ``item*``
- `Sym`: One symbol (an opaque token)
- `Union`: regex union of `items`
- `Word`: A word (string of the language)
- `accepts`: True when the automaton accepts `word` (a sequence of symbols)
- `as_dfa`: A `Dfa` for a `Dfa` (itself), an `Nfa` (subset construction) or a `Regex` (Thompson, then subset)
- `brzozowski`: Brzozowski's double reversal, the seed's algorithm
- `canonical`: Renumber canonically (BFS by ascending symbol), dropping unreachable states, and with `trim` also the states that cannot reach acceptance
- `complement`: Σ* − L(a), where Σ is `alphabet` together with the automaton's own alphabet
- `concatenate`: the minimal DFA of L(a)·L(b)
- `coreachable`: Boolean mask of states from which an accepting state can be reached
- `determinize`: The subset construction
- `dfa_to_nfa`: The same automaton seen as an `Nfa` (one start state, no ε)
- `difference`: the minimal DFA of L(a) − L(b)
- `epsilon_closure`: The states reachable from `states` by ε-moves alone (including `states`)
- `equivalent`: whether L(a) = L(b), with a shortest counterexample
- `format_regex`: The text of `regex`, with the fewest parentheses the precedence needs
- `format_symbol`: A symbol as written in a regex or `.mg` file
- `from_strings`: The canonical trim minimal DFA accepting exactly `strings` (each a sequence of symbols)
- `hopcroft`: Hopcroft's partition refinement, O(m log n) on the partial DFA (Valmari–Lehtinen)
- `included`: whether L(a) ⊆ L(b), with a shortest counterexample
- `intersection`: the minimal DFA of L(a) ∩ L(b)
- `is_complete`: Every state has a move on every symbol of the alphabet (with `alphabet` added)
- `is_deterministic`: One start state, no ε-move and at most one move per state and symbol
- `is_empty`: True when the automaton accepts nothing
- `is_finite`: True when the language is finite
- `is_minimal`: No smaller partial DFA has the same language (the trim minimal DFA has as many states)
- `is_trim`: Every state reachable from the start and (but the start) able to reach acceptance
- `minimize`: the canonical trim minimal DFA, by ``"hopcroft"`` (default) or ``"brzozowski"``
- `parse_regex`: Parse `text` into a normal-form `Regex`
- `reversal`: The reversed language {w reversed | w ∈ L(a)}
- `reverse`: the reversal of an automaton, as an NFA
- `shortest_word`: The shortest (then least) accepted word, or None when the language is empty
- `star`: the minimal DFA of L(a)*
- `symmetric_difference`: the minimal DFA of L(a) △ L(b)
- `thompson`: The McNaughton–Yamada–Thompson NFA of `regex`
- `to_dot`: an automaton as Graphviz DOT text
- `to_regex`: A regular expression for the language of `dfa` (∅ for the empty language)
- `union`: the minimal DFA of L(a) ∪ L(b)
- `regex_union`: Union in normal form (the regex constructor behind `union_regex`)
- `with_alphabet`: The same automaton over a larger alphabet (symbol indices renumbered)
- `word_regex`: The regular expression of one word
- `words`: The accepted words of length ≤ `max_length` in length-then-lexicographic order (at most `limit`)
- `IDENT`: the pattern of a symbol written without quotes
- `regex_concat`: Concatenation in normal form (nested concatenations flattened
- `longest_word_length`: The length of the longest accepted word of a finite language (None when infinite or empty)
"""
from __future__ import annotations

from .acyclic import from_strings
from .construct import determinize, MAX_SUBSET_STATES, thompson
from .decide import equivalent, included, is_empty, is_finite, longest_word_length, shortest_word, words
from .dot import to_dot
from .eliminate import MAX_REGEX_SIZE, to_regex
from .fa import accepts, epsilon_closure, Dfa, dfa_to_nfa, EPS, Nfa, Word
from .minimization import brzozowski, canonical, coreachable, hopcroft, MAX_BRZOZOWSKI_STATES, minimize, reverse
from .properties import is_complete, is_deterministic, is_minimal, is_trim
from .ops import (as_dfa, complement, concatenate, difference, intersection, reversal, star, symmetric_difference,
    union, with_alphabet)
from .regex import (Concat, Empty, Eps, format_regex, format_symbol, IDENT, Optional, parse_regex, Plus,
    Regex, Star, Sym, Union, word_regex)
from .regex import concat as regex_concat, union as regex_union

__all__ = [
    "regex_concat", "regex_union",
    "accepts", "as_dfa", "brzozowski", "canonical", "complement", "Concat", "concatenate",
    "coreachable", "determinize", "Dfa", "dfa_to_nfa", "difference", "Empty", "EPS", "Eps", "epsilon_closure",
    "equivalent", "format_regex", "format_symbol", "from_strings", "hopcroft", "IDENT", "included",
    "intersection", "is_complete", "is_deterministic", "is_empty", "is_finite", "is_minimal", "is_trim",
    "longest_word_length", "MAX_BRZOZOWSKI_STATES", "MAX_REGEX_SIZE", "MAX_SUBSET_STATES", "minimize", "Nfa",
    "Optional", "parse_regex", "Plus", "Regex", "reversal", "reverse", "shortest_word", "Star", "star", "Sym",
    "symmetric_difference", "thompson", "to_dot", "to_regex", "Union", "union", "with_alphabet", "Word",
    "word_regex", "words",
]
