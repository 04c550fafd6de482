"""The minimal acyclic DFA of a set of strings on samples of every shape: one long word, long shared prefixes
and suffixes, words that are prefixes of each other, duplicates, the empty word, mixed lengths.

``"levels"`` (numpy: sorted prefix tree, chains of unary nodes numbered by the prefix tree of their reversed
strings, the rest merged level by level) against ``"incremental"`` (Daciuk et al.) and, for small samples,
against Hopcroft on the prefix tree and on Thompson's NFA of the union.
"""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.automata import (Dfa, accepts, determinize, from_strings, hopcroft, minimize, regex_concat, regex_union,
                          Sym, thompson, words)


def prefix_tree_dfa(strings, alphabet) -> Dfa:
    """The prefix tree of `strings` as a DFA (the exhaustive reference: Hopcroft minimizes it)."""
    ids = {(): 0}
    edges = []
    for w in strings:
        for d in range(1, len(w) + 1):
            if w[:d] not in ids:
                ids[w[:d]] = len(ids)
                edges.append((ids[w[:d - 1]], w[d - 1], ids[w[:d]]))
    return Dfa.from_edges(alphabet, len(ids), 0, [ids[tuple(w)] for w in strings], edges)


@st.composite
def shaped_samples(draw, symbols: str = "abc"):
    """Words built from a few long pieces, so that prefixes, suffixes and whole chains repeat."""
    pieces = draw(st.lists(st.text(symbols, min_size=0, max_size=30), min_size=1, max_size=4))
    count = draw(st.integers(0, 12))
    out = []
    for _ in range(count):
        parts = draw(st.lists(st.sampled_from(pieces), min_size=0, max_size=3))
        word = "".join(parts)
        cut = draw(st.integers(0, len(word)))
        out.append(tuple(word[:cut] if draw(st.booleans()) else word))
    return out


SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))


@SETTINGS
@given(shaped_samples())
def test_levels_incremental_and_hopcroft_agree_on_shaped_samples(strings):
    levels = from_strings(strings, alphabet="abc")
    assert levels == from_strings(strings, alphabet="abc", method="incremental")
    assert levels == hopcroft(prefix_tree_dfa(strings, "abc"))
    assert set(words(levels, max((len(w) for w in strings), default=0))) == set(strings)


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(shaped_samples("ab"))
def test_levels_agree_with_the_seed_pipeline(strings):
    regex = regex_union(*(regex_concat(*map(Sym, w)) for w in strings))
    assert from_strings(strings, alphabet="ab") == minimize(determinize(thompson(regex, "ab")))


def test_one_long_demonstration_and_short_ones_beside_it():
    long = tuple("ab"[(i * i) % 3 == 0] for i in range(20_000))
    short = [long[:5], long[:5] + ("b",), ("b",) * 3, long[-7:], ()]
    dfa = from_strings([long] + short)
    assert dfa == from_strings([long] + short, method="incremental")
    assert all(accepts(dfa, w) for w in [long] + short)
    assert not accepts(dfa, long[:-1]) and not accepts(dfa, long + ("a",))


def test_suffix_chains_merge_only_when_their_ends_agree():
    # the same 40-symbol tail after two different heads: one chain of states; a different final
    # state at the end of one of them keeps them apart
    tail = tuple("ab" * 20)
    same = from_strings([("a",) + tail, ("b", "b") + tail])
    assert same.n_states == len(tail) + 3
    apart = from_strings([("a",) + tail, ("b", "b") + tail, ("b", "b") + tail[:-1]])
    assert apart == from_strings([("a",) + tail, ("b", "b") + tail, ("b", "b") + tail[:-1]], method="incremental")
    assert apart.n_states > same.n_states
