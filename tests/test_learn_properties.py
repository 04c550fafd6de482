"""Laws of the generalizations on random samples: consistency (RPNI, EDSM), monotonicity (k-tails)."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.automata import accepts, included
from dsl.learn import Sample, edsm, k_tails, learn, rpni

WORDS = st.lists(st.sampled_from("ab"), max_size=5).map(tuple)
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(st.lists(WORDS, min_size=1, max_size=8), st.lists(WORDS, max_size=8))
def test_rpni_and_edsm_are_consistent_with_the_sample(positive, negative):
    negative = [w for w in negative if w not in positive]
    for algorithm in (rpni, edsm):
        dfa = algorithm(positive, negative, "ab")
        assert all(accepts(dfa, w) for w in positive)
        assert not any(accepts(dfa, w) for w in negative)


@SETTINGS
@given(st.lists(WORDS, min_size=1, max_size=8), st.integers(0, 4))
def test_k_tails_is_monotone_in_k_and_covers_the_sample(positive, k):
    loose, tight = k_tails(positive, k, "ab"), k_tails(positive, k + 1, "ab")
    assert included(tight, loose) == (True, None)
    assert all(accepts(tight, w) for w in positive)


@SETTINGS
@given(st.lists(WORDS, min_size=1, max_size=8))
def test_generalization_report_lists_only_new_accepted_strings(positive):
    result = learn(Sample(tuple(positive)), "ktails", k=1, report_length=6, report_limit=1000)
    gen = result.generalization
    assert gen.complete and gen.count == len(gen.admitted)
    assert all(accepts(result.dfa, w) and w not in positive and len(w) <= 6 for w in gen.admitted)
