"""Core automata: seed 001 Section V pipeline on Fig. 8 and the textbook cases (MGK-style)."""
from __future__ import annotations

import pytest

from dsl.automata import (accepts, brzozowski, complement, determinize, equivalent, from_strings, included,
                          intersection, is_empty, minimize, parse_regex, shortest_word, thompson, word_regex,
                          words)
from dsl.automata.regex import union as regex_union
from dsl.core.diagnostics import LimitExceeded

FIG8 = [
    ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-1", "1.2-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1"],
    ["1.0-0→0.0-0", "1.1-0→0.0-1", "1.2-0→0.1-0", "1.0-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1"],
    ["1.0-0→0.0-0", "1.1-0→0.0-1", "1.0-0→0.1-0", "1.1-0→0.2-0", "1.2-0→0.1-1", "1.2-0→0.2-1"],
]


def _fig8_stages():
    regex = regex_union(*(word_regex(w) for w in FIG8))
    nfa = thompson(regex)
    subset = determinize(nfa)
    return {
        "hopcroft(subset)": minimize(subset),
        "brzozowski(nfa)": brzozowski(nfa),
        "brzozowski(subset)": minimize(subset, method="brzozowski"),
        "acyclic levels": from_strings(FIG8),
        "acyclic incremental": from_strings(FIG8, method="incremental"),
    }, nfa, subset


def test_section_V_fig8_minimum_dfa_every_stage():
    stages, nfa, subset = _fig8_stages()
    for w in FIG8:
        assert accepts(nfa, w) and accepts(subset, w)
    reference = stages["hopcroft(subset)"]
    for name, dfa in stages.items():
        assert (dfa.n_states, dfa.n_transitions) == (11, 12), name
        assert dfa == reference, name
        assert sorted(words(dfa, 10)) == sorted(tuple(w) for w in FIG8), name
    assert not accepts(reference, FIG8[0][:-1])


@pytest.mark.parametrize("text, states", [("(a | b)* a b b", 4), ('"0"* "1" "0"*', 2)])
def test_textbook_minimal_dfas(text, states):
    regex = parse_regex(text)
    assert minimize(thompson(regex)).n_states == states
    assert minimize(thompson(regex), method="brzozowski") == minimize(thompson(regex))


def test_inclusion_counterexample_is_shortest():
    assert included(parse_regex("a b"), parse_regex("a b*")) == (True, None)
    assert included(parse_regex("a b*"), parse_regex("a b")) == (False, ("a",))
    ok, witness = equivalent(parse_regex("(a | b)* a b b"), parse_regex("(a | b)* b b"))
    assert not ok and witness == ("b", "b")


def test_complement_and_intersection():
    a_star = parse_regex("a*")
    co = complement(a_star, ["b"])
    assert accepts(co, ["a", "b"]) and not accepts(co, ["a", "a"])
    assert is_empty(intersection(co, a_star))
    assert shortest_word(co) == ("b",)


def test_brzozowski_worst_case_hits_limit_hopcroft_does_not():
    n = 10
    regex = parse_regex(" ".join(["(a | b)"] * n) + " a (a | b)*")
    assert minimize(thompson(regex)).n_states == n + 2
    with pytest.raises(LimitExceeded) as info:
        minimize(thompson(regex), method="brzozowski", max_states=500)
    assert "max_states" in str(info.value)


def test_subset_construction_limit_names_its_option():
    n = 8  # the reversal of (a|b)^n a (a|b)* needs 2^(n+1)-ish subsets
    from dsl.automata import reverse
    regex = parse_regex(" ".join(["(a | b)"] * n) + " a (a | b)*")
    with pytest.raises(LimitExceeded) as info:
        determinize(reverse(thompson(regex)), max_states=100)
    assert "max_states" in str(info.value) and info.value.diagnostics[0].code == "E510"


def test_equal_languages_print_identically():
    from dsl.automata import to_dot
    a = minimize(thompson(parse_regex("(a | b)*")))
    b = minimize(thompson(parse_regex("(a* b*)*")), method="brzozowski")
    assert a == b and a.to_json() == b.to_json() and to_dot(a) == to_dot(b)
    assert hash(a) == hash(b)


def test_empty_language_is_one_non_accepting_state():
    empty = intersection(parse_regex("a"), parse_regex("b"))
    assert (empty.n_states, empty.n_transitions, len(empty.accepting)) == (1, 0, 0)
    assert is_empty(empty) and shortest_word(empty) is None
    from dsl.automata import format_regex, to_regex
    assert format_regex(to_regex(empty)) == "∅"


def test_dot_output_draws_states_start_and_labels():
    from dsl.automata import to_dot
    text = to_dot(from_strings(FIG8[:1]), "fig8")
    assert text.startswith('digraph "fig8" {') and text.count("doublecircle") == 1
    assert 'label="1.0-0→0.0-0"' in text and "start0 -> 0;" in text
    nfa_text = to_dot(thompson(parse_regex("a?")))
    assert 'label="ε"' in nfa_text


def test_regex_errors_are_located():
    from dsl.core.diagnostics import MgError
    with pytest.raises(MgError) as info:
        parse_regex('a (b | "c', "f.mg", 3, 20)
    d = info.value.diagnostics[0]
    assert (d.span.file, d.span.line, d.span.column, d.code) == ("f.mg", 3, 27, "E501")
    with pytest.raises(MgError) as info:
        parse_regex("a (b | )", "f.mg", 1, 1)
    assert (info.value.diagnostics[0].span.column, info.value.diagnostics[0].code) == (8, "E502")


def test_state_elimination_limit_names_its_option():
    from dsl.automata import to_regex
    dense = minimize(thompson(parse_regex("((a | b) (a | b) (a | b))* a")))
    with pytest.raises(LimitExceeded) as info:
        to_regex(dense, max_size=5)
    assert "max_size" in str(info.value) and info.value.diagnostics[0].code == "E512"
    assert equivalent(to_regex(dense), dense) == (True, None)
