"""Learning whatever the shape of the sample: long demonstrations beside short ones, for every method.

The prefix tree of the state-merging methods is built by walking a trie (linear in the symbols); its
numbering must stay the definition — length-lexicographic order of the prefixes — which `reference_tree`
computes from all prefixes at once.
"""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.automata import accepts, from_strings
from dsl.learn import Sample, learn, prefix_tree, read_sample
from dsl.learn.merging import ACCEPT, REJECT, UNKNOWN


def reference_tree(positive, negative=()):
    words = set(positive) | set(negative)
    ordered = sorted({w[:i] for w in words for i in range(len(w) + 1)} | {()}, key=lambda w: (len(w), w))
    index = {w: i for i, w in enumerate(ordered)}
    trans = [{} for _ in ordered]
    for w, i in index.items():
        if w:
            trans[index[w[:-1]]][w[-1]] = i
    label = [UNKNOWN] * len(ordered)
    for w in negative:
        label[index[w]] = REJECT
    for w in positive:
        label[index[w]] = ACCEPT
    return [dict(sorted(t.items())) for t in trans], label


words = st.lists(st.lists(st.sampled_from("abc"), max_size=7).map(tuple), max_size=10)


@settings(max_examples=200, deadline=None, suppress_health_check=list(HealthCheck))
@given(words, words)
def test_prefix_tree_numbering_is_length_lexicographic(positive, negative):
    negative = [w for w in negative if w not in set(positive)]
    tree = prefix_tree(positive, negative)
    assert (tree.trans, tree.label) == reference_tree(positive, negative)


def test_one_long_demonstration_beside_short_ones_for_every_method(tmp_path):
    long = ["s%d" % ((i * 7) % 5) for i in range(3000)]
    lines = [" ".join(long), "s1 s2", "s1 s2 s1 s2", "s4"]
    path = tmp_path / "demos.txt"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    sample = read_sample(path)
    exact = learn(sample)
    assert exact.dfa == from_strings(sample.positive, method="incremental")
    for method in ("ktails", "repetition"):
        learned = learn(sample, method=method, report_length=8)
        assert all(accepts(learned.dfa, w) for w in sample.positive), method


def test_empty_and_duplicate_demonstrations():
    sample = Sample(((), ("a",), ("a",), ("a", "b") * 500))
    dfa = learn(sample).dfa
    assert accepts(dfa, ()) and accepts(dfa, ("a",)) and not accepts(dfa, ("a", "b"))
    assert dfa == from_strings(sample.positive, method="incremental")


@settings(max_examples=200, deadline=None, suppress_health_check=list(HealthCheck))
@given(words)
def test_longest_word_length_of_a_finite_language_is_its_longest_string(sample):
    from dsl.automata import longest_word_length
    dfa = from_strings(sample, method="incremental")
    assert longest_word_length(dfa) == (max(map(len, sample)) if sample else None)


def test_the_generalization_report_of_one_very_long_demonstration_is_not_quadratic():
    """One demonstration of 50,000 symbols with the default report length (the demonstration's own): the
    report used to keep one mask over every state per length, 50,000² booleans (2.5 GB)."""
    from dsl.automata import parse_regex, words as accepted
    assert list(accepted(parse_regex("a*"), 10**9, limit=3)) == [(), ("a",), ("a", "a")]
    sample = Sample((("a",) * 50_000,))
    for method in ("acyclic", "ktails", "rpni"):
        learned = learn(sample, method=method)
        assert accepts(learned.dfa, ("a",) * 50_000), method
