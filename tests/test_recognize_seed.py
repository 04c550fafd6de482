"""Seed 000, Section V.A: plan recognition of the pick-up example, step by step, through the .mg front end."""
from __future__ import annotations

import pytest

import dsl
import grammars
from dsl.core.diagnostics import MgError
from dsl.recognize import Recognizer

SEED = ["GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)"]


@pytest.fixture(scope="module")
def domain():
    return dsl.load(grammars.path("pick_up.mg"))


@pytest.fixture(scope="module")
def two_blocks():
    text = grammars.path("pick_up.mg").read_text(encoding="utf-8")
    text = text.replace("objects block1: block; ground: location",
                        "objects block1, block2: block; ground: location")
    assert "block2" in text
    return dsl.loads(text, path="two_blocks.mg")


def pending(report):
    return {p.goal: p for p in report.pending}


def completed(report):
    return {c.task: c for c in report.completed}


def test_section_V_A_plan_recognition_example(domain):
    reports = Recognizer(domain).run(SEED)
    # after GO_TO: MoveTo done, PickUp pending, SEARCH needed before anything else
    assert set(completed(reports[0])) == {"MoveTo(block1)"}
    assert pending(reports[0])["PickUp(block1)"].next == ("SEARCH(block1)",)
    assert pending(reports[0])["PickUp(block1)"].missing[0] == "Search(block1)"
    # Step 1 of the derivation: GO_TO SEARCH MOVE_HAND_TO ⇒ PreGrasp
    assert set(completed(reports[2])) == {"PreGrasp(block1)"}
    # h[1:4] = (GO_TO, SEARCH, MOVE_HAND_TO, CLOSE_FINGERS): Grasp complete, Pick up pending, Lift up remains
    r4 = reports[3]
    assert set(completed(r4)) == {"Grasp(block1)"}
    assert completed(r4)["Grasp(block1)"].probability == pytest.approx(1.0)
    p = pending(r4)["PickUp(block1)"]
    assert p.missing == ("MOVE_HAND_UP(block1)",)
    assert p.next == ("MOVE_HAND_UP(block1)",)
    assert p.probability == pytest.approx(1.0)
    # Step 3: the goal is recognised, nothing pending
    assert completed(reports[4])["PickUp(block1)"].goal
    assert reports[4].pending == ()
    assert not any(r.rejected or r.approximate for r in reports)


def test_search_before_go_to_is_the_same_plan(domain):
    rec = Recognizer(domain)
    reports = rec.run([SEED[1], SEED[0]] + SEED[2:])
    assert set(completed(reports[3])) == {"Grasp(block1)"}
    assert pending(reports[3])["PickUp(block1)"].next == ("MOVE_HAND_UP(block1)",)
    state = rec.initial()
    for a in [SEED[1], SEED[0]] + SEED[2:]:
        state = rec.observe(state, rec.parse(a))
    assert rec.complete_as(state) == {"PickUp(block1)"}


def test_bare_action_names_as_the_seed_writes_them(domain):
    # GO_TO alone may mean block1 or ground; MOVE_HAND_TO is afforded by blocks only, which settles it
    reports = Recognizer(domain).run(["GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS"])
    assert pending(reports[0])["PickUp(block1)"].probability == pytest.approx(0.5)
    assert set(completed(reports[3])) == {"Grasp(block1)"}
    assert pending(reports[3])["PickUp(block1)"].next == ("MOVE_HAND_UP(block1)",)


def test_two_interleaved_goals_on_two_blocks(two_blocks):
    actions = ["GO_TO(block1)", "GO_TO(block2)", "SEARCH(block2)", "SEARCH(block1)", "MOVE_HAND_TO(block2)",
               "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)", "CLOSE_FINGERS(block2)",
               "MOVE_HAND_UP(block2)"]
    rec = Recognizer(two_blocks)
    reports = rec.run(actions)
    assert not any(r.rejected for r in reports)
    state = rec.initial()
    for a in actions:                     # parameters never mix: every goal instance is on one block
        state = rec.observe(state, rec.parse(a))
        for component in state.components:
            for _, e in component.explanations:
                for g in e.groups:
                    assert len({r.category.params if hasattr(r, "category") else r.result.params
                                for r in g.roots}) == 1
    assert set(pending(reports[5])) == {"PickUp(block1)", "PickUp(block2)"}
    assert pending(reports[5])["PickUp(block2)"].next == ("CLOSE_FINGERS(block2)",)
    assert completed(reports[7])["PickUp(block1)"].goal
    assert set(pending(reports[7])) == {"PickUp(block2)"}
    assert set(completed(reports[9])) == {"PickUp(block1)", "PickUp(block2)"}
    # the tree of block1's pick-up covers exactly block1's observations, though block2's interleave
    state = rec.initial()
    for a in actions:
        state = rec.observe(state, rec.parse(a))
    (_, best), = state.explanations
    roots = {str(r.category): r for r in best.roots}
    assert roots["PickUp(block1)"].observations() == {0, 3, 5, 6, 7}
    assert roots["PickUp(block2)"].observations() == {1, 2, 4, 8, 9}


