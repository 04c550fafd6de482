"""The chart's hash-consed logical forms (`dsl.ccg.lf.TermStore`) against `dsl.core.normalize_lf` on whole terms.

The store builds terms already normal (hereditary substitution with de Bruijn indices, associative connectives
spliced as they are applied); `rules.NamedSemantics` is the definition — each combination's whole λ-term
normalized by `normalize_lf` (normal-order β, flattening, canonical binder names), as the chart did before.
Both must give ``==`` terms, the same sizes, the same packing (equal handles exactly for equal normal forms)
and, built into charts, the same entries in the same order with the same backpointers and errors.
"""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import dsl
import grammars
from dsl.ccg.chart import build_chart
from dsl.ccg.command import lexical_signs
from dsl.ccg.lf import TermStore
from dsl.ccg.rules import NamedSemantics, Outcome, RaiseTargets, Sign, raise_targets
from dsl.core import App, Const, Lam, LimitExceeded, Var, format_term, normalize_lf, size_exceeds
from dsl.frontend.parser import parse_category, parse_term

CONSTANTS = ("a", "b", "seq", "and", "f", "g", "x", "y1", "u")
"""Constants of the random terms: the associative connectives, and names canonical binder naming must skip."""
BINDERS = ("x", "y", "z", "p", "q", "x1")
FREE = ("r", "w")


def terms(depth: int = 4):
    """Random λ-terms, most applications headed by an associative connective, binders shadowing each
    other and named like constants, free variables."""
    def build(bound: tuple[str, ...], depth: int):
        leaves = [st.sampled_from(CONSTANTS).map(Const), st.sampled_from(FREE).map(Var)]
        if bound:
            leaves += [st.sampled_from(bound).map(Var)] * 2
        leaf = st.one_of(*leaves)
        if depth <= 0:
            return leaf
        lam = st.sampled_from(BINDERS).flatmap(
            lambda v: build(bound + (v,), depth - 1).map(lambda body: Lam(v, body)))
        head = st.one_of(st.sampled_from(("seq", "and")).map(Const), build(bound, depth - 1))
        app = st.tuples(head, st.lists(build(bound, depth - 1), min_size=1, max_size=3)).map(
            lambda fa: App(fa[0], tuple(fa[1])))
        return st.one_of(leaf, lam, app, app)

    return build((), depth)


def normal_or_error(thunk):
    try:
        return thunk(), None
    except (LimitExceeded, RecursionError) as exc:
        return None, type(exc)


def size_of(t) -> int:
    n = 1
    while size_exceeds(t, n):
        n *= 2
    lo, hi = n // 2, n
    while lo < hi:  # least n with not size_exceeds(t, n)
        mid = (lo + hi) // 2
        if size_exceeds(t, mid):
            lo = mid + 1
        else:
            hi = mid
    return lo


def agree(expected, error, got, got_error) -> None:
    """The same normal form, or the same error — except that sharing may find, within the step limit, a
    normal form that normal order (which copies unevaluated arguments) reaches only past it."""
    if error is None:
        assert got_error is None and got == expected
    else:
        assert got_error == error or (got is not None and normalize_lf(got) == got)


SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=list(HealthCheck))


@SETTINGS
@given(terms())
def test_lexical_terms_normalize_as_normalize_lf(t):
    expected, error = normal_or_error(lambda: normalize_lf(t))
    store = TermStore()
    got, got_error = normal_or_error(lambda: store.term(store.lexical(t)))
    agree(expected, error, got, got_error)
    if expected is not None:
        assert store.size(store.lexical(t)) == size_of(expected)
        assert store.lexical(expected) == store.lexical(t)  # idempotent: the normal form is the same node


