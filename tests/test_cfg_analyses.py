"""Grammar analyses of dsl.cfg: the dragon book's expression grammar, dangling else, left recursion,
useless symbols, and the Motion Grammars of seed 001 (Figs. 12–13) read as context-free grammars."""
from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dsl.cfg.grammar import (END, EPSILON, Cfg, cfg_from_grammar, cyclic_nonterminals, first_follow, first_of,
                     first_sets, guard_terminal, guards, left_recursion, ll1_table, nullable, productive, reachable,
                     shortest_words, trim, undefined)
from dsl.core.diagnostics import MgError
from dsl.core.ir import (Assign, BinOp, Call, GrammarDecl, Guard, Name, NonterminalRef, Num, Production,
                    SemanticAction, Terminal, UnOp)

# The dragon book's grammar 4.28: E → T E', E' → + T E' | ε, T → F T', T' → * F T' | ε, F → ( E ) | id
EXPR = Cfg.build("E", [
    ("E", ("T", "E'")),
    ("E'", ("+", "T", "E'")),
    ("E'", ()),
    ("T", ("F", "T'")),
    ("T'", ("*", "F", "T'")),
    ("T'", ()),
    ("F", ("(", "E", ")")),
    ("F", ("id",)),
])

# Dangling else, as in the dragon book (Example 4.33): S → i E t S S' | a, S' → e S | ε, E → b
DANGLING = Cfg.build("S", [
    ("S", ("i", "E", "t", "S", "S'")),
    ("S", ("a",)),
    ("S'", ("e", "S")),
    ("S'", ()),
    ("E", ("b",)),
])


def test_expression_grammar_first_sets_exactly():
    first, _ = first_follow(EXPR)
    assert {n: set(first[n]) for n in EXPR.nonterminals} == {
        "E": {"(", "id"}, "T": {"(", "id"}, "F": {"(", "id"},
        "E'": {"+", EPSILON}, "T'": {"*", EPSILON},
    }


def test_expression_grammar_follow_sets_exactly():
    _, follow = first_follow(EXPR)
    assert {n: set(follow[n]) for n in EXPR.nonterminals} == {
        "E": {")", END}, "E'": {")", END},
        "T": {"+", ")", END}, "T'": {"+", ")", END},
        "F": {"+", "*", ")", END},
    }


def test_expression_grammar_ll1_table_exactly():
    table, conflicts = ll1_table(EXPR)
    assert conflicts == ()
    assert {k: str(p) for k, p in table.items()} == {
        ("E", "id"): "E → T E'", ("E", "("): "E → T E'",
        ("E'", "+"): "E' → + T E'", ("E'", ")"): "E' → ε", ("E'", END): "E' → ε",
        ("T", "id"): "T → F T'", ("T", "("): "T → F T'",
        ("T'", "+"): "T' → ε", ("T'", "*"): "T' → * F T'", ("T'", ")"): "T' → ε", ("T'", END): "T' → ε",
        ("F", "id"): "F → id", ("F", "("): "F → ( E )",
    }


def test_dangling_else_conflict_names_both_productions():
    table, conflicts = ll1_table(DANGLING)
    assert len(conflicts) == 1
    (c,) = conflicts
    assert (c.nonterminal, c.terminal) == ("S'", "e")
    assert [str(p) for p in c.productions] == ["S' → e S", "S' → ε"]
    assert "S' → e S | S' → ε" in str(c)
    # the table keeps the earliest production: else binds to the nearest then
    assert str(table[("S'", "e")]) == "S' → e S"


def test_first_of_sequence_and_nullable():
    first = first_sets(EXPR)
    assert first_of(first, ("E'", "T'")) == {"+", "*", EPSILON}
    assert first_of(first, ("E'", "F")) == {"+", "(", "id"}
    assert nullable(EXPR) == {"E'", "T'"}


def test_direct_left_recursion():
    g = Cfg.build("E", [("E", ("E", "+", "T")), ("E", ("T",)), ("T", ("id",))])
    (rec,) = left_recursion(g)
    assert rec.direct and rec.cycle == ("E", "E")
    assert [str(p) for p in rec.productions] == ["E → E + T"]


def test_indirect_left_recursion_through_nullable_prefix():
    # A → B a | c, B → N A b, N → ε : A ⇒ B a ⇒ N A b a ⇒ A b a
    g = Cfg.build("A", [("A", ("B", "a")), ("A", ("c",)), ("B", ("N", "A", "b")), ("N", ())])
    recs = left_recursion(g)
    assert len(recs) == 1
    (rec,) = recs
    assert not rec.direct
    assert set(rec.cycle) == {"A", "B"} and rec.cycle[0] == rec.cycle[-1]
    assert "indirect left recursion" in str(rec)