def test_one_block_never_completes_the_others_goal(two_blocks):
    rec = Recognizer(two_blocks)
    reports = rec.run(["GO_TO(block1)", "SEARCH(block2)", "MOVE_HAND_TO(block1)"])
    assert reports[2].rejected   # PreGrasp(block1) needs Search(block1), not Search(block2)


@pytest.mark.parametrize("actions, bad", [
    (["GO_TO(block1)", "MOVE_HAND_TO(block1)"], 1),                       # before SEARCH
    (["GO_TO(block1)", "SEARCH(block1)", "CLOSE_FINGERS(block1)"], 2),    # before MOVE_HAND_TO
    (["MOVE_HAND_UP(block1)"], 0),
])
def test_order_violations_are_rejected(domain, actions, bad):
    rec = Recognizer(domain)
    reports = rec.run(actions)
    assert [r.rejected for r in reports] == [i == bad for i in range(len(actions))]


def test_rejected_observation_is_left_out_and_recognition_goes_on(domain):
    rec = Recognizer(domain)
    reports = rec.run(["GO_TO(block1)", "MOVE_HAND_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)",
                       "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)"])
    assert reports[1].rejected and not any(r.rejected for r in reports[2:])
    assert completed(reports[-1])["PickUp(block1)"].goal


@pytest.mark.parametrize("action, code", [("FLY(block1)", "E854"), ("GO_TO(block1, block1)", "E855"),
                                          ("GO_TO(block7)", "E855"), ("GO_TO(block1", "E853")])
def test_bad_observations_are_located_errors(domain, action, code):
    rec = Recognizer(domain)
    with pytest.raises(MgError) as info:
        rec.parse(action)
    assert info.value.diagnostics[0].code == code


# ----------------------------------------------------------------------------------------------- hypothesis

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

THREE = grammars.path("pick_up.mg").read_text(encoding="utf-8").replace(
    "objects block1: block; ground: location", "objects block1, block2, block3: block; ground: location")


@st.composite
def interleavings(draw):
    """Any merge of valid pick-up sequences of some of three blocks (each block's own order kept)."""
    blocks = draw(st.lists(st.sampled_from(["block1", "block2", "block3"]), min_size=1, max_size=3, unique=True))
    queues = []
    for b in blocks:
        first = ["GO_TO", "SEARCH"] if draw(st.booleans()) else ["SEARCH", "GO_TO"]
        queues.append([f"{a}({b})" for a in first + ["MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]])
    out = []
    while any(queues):
        q = draw(st.sampled_from([q for q in queues if q]))
        out.append(q.pop(0))
    return blocks, out


@settings(max_examples=30, deadline=None)
@given(interleavings())
def test_any_interleaving_of_pick_ups_is_recognized_goal_by_goal(case):
    blocks, actions = case
    rec = Recognizer(dsl.loads(THREE, path="three.mg"))
    reports = rec.run(actions)
    assert not any(r.rejected or r.approximate for r in reports)
    assert all(r.explanations <= 2 ** len(blocks) for r in reports)  # per block: its GO_TO and SEARCH together or not
    assert {k for k, c in completed(reports[-1]).items() if c.goal} == {f"PickUp({b})" for b in blocks}
    def objects(seq):
        return {a[a.index("(") + 1:-1] for a in seq}

    for i, r in enumerate(reports):       # pending exactly from a block's first action to before its last
        started, due = objects(actions[:i + 1]), objects(actions[i + 1:])
        assert set(pending(r)) == {f"PickUp({b})" for b in started & due}
