"""Laws of the automata algorithms, checked against Python's `re` and brute-force enumeration."""
from __future__ import annotations

import itertools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.automata import (Concat, Empty, Eps, Optional, Plus, Star, Sym, Union, accepts, brzozowski, complement,
                          determinize, difference, equivalent, format_regex, from_strings, included,
                          intersection, minimize, parse_regex, reversal, thompson, to_regex, words)
from dsl.automata import concatenate, star, union
from dsl.automata.regex import concat as rconcat, union as runion

ALPHABET = ("a", "b")
MAX_LEN = 8
ALL_WORDS = [w for n in range(MAX_LEN + 1) for w in itertools.product(ALPHABET, repeat=n)]
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _bounded(r) -> frozenset[tuple[str, ...]]:
    """An independent oracle: the words of L(r) up to MAX_LEN, by the set semantics of each operator."""
    def cat(xs, ys):
        return frozenset(x + y for x in xs for y in ys if len(x) + len(y) <= MAX_LEN)

    def closure(xs):
        out = frozenset({()})
        while True:
            grown = out | cat(out, xs)
            if grown == out:
                return out
            out = grown

    if isinstance(r, Sym):
        return frozenset({(r.name,)})
    if isinstance(r, Eps):
        return frozenset({()})
    if isinstance(r, Empty):
        return frozenset()
    if isinstance(r, Concat):
        out = frozenset({()})
        for x in r.items:
            out = cat(out, _bounded(x))
        return out
    if isinstance(r, Union):
        return frozenset().union(*(_bounded(x) for x in r.items))
    inner = _bounded(r.item)
    if isinstance(r, Star):
        return closure(inner)
    if isinstance(r, Plus):
        return cat(inner, closure(inner))
    return inner | {()}


def _language(r) -> set[tuple[str, ...]]:
    return set(_bounded(r))


def regexes(symbols=st.sampled_from(ALPHABET)):
    leaves = st.one_of(symbols.map(Sym), st.just(Eps()))
    return st.recursive(leaves, lambda inner: st.one_of(
        st.lists(inner, min_size=2, max_size=3).map(lambda xs: rconcat(*xs)),
        st.lists(inner, min_size=2, max_size=3).map(lambda xs: runion(*xs)),
        inner.map(Star), inner.map(Plus), inner.map(Optional)), max_leaves=7)


@SETTINGS
@given(regexes())
def test_three_minimizations_agree_and_match_the_language(r):
    nfa = thompson(r, ALPHABET)
    hop = minimize(determinize(nfa))
    brz = brzozowski(nfa)
    assert hop == brz
    from dsl.automata import is_finite
    if is_finite(hop):  # the third construction, for finite languages: minimal acyclic DFA of its words
        assert from_strings(list(words(hop, hop.n_states)), alphabet=ALPHABET) == hop
    lang = _language(r)
    assert {w for w in ALL_WORDS if accepts(hop, w)} == lang
    assert {w for w in ALL_WORDS if accepts(nfa, w)} == lang


@SETTINGS
@given(st.lists(st.lists(st.sampled_from("abc"), max_size=6).map(tuple), max_size=12))
def test_acyclic_constructions_agree_with_minimization(strings):
    levels = from_strings(strings, alphabet="abc")
    incremental = from_strings(strings, alphabet="abc", method="incremental")
    via_regex = minimize(thompson(runion(*(rconcat(*map(Sym, w)) for w in strings)), "abc"))
    assert levels == incremental == via_regex
    assert set(words(levels, 6)) == set(strings)


@SETTINGS
@given(regexes(), regexes())
def test_inclusion_and_equivalence_agree_with_enumeration(r1, r2):
    l1, l2 = _language(r1), _language(r2)
    ok, witness = included(r1, r2)
    bad = sorted(l1 - l2, key=lambda w: (len(w), w))
    if ok:
        assert not bad
    else:
        assert witness in _language(r1) or len(witness) > MAX_LEN
        assert not accepts(minimize(thompson(r2)), witness)
        if bad:
            assert witness == bad[0]
    eq, witness = equivalent(r1, r2)
    diff = sorted(l1 ^ l2, key=lambda w: (len(w), w))
    if eq:
        assert not diff
    elif diff:
        assert witness == diff[0]


@SETTINGS
@given(regexes(), regexes())
def test_boolean_and_rational_operations(r1, r2):
    l1, l2 = _language(r1), _language(r2)
    within = lambda dfa: {w for w in ALL_WORDS if accepts(dfa, w)}
    assert within(intersection(r1, r2)) == l1 & l2
    assert within(union(r1, r2)) == l1 | l2
    assert within(difference(r1, r2)) == l1 - l2
    assert within(complement(r1, ALPHABET)) == set(ALL_WORDS) - l1
    assert within(reversal(r1)) == {w[::-1] for w in l1}
    assert within(concatenate(r1, r2)) == _language(rconcat(r1, r2))
    assert within(star(r1)) == _language(Star(r1))


@SETTINGS
@given(regexes())
def test_state_elimination_gives_an_equivalent_regex(r):
    dfa = minimize(thompson(r))
    back = to_regex(dfa)
    assert minimize(thompson(back)) == minimize(thompson(r), method="brzozowski")
    assert equivalent(parse_regex(format_regex(back)), dfa) == (True, None)


SYMBOLS = st.one_of(st.sampled_from(["a", "b_1", "eps_x", "1.0-0→0.0-0", "with space", 'q"uote', "back\\slash",
                                     "eps"]),
                    st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\n\r"),
                            min_size=1, max_size=4))


@settings(max_examples=150, deadline=None)
@given(regexes(SYMBOLS))
def test_regex_print_parse_round_trip(r):
    text = format_regex(r)
    assert parse_regex(text) == r
    assert parse_regex(format_regex(r, quote_all=True)) == r


@SETTINGS
@given(regexes())
def test_finiteness_agrees_with_pumping_bound(r):
    from dsl.automata import is_finite
    dfa = minimize(thompson(r))
    n = dfa.n_states
    if 2 * n <= MAX_LEN + 1:  # L is infinite iff it has a word of length in [n, 2n)
        assert is_finite(dfa) == (not any(n <= len(w) < 2 * n for w in _language(r)))
