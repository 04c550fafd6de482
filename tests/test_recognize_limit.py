"""The bound on a goal instance's separate parts (`instances.MAX_INSTANCE_ROOTS`) drops only the extensions
past it: the others of the same explanation and observation are still found (docs/recognition.md, "Beam").

Found on an IPC domain (Hiking, total-order, problem 5): a right recursion leaves one waiting root per step
(`trip_to2 → trip_to2 trip_to2`, derived as `… : trip_to2 / trip_to2`), and at the step whose base case
closes the chain the first placing tried — the leaf as a root of its own, one part more — was past the bound:
its `LimitExceeded` ended the search, so the fill that closes the chain was never tried, the observation was
rejected though it was among `next`, and the report did not say it was approximate."""
from __future__ import annotations

import dsl
from dsl.recognize import Recognizer
from dsl.recognize.instances import MAX_INSTANCE_ROOTS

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