@SETTINGS
@given(terms(), terms(), st.integers(0, 1), st.booleans(), st.integers(1, 3), st.data())
def test_combinations_agree_with_normalize_lf_on_whole_terms(f, a, functor, composition, count, data):
    named = NamedSemantics()
    f, a = normal_or_error(lambda: normalize_lf(f))[0], normal_or_error(lambda: normalize_lf(a))[0]
    assume(f is not None and a is not None)
    count = 1 if composition else count
    outcome = Outcome(parse_category("S"), functor, composition, data.draw(st.integers(0, count - 1)), count)
    left, right = (f, a) if functor == 0 else (a, f)
    expected, error = normal_or_error(lambda: named.combine(outcome, left, right))
    store = TermStore()
    handles = store.lexical(left), store.lexical(right)
    got, got_error = normal_or_error(lambda: store.term(store.combine(outcome, *handles)))
    agree(expected, error, got, got_error)
    if expected is not None:
        assert store.size(store.combine(outcome, *handles)) == size_of(expected)
        raised, raised_error = normal_or_error(lambda: named.type_raise(expected))
        assert normal_or_error(lambda: store.term(store.type_raise(store.lexical(expected)))) == (raised, raised_error)


@SETTINGS
@given(terms(), terms())
def test_equal_handles_exactly_for_equal_normal_forms(s, t):
    store = TermStore()
    ns, nt = normal_or_error(lambda: normalize_lf(s))[0], normal_or_error(lambda: normalize_lf(t))[0]
    assume(ns is not None and nt is not None)
    assert (store.lexical(s) == store.lexical(t)) == (ns == nt)


@pytest.mark.parametrize("f, a", [
    (r"\a. seq(a, b)", "seq(f, g)"),                      # one argument holds the variable: spliced
    (r"\s. seq(s, s)", "seq(a, b)"),                      # several arguments hold it
    (r"\s. and(f(s), s, seq(s, a))", "and(a, seq(b))"),
    (r"\h. h(a, seq(b, u))", "seq"),                      # the head becomes a connective: every argument splices
    (r"\h. h(seq(b, u))", "seq(a)"),                      # … or a partial application of one
    (r"\h. h(seq(b, u), a)", r"\x. \y. seq(y, x)"),       # … or a λ: substituted in turn
    (r"\p. \q. p(q, \x. x(p))", r"\x. \y. seq(x, y, x)"),  # under binders, with shifts
    (r"\x. \y. f(x, y)", "y"),                            # a constant named like a canonical binder
    (r"\v. \x. and(will(x), v(x))", r"\y. \x. cook(x, y)"),
])
@pytest.mark.parametrize("composition", [False, True])
def test_combination_shapes(f, a, composition):
    store, named = TermStore(), NamedSemantics()
    f, a = normalize_lf(parse_term(f)), normalize_lf(parse_term(a))
    s = parse_category("S")
    outcomes = [Outcome(s, 0, True)] if composition else [Outcome(s, 0)] + [Outcome(s, 0, False, i, 3) for i in range(3)]
    for outcome in outcomes:
        got = store.term(store.combine(outcome, store.lexical(f), store.lexical(a)))
        assert got == named.combine(outcome, f, a)


def test_alpha_variants_and_reassociation_are_one_node():
    store = TermStore()
    assert store.lexical(parse_term(r"\p. \q. f(p, q)")) == store.lexical(parse_term(r"\x. \y. f(x, y)"))
    nested = store.lexical(parse_term("seq(seq(a, b), seq(b, seq(a, a)))"))
    assert nested == store.lexical(parse_term("seq(a, b, b, a, a)"))
    assert format_term(store.term(nested)) == "seq(a, b, b, a, a)"
    # binders skip the names of constants (and free variables) called like canonical binders
    t = parse_term(r"\p. f(p, x, y1)")
    assert store.term(store.lexical(t)) == normalize_lf(t)
    assert format_term(store.term(store.lexical(t))) == r"\y. f(y, x, y1)"


