"""The bound on a goal instance's separate parts (`instances.MAX_INSTANCE_ROOTS`) drops only the extensions
past it: the others of the same explanation and observation are still found (docs/recognition.md, "Beam").

Found on an IPC domain (Hiking, total-order, problem 5): a right recursion leaves one waiting root per step
(`trip_to2 → trip_to2 trip_to2`, derived as `… : trip_to2 / trip_to2`), and at the step whose base case
closes the chain the first placing tried — the leaf as a root of its own, one part more — was past the bound:
its `LimitExceeded` ended the search, so the fill that closes the chain was never tried, the observation was
rejected though it was among `next`, and the report did not say it was approximate."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import dsl
from dsl.recognize import Recognizer, instances
from dsl.recognize.components import Component
from dsl.recognize.instances import MAX_INSTANCE_ROOTS
from dsl.recognize.recognizer import State
from recognize_strategies import draw_any_case
from test_recognize_packing import snapshot

CHAIN = """
domain chain
types object
objects b1: object
operator START(o: object)
operator STEP(o: object)
operator END(o: object)
recognize
  START(o) : G(o) / L(o)
  STEP(o)  : L(o) / L(o)
  END(o)   : L(o)
  goals G
"""


def _run(actions, **options):
    rec = Recognizer(dsl.loads(CHAIN), **options)
    state, reports = rec.initial(), []
    for a in actions:
        state = rec.observe(state, rec.parse(a))
        reports.append(rec.report(state))
    return rec, state, reports


def test_a_fill_is_found_when_joining_is_past_the_bound():
    # START and the STEPs wait in one instance (a STEP alone can be no G: its START would come later), as
    # many roots as the bound allows; END joining them as a root of its own would be one more, END filling
    # the last STEP closes the whole chain. Fails without the mend: END rejected, nothing approximate.
    stream = ["START(b1)"] + ["STEP(b1)"] * (MAX_INSTANCE_ROOTS - 1) + ["END(b1)"]
    for pack in (True, False):
        rec, state, reports = _run(stream, pack=pack)
        assert not any(r.rejected for r in reports)
        assert rec.complete_as(state) == {"G(b1)"}
        done = {c.task: c.probability for c in reports[-1].completed}
        assert done["G(b1)"] == 1.0
        assert not any(r.approximate for r in reports[:-1])
        assert reports[-1].approximate              # the join past the bound was dropped: said so


def test_below_the_bound_nothing_is_approximate():
    stream = ["START(b1)"] + ["STEP(b1)"] * (MAX_INSTANCE_ROOTS - 2) + ["END(b1)"]
    rec, state, reports = _run(stream)
    assert rec.complete_as(state) == {"G(b1)"} and not any(r.approximate or r.rejected for r in reports)


def test_a_rejection_by_the_bound_is_approximate():
    # one STEP more: the chain is past the bound, each later STEP's only extension too. The observation is
    # rejected, but only because of the bound: the report says approximate (it said nothing).
    stream = ["START(b1)"] + ["STEP(b1)"] * MAX_INSTANCE_ROOTS
    rec, state, reports = _run(stream)
    assert [r.rejected for r in reports] == [False] * MAX_INSTANCE_ROOTS + [True]
    assert reports[-1].approximate and not reports[-2].approximate


# ------------------------------------------------------------------- the bound against a reference

def _within(state, bound: int, before):
    """The reference of the bound: `state` (unpacked, no bound met) with every explanation that has a group
    of more than `bound` roots dropped; an observation left with no explanation is rejected (`before`
    kept). Also whether it dropped any."""
    components, dropped = [], False
    for c in state.components:
        kept = tuple(p for p in c.explanations if all(len(g.roots) <= bound for g in p[1].groups))
        if not kept:
            return State(before.components, state.history, state.size, before.rejected + (state.size - 1,)), True
        dropped |= len(kept) < len(c.explanations)
        components.append(Component(c.objects, kept, c.approximate))
    return State(tuple(components), state.history, state.size, state.rejected), dropped


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(st.data(), st.integers(1, 2))
@example(None, 2).via("the chain")
def test_the_bound_drops_exactly_the_explanations_past_it(data, bound):
    """With the bound lowered, the recognizer (packed and unpacked) reports what an unbounded one reports once
    every explanation with a group of more roots than the bound is dropped after each observation (and an
    observation left with none rejected): the bound drops those, and only those. On main the search of an
    explanation stopped at its first extension past the bound, dropping the ones after it too."""
    if data is None:
        domain, recognition = dsl.loads(CHAIN), None
        actions = ["START(b1)", "STEP(b1)", "END(b1)"]
    else:
        domain, recognition, actions = draw_any_case(data)
    beam = 2_000
    sides = {"packed": Recognizer(domain, recognition, beam=beam),
             "plain": Recognizer(domain, recognition, beam=beam, pack=False)}
    ref = Recognizer(domain, recognition, beam=beam, pack=False)
    states = {k: r.initial() for k, r in sides.items()}
    truth, dropped = ref.initial(), False
    saved = instances.MAX_INSTANCE_ROOTS
    try:
        for i, text in enumerate(actions):
            instances.MAX_INSTANCE_ROOTS = 64
            nxt = ref.observe(truth, ref.parse(text, i))
            if nxt.approximate:
                return                                      # the reference's beam cut: nothing to compare
            truth, now = _within(nxt, bound, truth)
            dropped |= now
            expected = snapshot(ref, truth, ref.report(truth))
            instances.MAX_INSTANCE_ROOTS = bound
            for k, rec in sides.items():
                states[k] = rec.observe(states[k], rec.parse(text, i))
                facts, probabilities = snapshot(rec, states[k], rec.report(states[k]))
                # the bounded recognizer says approximate whenever it drops an extension past the bound,
                # consistent or not; the reference only knows of the consistent ones it dropped
                assert facts[:4] + facts[5:] == expected[0][:4] + expected[0][5:], (k, actions[: i + 1])
                assert probabilities == pytest.approx(expected[1], abs=1e-9, rel=0), (k, actions[: i + 1])
                assert facts[4] or not dropped, (k, actions[: i + 1])
    finally:
        instances.MAX_INSTANCE_ROOTS = saved
