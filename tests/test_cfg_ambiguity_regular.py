"""Bounded ambiguity (dsl.cfg.ambiguity) and inclusion of a CFG in a regular language (dsl.cfg.regular)."""
from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dsl.automata.fa import Dfa, accepts
from dsl.cfg.grammar import Cfg
from dsl.cfg.ambiguity import ParseTree, find_ambiguity
from dsl.cfg.regular import cfg_counterexample, cfg_intersection_word, cfg_within
from dsl.core.diagnostics import LimitExceeded


def _leaves(tree) -> tuple[str, ...]:
    if isinstance(tree, str):
        return (tree,)
    return tuple(x for c in tree.children for x in _leaves(c))


def test_ambiguous_expression_grammar_gives_its_string_and_two_trees():
    g = Cfg.build("E", [("E", ("E", "+", "E")), ("E", ("id",))])
    amb = find_ambiguity(g, 6)
    assert amb is not None and amb.word == ("id", "+", "id", "+", "id")
    t1, t2 = amb.trees
    assert isinstance(t1, ParseTree) and t1 != t2
    assert _leaves(t1) == _leaves(t2) == amb.word


def test_ambiguity_beyond_the_bound_is_not_found():
    g = Cfg.build("E", [("E", ("E", "+", "E")), ("E", ("id",))])
    assert find_ambiguity(g, 4) is None


def test_dangling_else_is_ambiguous():
    g = Cfg.build("S", [("S", ("if", "b", "then", "S")), ("S", ("if", "b", "then", "S", "else", "S")),
                        ("S", ("a",))])
    amb = find_ambiguity(g, 9)
    assert amb is not None
    assert " ".join(amb.word) == "if b then if b then a else a"


def test_unambiguous_grammars():
    balanced = Cfg.build("S", [("S", ("(", "S", ")", "S")), ("S", ())])
    assert find_ambiguity(balanced, 8) is None


def test_ambiguity_through_empty_derivations():
    g = Cfg.build("S", [("S", ("A", "x")), ("A", ("N",)), ("A", ("M",)), ("N", ()), ("M", ())])
    amb = find_ambiguity(g, 3)
    assert amb is not None and amb.word == ("x",)


def test_cyclic_grammar_is_infinitely_ambiguous():
    g = Cfg.build("S", [("S", ("A", "x")), ("A", ("B",)), ("B", ("A",)), ("B", ("y",))])
    amb = find_ambiguity(g, 2)
    assert amb is not None and amb.cyclic in {"A", "B"} and amb.word == ("y", "x")


def test_ambiguity_limit():
    g = Cfg.build("S", [("S", ("S", "S")), ("S", ("a",)), ("S", ("b",)), ("S", ("c",))])
    with pytest.raises(LimitExceeded, match="--ambiguity-limit"):
        find_ambiguity(Cfg.build("S", [("S", ("a", "S")), ("S", ("b", "S")), ("S", ("c", "S")), ("S", ())]),
                       12, limit=100)
    assert find_ambiguity(g, 5).word == ("a", "a", "a")


def _count_trees(cfg: Cfg, word: tuple[str, ...], cap: int = 2) -> int:
    """Brute force (no ε-productions in the strategy below): parse trees of `word` from the start."""
    from functools import lru_cache

    @lru_cache(maxsize=None)
    def count(sym: str, i: int, j: int) -> int:
        if not cfg.is_nonterminal(sym):
            return int(j == i + 1 and word[i] == sym)
        total = 0
        for p in cfg.productions_of(sym):
            total += seq(p.rhs, i, j)
        return min(total, cap)

    @lru_cache(maxsize=None)
    def seq(rhs: tuple[str, ...], i: int, j: int) -> int:
        if not rhs:
            return int(i == j)
        if len(rhs) == 1:
            return count(rhs[0], i, j)
        return min(sum(count(rhs[0], i, k) * seq(rhs[1:], k, j) for k in range(i + 1, j)), cap)

    return count(cfg.start, 0, len(word))