def test_runaway_combination_is_redone_in_normal_order():
    store, named = TermStore(), NamedSemantics()
    omega_half = parse_term(r"\x. x @ x")
    apply = Outcome(parse_category("S"), 0)
    with pytest.raises(LimitExceeded) as expected:
        named.combine(apply, omega_half, omega_half)
    with pytest.raises(LimitExceeded) as got:
        store.combine(apply, store.lexical(omega_half), store.lexical(omega_half))
    assert str(got.value) == str(expected.value)
    # the argument diverges, but normal order drops it: K a Ω = a
    k = parse_term(r"\y. \w. y")
    diverging = App(omega_half, (omega_half,))
    f = store.lexical(App(k, (Const("a"),)))
    assert store.term(store.lexical(App(App(k, (Const("a"),)), (diverging,)))) == Const("a")
    assert store.term(f) == normalize_lf(Lam("w", Const("a")))


# ----------------------------------------------------------------------------------------------- whole charts


def forest_shape(forest):
    """Every cell's entries in order with their categories, logical forms and backpointers (children named by
    span and position), so two forests compare equal exactly when they were built the same way."""
    position = {}
    for (i, j), cell in forest.cells.items():
        for p, entry in enumerate(cell.values()):
            position[id(entry)] = (i, j, p)
    return {span: [(str(e.category), e.logical_form,
                    [(b.rule, b.kind, tuple(position[id(c)] for c in b.children), b.forbids) for b in e.backs])
                   for e in cell.values()]
            for span, cell in forest.cells.items()}


def both(lexical, targets, **options):
    out = []
    for semantics in (NamedSemantics(), TermStore()):
        try:
            out.append(forest_shape(build_chart(lexical, targets, semantics=semantics, **options)))
        except LimitExceeded as exc:
            out.append((exc.diagnostics[0].code, exc.diagnostics[0].message))
    return out


def domains():
    from test_ccg import NLTK_STYLE, SETS
    return {"kitchen": dsl.loads(NLTK_STYLE), "sets": dsl.loads(SETS),
            "tabletop": dsl.load(grammars.path("tabletop.mg")), "pick_up": dsl.load(grammars.path("pick_up.mg"))}


@pytest.fixture(scope="module")
def lexicons():
    out = {}
    for name, domain in domains().items():
        out[name] = (lexical_signs(domain), raise_targets([e.category for e in domain.lexicon], domain.raisable))
    return out


@pytest.mark.parametrize("name", ["kitchen", "sets", "tabletop", "pick_up"])
def test_charts_are_built_alike_on_random_word_sequences(lexicons, name):
    signs, targets = lexicons[name]
    phrases = sorted(signs)

    @settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
    @given(st.lists(st.sampled_from(phrases), min_size=1, max_size=9), st.booleans(), st.sampled_from([12, 10**6]))
    def check(words, prune, max_items):
        lexical = [signs[w] for w in words]
        named, stored = both(lexical, targets, prune=prune, max_items=max_items)
        assert named == stored

    check()


CATEGORIES = ["S", "NP", "N", "PP", "S/NP", r"S\NP", r"(S\NP)/NP", r"S\S", r"(S\S)/S", "S/S", r"NP\NP",
              r"(NP\NP)/NP", "N/N", "NP/N", r"S\{NP, PP}", r"S/{NP, PP}", r"(S\NP)\(S\NP)", r"S/(S\NP)",
              r"(N\N)/(S/NP)", "VP/NP", r"(S\NP)/VP"]


@settings(max_examples=80, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.lists(st.lists(st.tuples(st.sampled_from(CATEGORIES), terms(3)), min_size=1, max_size=3), min_size=1,
                max_size=6), st.booleans())
def test_charts_are_built_alike_on_random_lexicons(words, prune):
    """Random categories (with set arguments, functor arguments, raising) and random λ-terms: the same forest
    (or the same limit error) whether logical forms are stored or normalized whole."""
    lexical = []
    for signs in words:
        row = []
        for category, term in signs:
            lf = normal_or_error(lambda: normalize_lf(term))[0]
            assume(lf is not None)
            sign = Sign(parse_category(category), lf)
            if sign not in row:
                row.append(sign)
        lexical.append(row)
    targets = raise_targets([s.category for row in lexical for s in row], ["NP", "S"])
    named, stored = both(lexical, targets, prune=prune, max_items=400, max_lf_size=200)
    assert named == stored