def test_no_left_recursion_in_expression_grammar():
    assert left_recursion(EXPR) == ()


def test_useless_symbols():
    g = Cfg.build("S", [("S", ("a",)), ("S", ("U", "b")), ("U", ("U", "c")), ("R", ("d",))])
    assert productive(g) == {"S", "R"}
    assert reachable(g) == {"S", "U"}
    t = trim(g)
    assert [str(p) for p in t.productions] == ["S → a"]
    assert t.terminals == ("a",)


def test_cyclic_nonterminals():
    g = Cfg.build("S", [("S", ("A",)), ("A", ("S", "N")), ("A", ("x",)), ("N", ())])
    assert cyclic_nonterminals(g) == {"S", "A"}
    assert cyclic_nonterminals(EXPR) == frozenset()


def test_shortest_words():
    words = shortest_words(EXPR)
    assert words["E"] == ("id",) and words["E'"] == ()


def test_cfg_rejects_overlapping_symbols():
    with pytest.raises(ValueError):
        Cfg(("S",), ("S",), (), "S")


# ----------------------------------------------------------------------------------------------- seed 001


def _fig12() -> GrammarDecl:
    t, t0, t1, t3 = Name("t"), Name("t0"), Name("t1"), Name("t3")
    act = SemanticAction((Assign("x_r", BinOp("+", Name("x_0"), BinOp("*", BinOp("*", Num(0.5), Name("a_m")),
                                                                       BinOp("^", t, Num(2))))),))
    return GrammarDecl("trapezoid", (
        Production("T1", (), (Guard(BinOp(">=", t, t0)), act, NonterminalRef("T2"))),
        Production("T2", (), (Guard(BinOp(">=", t, t1)), SemanticAction((Assign("v_r", Name("v_m")),)),
                               NonterminalRef("T3"))),
        Production("T3", (), (Guard(BinOp(">=", t, Name("t2"))), NonterminalRef("T4"))),
        Production("T4", (), (Guard(BinOp(">=", t, t3)), SemanticAction((Assign("v_r", Num(0)),)))),
    ))


def _fig13() -> GrammarDecl:
    near = Guard(BinOp("<", UnOp("norm", BinOp("-", Name("x"), Name("x_r"))), Name("eps")))
    placed = Call("placed", (Name("o_i"),))
    conn = NonterminalRef("connect", (Name("o_i"), Name("c_j"), Name("o_k"), Name("c_l")))
    return GrammarDecl("pick_place", (
        Production("connect", ("o_i", "c_j", "o_k", "c_l"),
                   (Guard(UnOp("not", placed)), NonterminalRef("P", (Name("x_i"), Name("x_ws"))), conn)),
        Production("connect", ("o_i", "c_j", "o_k", "c_l"),
                   (Guard(placed), NonterminalRef("P", (Name("x_k"), Name("x_i"))))),
        Production("P", ("a", "b"), (NonterminalRef("pick"), NonterminalRef("place"))),
        Production("pick", (), (NonterminalRef("move"), NonterminalRef("grasp"))),
        Production("place", (), (NonterminalRef("move"), NonterminalRef("ungrasp"))),
        Production("move", (), (Terminal("T1"), near)),
        Production("grasp", (), (SemanticAction((Call("close"),)), near)),
        Production("ungrasp", (), (SemanticAction((Call("open"),)), near)),
    ))


def test_fig12_trapezoid_grammar_as_cfg():
    cfg = cfg_from_grammar(_fig12())
    assert cfg.start == "T1"
    assert cfg.nonterminals == ("T1", "T2", "T3", "T4")
    assert cfg.terminals == ("[t >= t0]", "[t >= t1]", "[t >= t2]", "[t >= t3]")
    assert [p.rhs for p in cfg.productions][:2] == [("[t >= t0]", "T2"), ("[t >= t1]", "T3")]
    # semantic actions are no symbols: T4 → [t >= t3]
    assert cfg.productions[3].rhs == ("[t >= t3]",)
    table, conflicts = ll1_table(cfg)
    assert conflicts == () and str(table[("T1", "[t >= t0]")]) == "T1 → [t >= t0] T2"
    assert shortest_words(cfg)["T1"] == ("[t >= t0]", "[t >= t1]", "[t >= t2]", "[t >= t3]")