@st.composite
def eps_free_grammars(draw) -> Cfg:
    # no ε and no unit productions: every symbol covers ≥ 1 terminal, so brute force terminates
    rhs = st.one_of(st.tuples(st.sampled_from("ab")),
                    st.tuples(st.sampled_from(["S", "A", "a", "b"]), st.sampled_from(["S", "A", "a", "b"])))
    prods = draw(st.lists(st.tuples(st.sampled_from(["S", "A"]), rhs), min_size=1, max_size=6))
    return Cfg.build("S", prods)


@settings(max_examples=40, deadline=None)
@given(eps_free_grammars())
def test_bounded_ambiguity_agrees_with_brute_force(cfg):
    bound = 5
    amb = find_ambiguity(cfg, bound)
    # `A` is a terminal when it has no production; duplicate productions are two different parse trees
    ambiguous = [w for n in range(1, bound + 1) for w in itertools.product(cfg.terminals, repeat=n)
                 if _count_trees(cfg, w) >= 2]
    if amb is None:
        assert ambiguous == []
    else:
        assert _count_trees(cfg, amb.word) >= 2
        assert len(amb.word) == min(len(w) for w in ambiguous)


# ----------------------------------------------------------------------------------------------- inclusion

A_STAR_B_STAR = Dfa.from_edges("ab", 2, 0, [0, 1], [(0, "a", 0), (0, "b", 1), (1, "b", 1)])
EVEN_A = Dfa.from_edges("ab", 2, 0, [0], [(0, "a", 1), (1, "a", 0), (0, "b", 0), (1, "b", 1)])
ANBN = Cfg.build("S", [("S", ("a", "S", "b")), ("S", ())])


def test_anbn_within_a_star_b_star():
    assert cfg_within(ANBN, A_STAR_B_STAR)
    assert cfg_counterexample(ANBN, A_STAR_B_STAR) is None


def test_anbn_not_within_even_a_with_shortest_counterexample():
    assert cfg_counterexample(ANBN, EVEN_A) == ("a", "b")


def test_terminals_outside_the_automaton_alphabet_are_rejected():
    g = Cfg.build("S", [("S", ("a", "c")), ("S", ("a", "a"))])
    assert cfg_counterexample(g, EVEN_A) == ("a", "c")
    assert cfg_intersection_word(g, EVEN_A) == ("a", "a")


def test_motion_grammar_step_loop_within_spec():
    step = Cfg.build("step", [("step", ("tick", "step")), ("step", ("done",))])
    spec = Dfa.from_edges(["tick", "done"], 2, 0, [1], [(0, "tick", 0), (0, "done", 1)])
    assert cfg_within(step, spec)
    only_two = Dfa.from_edges(["tick", "done"], 4, 0, [3],
                              [(0, "tick", 1), (1, "tick", 2), (2, "done", 3)])
    assert cfg_counterexample(step, only_two) == ("done",)


def _enumerate_cfg(cfg: Cfg, max_len: int) -> set[tuple[str, ...]]:
    words: set[tuple[str, ...]] = set()
    for n in range(max_len + 1):
        for w in itertools.product(cfg.terminals, repeat=n):
            if _count_trees(cfg, w, cap=1):
                words.add(w)
    return words


@st.composite
def small_dfas(draw) -> Dfa:
    n = draw(st.integers(1, 3))
    edges = []
    for q in range(n):
        for a in "ab":
            t = draw(st.one_of(st.none(), st.integers(0, n - 1)))
            if t is not None:
                edges.append((q, a, t))
    acc = draw(st.lists(st.integers(0, n - 1), max_size=n))
    return Dfa.from_edges("ab", n, 0, acc, edges)


@settings(max_examples=40, deadline=None)
@given(eps_free_grammars(), small_dfas())
def test_inclusion_agrees_with_brute_force(cfg, dfa):
    cex = cfg_counterexample(cfg, dfa)
    outside = sorted((w for w in _enumerate_cfg(cfg, 5) if not accepts(dfa, w)), key=len)
    if cex is None:
        assert outside == []
    else:
        assert _count_trees(cfg, cex, cap=1) and not accepts(dfa, cex)
        if outside:
            assert len(cex) == len(outside[0])
