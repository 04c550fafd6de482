"""Context-free grammars of the `.mg` `grammar` declarations and their analyses: the grammar value and its
construction (`dsl.cfg.grammar`: `Cfg`, `cfg_from_grammar`), nullable/FIRST/FOLLOW sets and the LL(1) table
(the Motion Grammar runtime's compile step), left recursion, productivity and reachability, bounded
ambiguity search (`dsl.cfg.ambiguity`) and regular approximation (`dsl.cfg.regular`).

Public names:

- `Cfg`: A context-free grammar
- `END`: The end-of-input marker in FOLLOW sets and LL(1) tables
- `EPSILON`: The empty string in FIRST sets (as in the dragon book)
- `MAX_AMBIGUITY_ENTRIES`: How many (nonterminal, string) entries the bounded search may hold
- `MAX_PRODUCT_ITEMS`: How many product items ``(symbol or production prefix, p, q)`` the inclusion check may derive
- `cfg_counterexample`: A shortest word of L(cfg) that `dfa` rejects, or None when L(cfg) ⊆ L(dfa)
- `cfg_from_grammar`: The context-free skeleton of a Motion Grammar (see the module docstring for the mapping)
- `expr_text`: The canonical text of an expression, with only the parentheses that precedence needs
- `find_ambiguity`: The shortest sentence of length ≤ `max_length` with two parse trees from the start symbol, or None
- `first_follow`: ``(FIRST, FOLLOW)`` — the pair an LL(1) parser generator needs
- `guard_terminal`: The terminal a guard stands for
- `left_recursion`: Every left-recursive nonterminal's shortest cycle, each cycle reported once (rotations merged)
- `ll1_table`: The predictive parsing table M[A, a] and its conflicts (dragon book, Algorithm 4.31)
- `nullable`: Nonterminals that derive the empty string
- `productive`: Nonterminals that derive at least one string of terminals
- `reachable`: Nonterminals that occur in some sentential form derived from the start symbol
- `shortest_words`: A shortest terminal string for every productive nonterminal (Knuth's generalization of Dijkstra)
- `undefined`: Nonterminals that are referenced but have no production at all
"""
from __future__ import annotations

from .ambiguity import find_ambiguity, MAX_AMBIGUITY_ENTRIES
from .grammar import (Cfg, cfg_from_grammar, END, EPSILON, expr_text, first_follow, guard_terminal,
    left_recursion, ll1_table, nullable, productive, reachable, shortest_words, undefined)
from .regular import cfg_counterexample, MAX_PRODUCT_ITEMS

__all__ = [
    "Cfg", "cfg_counterexample", "cfg_from_grammar", "END", "EPSILON", "expr_text", "find_ambiguity",
    "first_follow", "guard_terminal", "left_recursion", "ll1_table", "MAX_AMBIGUITY_ENTRIES", "MAX_PRODUCT_ITEMS",
    "nullable", "productive", "reachable", "shortest_words", "undefined",
]