def test_fig13_pick_and_place_grammar_is_ll1_on_its_guards():
    cfg = cfg_from_grammar(_fig13())
    assert cfg.start == "connect"
    assert "[not placed(o_i)]" in cfg.terminals and "[placed(o_i)]" in cfg.terminals
    assert "[|x - x_r| < eps]" in cfg.terminals
    assert set(guards(_fig13())) == {t for t in cfg.terminals if t.startswith("[")}
    table, conflicts = ll1_table(cfg)
    assert conflicts == ()
    # the token the sensors produce picks the production (Fig. 2): production i of the grammar is i here
    assert table[("connect", "[placed(o_i)]")].index == 1
    assert table[("connect", "[not placed(o_i)]")].index == 0
    assert productive(cfg) == set(cfg.nonterminals) and undefined(cfg) == ()
    assert left_recursion(cfg) == ()


def test_guard_printing_keeps_needed_parentheses():
    e = BinOp("*", BinOp("+", Name("a"), Name("b")), UnOp("-", Name("c")))
    assert guard_terminal(Guard(e)) == "[(a + b) * -c]"
    assert guard_terminal(Guard(BinOp("^", Name("t"), BinOp("^", Name("u"), Num(2))))) == "[t ^ u ^ 2]"
    assert guard_terminal(Guard(BinOp("-", Name("a"), BinOp("-", Name("b"), Name("c"))))) == "[a - (b - c)]"
    assert guard_terminal(Guard(UnOp("not", BinOp("and", Name("p"), Name("q"))))) == "[not (p and q)]"


def test_terminal_spelled_like_a_nonterminal_is_kept_apart():
    g = GrammarDecl("g", (Production("step", (), (Terminal("step"), NonterminalRef("step"))),
                          Production("step", (), (Terminal("done"),))))
    cfg = cfg_from_grammar(g)
    assert cfg.productions[0].rhs == ('"step"', "step")
    assert left_recursion(cfg) == ()


def test_empty_grammar_is_an_error():
    with pytest.raises(MgError):
        cfg_from_grammar(GrammarDecl("g", ()))


# ----------------------------------------------------------------------------------------------- laws

_SYMS = ["S", "A", "B", "a", "b"]


@st.composite
def grammars(draw) -> Cfg:
    prods = draw(st.lists(st.tuples(st.sampled_from(["S", "A", "B"]),
                                    st.lists(st.sampled_from(_SYMS), max_size=3).map(tuple)),
                          min_size=1, max_size=7))
    return Cfg.build("S", prods)


def _words(cfg: Cfg, max_len: int) -> set[tuple[str, ...]]:
    """Brute force: every sentence of length ≤ max_len, by leftmost expansion of sentential forms."""
    out: set[tuple[str, ...]] = set()
    seen: set[tuple[str, ...]] = set()
    stack = [(cfg.start,)]
    steps = 0
    while stack and steps < 20000:
        steps += 1
        form = stack.pop()
        if form in seen:
            continue
        seen.add(form)
        i = next((k for k, s in enumerate(form) if cfg.is_nonterminal(s)), None)
        if i is None:
            out.add(form)
            continue
        if sum(1 for s in form if not cfg.is_nonterminal(s)) > max_len or len(form) > max_len + 4:
            continue
        for p in cfg.productions_of(form[i]):
            stack.append(form[:i] + p.rhs + form[i + 1:])
    return {w for w in out if len(w) <= max_len}


@settings(max_examples=60, deadline=None)
@given(grammars())
def test_first_sets_contain_the_first_symbol_of_every_short_sentence(cfg):
    first = first_sets(cfg)
    for w in _words(cfg, 3):
        assert (w[0] if w else EPSILON) in first[cfg.start]
    assert (cfg.start in nullable(cfg)) == (EPSILON in first[cfg.start])


@settings(max_examples=60, deadline=None)
@given(grammars())
def test_shortest_words_are_sentences_and_exist_iff_productive(cfg):
    words = shortest_words(cfg)
    assert set(words) == set(productive(cfg))
    if cfg.start in words:
        short = _words(cfg, len(words[cfg.start]))
        assert words[cfg.start] in short
        assert min(len(w) for w in short) == len(words[cfg.start])


def test_cfg_from_grammar_rejects_empty_and_reserved_with_their_own_codes():
    """E523/E524 belong to the grammar algorithms (E501/E502 are the regular-expression reader's)."""
    import pytest

    from dsl.cfg.grammar import END, cfg_from_grammar
    from dsl.core.diagnostics import MgError, Span
    from dsl.core.ir import GrammarDecl, Production, Terminal

    span = Span("g.mg", 4, 1, 4, 8)
    with pytest.raises(MgError) as empty:
        cfg_from_grammar(GrammarDecl("g", (), span))
    assert [(d.code, d.span.line) for d in empty.value.diagnostics] == [("E523", 4)]
    with pytest.raises(MgError) as reserved:
        cfg_from_grammar(GrammarDecl("g", (Production("S", (), (Terminal(END),)),), span))
    assert [d.code for d in reserved.value.diagnostics] == ["E524"]
