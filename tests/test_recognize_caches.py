"""What a `Recognizer` remembers from one observation to the next (docs/benchmarks.md, "Ninth pass"): the texts it
read, the checks it passed, the bindings of an action's entries, how groups change (`explain.Recipes`), what an
explanation's groups say, the last report's values and, with sentences, each component's descriptions and each
text's phrase. A recognizer that has remembered all that reports exactly what a fresh one reports on the same
observations — through the public API, sentences included."""
from __future__ import annotations

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.core import MgError
from dsl.recognize import Recognizer
from dsl.recognize.explain import Recipes
from recognize_strategies import draw_case
from recognize_support import interleaved, LEXICONS


class _Forgetful(Recognizer):
    """A recognizer that forgets, before every call, everything this pass taught it to remember (the group
    keys' numbers and analyses stay: its states name groups by them)."""

    def _forget(self) -> None:
        self._read, self._checked, self._bound = {}, set(), {}
        self._recipes = Recipes()
        self._kinds_facts, self._said, self._summaries, self._shown_done = {}, ({}, {}), {}, {}
        self._renderer = self._told = None

    def parse(self, *args, **kwargs):
        self._forget()
        return super().parse(*args, **kwargs)

    def observe(self, state, obs):
        self._forget()
        return super().observe(state, obs)

    def report(self, state, render: bool = False):
        self._forget()
        return super().report(state, render)


def fresh_reports(domain, recognition, actions, render: bool, beam: int) -> list[dict]:
    """Each report by a recognizer that remembers nothing from one call to the next."""
    rec = _Forgetful(domain, recognition, beam=beam)
    state, out = rec.initial(), []
    for i, text in enumerate(actions):
        state = rec.observe(state, rec.parse(text, i))
        out.append(rec.report(state, render=render).to_json())
    return out


def kept_reports(domain, recognition, actions, render: bool, beam: int, rounds: int = 2) -> list[list[dict]]:
    """The reports of one recognizer over the stream, `rounds` times (the later rounds with everything
    remembered from the earlier ones)."""
    rec = Recognizer(domain, recognition, beam=beam)
    out = []
    for _ in range(rounds):
        state, reports = rec.initial(), []
        for i, text in enumerate(actions):
            state = rec.observe(state, rec.parse(text, i))
            reports.append(rec.report(state, render=render).to_json())
        out.append(reports)
    return out


def same_remembered(domain, recognition, actions, render: bool = True, beam: int = 1_000_000) -> None:
    fresh = fresh_reports(domain, recognition, actions, render, beam)
    for kept in kept_reports(domain, recognition, actions, render, beam):
        assert kept == fresh, actions


@pytest.mark.parametrize("name", sorted(LEXICONS))
def test_the_seed_streams_are_reported_alike_with_and_without_memory(name):
    """The seed's domain, its three lexicons, two blocks interleaved over two rounds; sentences included, and
    with a beam that cuts."""
    domain, lexicon = LEXICONS[name]
    actions = interleaved(random.Random(3), ("block1", "block2"), 2)
    same_remembered(domain, lexicon, actions)
    same_remembered(domain, lexicon, actions[:12], beam=3)


def test_recipes_past_their_bound_are_forgotten_and_the_reports_stay(monkeypatch):
    """`MAX_RECIPES` bounds the group changes kept between observations and the reports' summaries of group
    keys; past it they are found again."""
    import dsl.recognize.recognizer as recognizer_module

    domain, lexicon = LEXICONS["derived, seed methods"]
    actions = interleaved(random.Random(5), ("block1", "block2"), 2)
    fresh = fresh_reports(domain, lexicon, actions, False, 1_000_000)
    monkeypatch.setattr(recognizer_module, "MAX_RECIPES", 0)
    rec = Recognizer(domain, lexicon, beam=1_000_000)
    state, reports, sizes = rec.initial(), [], []
    for i, text in enumerate(actions):
        state = rec.observe(state, rec.parse(text, i))
        reports.append(rec.report(state).to_json())
        sizes.append(len(rec._recipes.recipes) + len(rec._recipes.dead))
    assert reports == fresh
    assert max(sizes) > 0 and any(b < a for a, b in zip(sizes, sizes[1:]))   # filled, then emptied
    assert len(rec._kinds_facts) <= 1 and len(rec._shown_done) <= 1   # the reports' summaries are bounded alike


def test_bare_and_rejected_observations_are_reported_alike_with_and_without_memory():
    """A bare action name (several readings) and an observation no explanation absorbs, remembered alike."""
    domain, lexicon = LEXICONS["hand-written"]
    same_remembered(domain, lexicon, ["GO_TO", "MOVE_HAND_UP(block1)", "SEARCH(block1)", "GO_TO", "MOVE_HAND_TO(block2)"])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_random_lexicons_are_reported_alike_with_and_without_memory(data):
    domain, recognition, actions = draw_case(data)
    same_remembered(domain, recognition, actions, render=False,
                    beam=data.draw(st.sampled_from((3, 1_000_000))))


def test_a_remembered_text_is_read_again_as_new():
    """The same text read twice: equal observations but for the index and place given; a text that failed
    fails again, with its own place."""
    domain, lexicon = LEXICONS["hand-written"]
    rec = Recognizer(domain, lexicon)
    first, again = rec.parse("GO_TO(block1)", 0), rec.parse("GO_TO(block1)", 7)
    assert (again.action, again.args, again.alternatives, again.index) == (first.action, first.args, (), 7)
    assert again == Recognizer(domain, lexicon).parse("GO_TO(block1)", 7)
    for _ in range(2):
        with pytest.raises(MgError, match="unknown object"):
            rec.parse("GO_TO(block9)", 1)
