"""The recognizer's semantics (DESIGN.md "Plan recognition"): interval order, rightward arguments, the
probability model of docs/recognition.md computed by hand, and the beam."""
from __future__ import annotations

import pytest

import dsl
from dsl.recognize import Recognizer
from recognize_support import AMBIGUOUS

HAND = """
domain hand
types object
objects b1, b2: object
operator GO_TO(o: object)
operator TOUCH(o: object)
operator LIFT(o: object)
recognize
  GO_TO(o) : MoveTo(o)
  TOUCH(o) : Push(o) \\ MoveTo(o)
  TOUCH(o) : Contact(o) \\ MoveTo(o)
  LIFT(o)  : PickUp(o) \\ Contact(o)
  goals PickUp, Push
"""

ORDER = """
domain order
operator B1()
operator B2()
operator C0()
operator D1()
operator D2()
operator W0()
recognize
  B1 : B1c
  B2 : B \\ B1c
  C0 : C
  D1 : D1c
  D2 : D \\ D1c
  W0 : (A \\ {B, C}) \\ D
  goals A
"""

RIGHT = """
domain right
operator S0()
operator T0()
operator X0()
operator Y0()
recognize
  S0 : G / {X, Y}
  T0 : (H / X) / Y
  X0 : X
  Y0 : Y
  goals G, H
"""


def run(text, actions, **options):
    rec = Recognizer(dsl.loads(text), **options)
    state = rec.initial()
    reports = []
    for a in actions:
        state = rec.observe(state, rec.parse(a))
        reports.append(rec.report(state))
    return rec, state, reports


def probabilities(report):
    return ({c.task: c.probability for c in report.completed},
            {p.goal: p.probability for p in report.pending})


def test_probability_model_two_goals_by_hand():
    # π(PickUp) = 3/4, π(Push) = 1/4 (priors 3 : 1, normalised).
    _, _, reports = run(HAND, ["GO_TO(b1)", "TOUCH(b1)", "GO_TO(b2)", "LIFT(b1)"],
                        priors={"PickUp": 3, "Push": 1})
    done, pend = probabilities(reports[0])
    # one explanation {MoveTo(b1)}; G = {Push(b1), PickUp(b1)}, w = 1: P(PickUp) = 1 - (1 - 3/4)
    assert pend == pytest.approx({"PickUp(b1)": 0.75, "Push(b1)": 0.25})
    done, pend = probabilities(reports[1])
    # E1 = {Push(b1)}:    W = 1/2 (TOUCH has 2 categories) * π(Push)   = 1/8
    # E2 = {Contact(b1)}: W = 1/2                  * π(PickUp) = 3/8;   Z = 1/2
    assert done == pytest.approx({"Push(b1)": 0.25, "Contact(b1)": 0.75})
    assert pend == pytest.approx({"PickUp(b1)": 0.75})
    done, pend = probabilities(reports[2])
    # a second, independent root MoveTo(b2) (w = 1) changes no ratio
    assert done == pytest.approx({"Push(b1)": 0.25, "Contact(b1)": 0.75, "MoveTo(b2)": 1.0})
    assert pend == pytest.approx({"PickUp(b1)": 0.75, "PickUp(b2)": 0.75, "Push(b2)": 0.25})
    done, pend = probabilities(reports[3])
    # LIFT needs Contact(b1): E1 has none and drops out
    assert done == pytest.approx({"PickUp(b1)": 1.0, "MoveTo(b2)": 1.0})
    assert reports[3].explanations == 1


def test_uniform_priors_by_default():
    _, _, reports = run(HAND, ["GO_TO(b1)", "TOUCH(b1)"])
    done, pend = probabilities(reports[1])
    assert done == pytest.approx({"Push(b1)": 0.5, "Contact(b1)": 0.5})
    assert pend == pytest.approx({"PickUp(b1)": 0.5})


@pytest.mark.parametrize("actions, ok", [
    (["B1", "B2", "C0", "D1", "D2", "W0"], True),
    (["C0", "B1", "B2", "D1", "D2", "W0"], True),
    (["B1", "C0", "B2", "D1", "D2", "W0"], True),    # set members {B, C} interleave
    (["D1", "D2", "B1", "B2", "C0", "W0"], False),   # D before B and C
    (["B1", "D1", "B2", "D2", "C0", "W0"], False),   # D overlaps B
    (["B1", "B2", "D1", "C0", "D2", "W0"], False),   # C inside D
])
def test_interval_order_of_nested_arguments(actions, ok):
    rec, state, reports = run(ORDER, actions)
    assert (rec.complete_as(state) == {"A"}) is ok
    assert reports[-1].rejected is not ok


@pytest.mark.parametrize("actions, complete", [
    (["S0", "X0", "Y0"], {"G"}),
    (["S0", "Y0", "X0"], {"G"}),
    (["T0", "Y0", "X0"], {"H"}),      # (H/X)/Y: Y first, then X
    (["T0", "X0", "Y0"], set()),
    (["X0", "S0", "Y0"], set()),      # X before the anchor cannot fill a rightward argument
])
def test_rightward_arguments(actions, complete):
    rec, state, _ = run(RIGHT, actions)
    assert rec.complete_as(state) == complete


def test_waiting_category_reports_what_it_awaits():
    _, _, reports = run(RIGHT, ["S0", "Y0"])
    (p,) = [p for p in reports[0].pending if p.goal == "G"]
    assert sorted(p.missing) == ["X", "Y"] and sorted(p.next) == ["X0()", "Y0()"]
    (p,) = [p for p in reports[1].pending if p.goal == "G" and p.probability > 0.5]
    assert p.missing == ("X",) and p.next == ("X0()",)


def test_beam_cut_is_flagged_and_probabilities_stay_normalised():
    # the beam bounds packed explanations: after n observations, one per number of P's (n + 1)
    _, state, reports = run(AMBIGUOUS, ["A0"] * 4, beam=3)
    assert [r.approximate for r in reports] == [False, False, True, True]
    assert len(state.explanations) == 3
    done, _ = probabilities(reports[-1])
    assert sum(done.values()) >= 1.0 - 1e-9
    _, _, exact = run(AMBIGUOUS, ["A0"] * 4)
    assert not any(r.approximate for r in exact) and exact[-1].explanations == 16
    done, _ = probabilities(exact[-1])
    assert done == pytest.approx({"P": 15 / 16, "Q": 15 / 16})   # P is missing only from Q Q Q Q
