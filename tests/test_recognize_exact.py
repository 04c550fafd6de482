"""The exact semantics of recognition (DESIGN.md "Plan recognition", docs/recognition.md): the recognizer's
rejected observations, completed categories, pending goals, their probabilities, the number of explanations
and what may come next equal an exhaustive reference's (`recognize_oracle`) after every observation — on
random lexicons written by hand (partial orders as set and layered arguments, rightward arguments, actions
shared between goals) and on lexicons derived from random methods, over two or three objects, with random
interleavings."""
from __future__ import annotations

import re
from itertools import product

import pytest
from hypothesis import HealthCheck, currently_in_test_context, example, given, reject, settings
from hypothesis import strategies as st

import dsl
from dsl.core.category import Atomic, Functor, SetFunctor
from dsl.core.ir import Domain, ObjectDecl, Operator, Param, RecEntry, Recognition, TypeDecl
from dsl.recognize import Recognizer, derive_recognition
from recognize_oracle import Oracle, TooMuchWork, run as oracle_run
from recognize_strategies import (OBJECTS, X, domain_of, draw_case, hand_written, method_domains, open_hand_written,
                                  open_method_domains, open_streams, streams)


def _norm(text: str) -> str:
    """Open parameters renamed ``?1``, ``?2`` … in order (the recognizer prints ``?y``, the reference ``?1``)."""
    names: dict[str, str] = {}
    return re.sub(r"\?[\w.:]+", lambda m: names.setdefault(m.group(0), f"?{len(names) + 1}"), text)


def _ground(action: str, objects) -> set[str]:
    """Every ground action an action with open parameters (``e(o1, ?y)``) stands for."""
    name, _, rest = action.partition("(")
    args = [a.strip() for a in rest.rstrip(")").split(",") if a.strip()]
    open_ = list(dict.fromkeys(a for a in args if a.startswith("?")))
    out = set()
    for values in product(objects, repeat=len(open_)):
        v = dict(zip(open_, values))
        out.add(f"{name}({', '.join(v.get(a, a) for a in args)})")
    return out


def compare(domain, recognition, objects, actions):
    """The recognizer's reports against the reference's, observation by observation."""
    rec = Recognizer(domain, recognition, beam=1_000_000)
    oracle = Oracle(rec.lexicon, objects)
    try:
        expected = oracle_run(oracle, actions)
    except TooMuchWork:
        if not currently_in_test_context():
            raise
        # brute force past its bound (`recognize_oracle.WORK_LIMIT`, a few CPU seconds): hypothesis draws
        # another example instead of waiting minutes for this one (rare: about 2% of the random draws)
        reject()
    state = rec.initial()
    for i, (a, want) in enumerate(zip(actions, expected)):
        state = rec.observe(state, rec.parse(a, i))
        got = rec.report(state)
        where = (actions[: i + 1], [f"{e.action}({', '.join(p.name for p in e.params)}) : {e.category}"
                                    for e in rec.recognition.entries], rec.lexicon.goals)
        assert not got.approximate
        assert got.rejected == want["rejected"], where
        completed = {_norm(c.task): c.probability for c in got.completed}
        assert completed == pytest.approx(want["completed"], abs=1e-9), where
        assert {_norm(p.goal): p.probability for p in got.pending} == pytest.approx(want["pending"], abs=1e-9), where
        assert got.explanations == want["explanations"], where
        nxt = {_norm(p.goal): set().union(*(_ground(a, objects) for a in p.next)) for p in got.pending}
        assert nxt == want["next"], where


DELIVER = """
domain deliver
types object
objects p, q: object
operator WALK(o: object)
operator GRAB(o: object)
operator OPEN(o: object)
operator DROP(o: object)
recognize
  WALK(o) : Walk(o)
  GRAB(o) : Grab(o)
  OPEN(o) : Open(o)
  DROP(o) : (Deliver(o) \\ Walk(o)) \\ {Grab(o), Open(o)}
  goals Deliver
"""


def test_issue_example_an_action_before_its_predecessor_is_rejected():
    """WALK < GRAB, WALK < OPEN, GRAB < DROP, OPEN < DROP, observed GRAB WALK OPEN DROP: GRAB came before WALK,
    so no Deliver(p) can use it — rejected; then DROP still lacks a GRAB and is rejected too."""
    d = dsl.loads(DELIVER)
    reports = Recognizer(d).run(["GRAB(p)", "WALK(p)", "OPEN(p)", "DROP(p)"])
    assert [r.rejected for r in reports] == [True, False, False, True]
    (pending,) = reports[2].pending
    assert pending.goal == "Deliver(p)" and pending.next == ("GRAB(p)",)
    assert pending.missing == ("Grab(p)", "DROP(p)")
    compare(d, None, ("p", "q"), ["GRAB(p)", "WALK(p)", "OPEN(p)", "DROP(p)", "GRAB(p)", "DROP(p)"])


def test_one_observation_never_serves_two_instances():
    """Two WALKs and one GRAB: the GRAB belongs to one of the two Deliver instances, not both."""
    d = dsl.loads(DELIVER)
    compare(d, None, ("p",), ["WALK(p)", "WALK(p)", "GRAB(p)", "OPEN(p)", "DROP(p)"])
    reports = Recognizer(d).run(["WALK(p)", "WALK(p)", "GRAB(p)", "OPEN(p)", "DROP(p)"])
    assert {c.task for c in reports[-1].completed} >= {"Deliver(p)"}
    assert [p.goal for p in reports[-1].pending] == ["Deliver(p)"]     # the other WALK's instance


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_hand_written_lexicons_agree_with_the_reference(data):
    domain, objects = data.draw(hand_written())
    compare(domain, None, objects, data.draw(streams(objects)))


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_derived_lexicons_agree_with_the_reference(data):
    domain, objects = data.draw(method_domains())
    compare(domain, derive_recognition(domain), objects, data.draw(streams(objects)))


def _open_domain():
    """``A(x) : Left(x, y)``, ``B(y) : Pair(x, y) \\ Left(x, y)`` — built as IR: a `.mg` file may not leave a
    category's parameter unbound (E104), a lexicon derived from methods may."""
    left, pair = Atomic("Left", (), ("x", "y")), Atomic("Pair", (), ("x", "y"))
    entries = (RecEntry("A", left, (Param("x", "object"),)),
               RecEntry("B", Functor(pair, "\\", left), (Param("y", "object"),)))
    return Domain("open", types=(TypeDecl("object"),), objects=(ObjectDecl("p", "object"), ObjectDecl("q", "object")),
                  operators=(Operator("A", X), Operator("B", X)),
                  recognition=Recognition(entries, ("Pair", "Left")))


def test_a_parameter_left_open_is_bound_by_a_later_category():
    """``A(p)`` leaves Left's second parameter open (``Left(p, ?y)``); ``B(q)`` binds it: Pair(p, q)."""
    d = _open_domain()
    reports = Recognizer(d).run(["A(p)", "B(q)"])
    assert [c.task for c in reports[0].completed] == ["Left(p, ?y)"]
    assert [(p.goal, p.next) for p in reports[0].pending] == [("Pair(p, ?y)", ("B(?x)",))]
    assert not reports[1].rejected and "Pair(p, q)" in [c.task for c in reports[1].completed]
    compare(d, None, ("p", "q"), ["A(p)", "B(q)", "A(q)", "B(q)", "B(p)"])


def test_what_comes_next_inside_a_subtree_is_bound_by_the_member_it_fills():
    """``c(x) : B(x, x)\\A(y)`` after ``b(o1) : A(o1)`` can fill ``a(o2)``'s member ``B(o2, y)`` only as
    ``c(o2)``: the subtree's next step is bound by the member it fills (it was offered as ``c(?x)``, every c,
    before; random hypothesis found it)."""
    def atom(name, *params):
        return Atomic(name, (), params)
    entries = (RecEntry("a", SetFunctor(Functor(atom("C", "x"), "/", atom("A", "x")), "\\",
                                        (atom("A", "x"), atom("B", "x", "y"))), X),
               RecEntry("a", Functor(atom("C", "x"), "\\", atom("A", "x")), X),
               RecEntry("b", SetFunctor(Functor(Functor(atom("B", "x", "y"), "/", atom("A", "x")), "\\", atom("A", "x")),
                                        "\\", (atom("A", "x"), atom("A", "x"))), X),
               RecEntry("b", atom("A", "x"), X),
               RecEntry("c", Functor(atom("B", "x", "x"), "\\", atom("A", "y")), X))
    domain = domain_of(entries, ("C",), OBJECTS)
    report = Recognizer(domain).run(["b(o1)", "b(o2)"])[-1]
    assert {p.goal: p.next for p in report.pending if p.goal in ("C(o1)", "C(o2)")} == \
        {"C(o1)": ("c(o1)",), "C(o2)": ("c(o2)",)}
    compare(domain, None, OBJECTS, ["b(o1)", "d(o1)", "d(o1)", "b(o2)"])


@pytest.mark.xfail(strict=True, reason="open (issue 17): after a(o1) a(o2) the recognizer offers b(o2) as a next "
                   "step of D(o1, ?1) and b(o1) of D(o2, ?1); the reference does not (random hypothesis found it "
                   "on main, 2026-12-22; cause not found yet)")
def test_next_of_an_open_goal_through_a_member_with_a_repeated_parameter():
    """``a(x) : C(y)/B(x, y)`` leaves y open; ``b(x) : B(x, x)`` can fill ``B(o2, y)`` only with y = o2, which
    cannot make the C(o1) that ``c(x) : D(x, y)\\{A(x), C(x)}`` needs for D(o1, ?1)."""
    def atom(name, *params):
        return Atomic(name, (), params)
    entries = (RecEntry("a", atom("A", "x"), X),
               RecEntry("a", Functor(atom("C", "y"), "/", atom("B", "x", "y")), X),
               RecEntry("b", atom("B", "x", "x"), X),
               RecEntry("b", atom("A", "x"), X),
               RecEntry("c", SetFunctor(atom("D", "x", "y"), "\\", (atom("A", "x"), atom("C", "x"))), X))
    compare(domain_of(entries, ("A", "D"), OBJECTS[:2]), None, OBJECTS[:2], ["a(o1)", "a(o2)"])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_open_parameters_agree_with_the_reference(data):
    domain, objects = data.draw(open_hand_written())
    # open parameters multiply the reference's trees (every object may bind them): streams of up to 4
    compare(domain, None, objects, data.draw(streams(objects[:2], 4)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_derived_lexicons_with_method_variables_agree_with_the_reference(data):
    domain, objects = data.draw(open_method_domains())
    compare(domain, derive_recognition(domain), objects, data.draw(open_streams(objects[:2])))


def test_the_reference_gives_up_past_its_work_limit():
    """`Oracle(..., limit=N)` stops with `TooMuchWork` once it has spent N units (the property tests then
    reject the draw); within the limit it answers as before."""
    d = dsl.loads(DELIVER)
    rec = Recognizer(d)
    stream = ["WALK(p)", "GRAB(p)", "OPEN(p)", "DROP(p)"]
    with pytest.raises(TooMuchWork):
        oracle_run(Oracle(rec.lexicon, ("p", "q"), limit=10), stream)
    roomy = Oracle(rec.lexicon, ("p", "q"))
    assert oracle_run(roomy, stream)[-1]["completed"] == pytest.approx({"Deliver(p)": 1.0})
    assert 10 < roomy.work <= roomy.limit


SHOTS = """
domain shots
types object
objects s1, h1, h2: object
operator wash(s: object)
operator pick(h: object, s: object, d: object)
operator fill(s: object, h: object)
operator serve(s: object)
recognize
  wash(x_0) : Clean(x_0)
  pick(x_0, x_1, x_4) : Hold(x_0, x_1)
  fill(x_0, x_4) : Mid(x_0) \\ Hold(x_4, x_0)
  serve(x_0) : (Full(x_0) \\ Clean(x_0)) \\ Mid(x_0)
  goals Full
"""


def test_next_actions_keep_unbound_variables_of_two_entries_apart():
    """Entries name their variables alike (the HDDL methods' ``x_0`` …): after ``wash(s1)`` the next step is a
    ``pick`` of s1 by any hand from any place — ``pick(?h, s1, ?d)``, two variables, not one (the unbound
    ``x_4`` of ``fill``, which begins ``Mid``, and the unbound ``x_4`` of ``pick``, which begins ``fill``'s
    member, were once one variable: ``pick(?h, s1, ?h)``)."""
    d = dsl.loads(SHOTS)
    steps = ["wash(s1)", "pick(h1, s1, h2)", "fill(s1, h1)", "serve(s1)"]
    reports = Recognizer(d).run(steps)
    (pending,) = reports[0].pending
    assert pending.next == ("pick(?h, s1, ?d)",)
    assert [c.task for c in reports[3].completed if c.goal] == ["Full(s1)"]
    compare(d, None, ("s1", "h1", "h2"), steps)
    compare(d, None, ("s1", "h1", "h2"), ["wash(s1)", "pick(h2, h1, h2)", "pick(h1, s1, h1)", "fill(s1, h1)"])


# ---------------------------------------------------------------------------------------- next-step index

def _without_index(rec: Recognizer) -> Recognizer:
    """`rec` trying every group with every observation and choice (no `InstanceInfo.follow` index: any category)."""
    rec._admits = lambda obs: (lambda kid: frozenset({None}))
    return rec


def same_with_and_without_index(domain, recognition, actions):
    """The recognizer that tries a group only with an observation among its next steps reports exactly what
    one that tries every group does — the index drops only extensions no goal instance can hold — after every
    observation, with the explanations it keeps (counts, classes and their weights)."""
    fast, slow = Recognizer(domain, recognition, beam=1_000_000), _without_index(Recognizer(domain, recognition,
                                                                                            beam=1_000_000))
    a, b = fast.initial(), slow.initial()
    for i, text in enumerate(actions):
        a, b = fast.observe(a, fast.parse(text, i)), slow.observe(b, slow.parse(text, i))
        assert fast.report(a).to_json() == slow.report(b).to_json(), actions[: i + 1]
        assert sorted(round(lw, 9) for c in a.components for lw, _ in c.explanations) == \
            sorted(round(lw, 9) for c in b.components for lw, _ in c.explanations), actions[: i + 1]



@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_the_next_step_index_drops_nothing_consistent(data):
    same_with_and_without_index(*draw_case(data))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(["wash(s1)", "wash(h1)", "pick(h1, s1, h2)", "pick(h2, s1, h2)", "pick(h1, h1, s1)",
                                 "fill(s1, h1)", "fill(s1, h2)", "fill(h1, h1)", "serve(s1)", "serve(h1)"]),
                min_size=1, max_size=7))
@example(["wash(s1)", "pick(h1, s1, h2)", "fill(s1, h1)", "serve(s1)"])
@example(["pick(h2, s1, h2)", "wash(s1)", "pick(h1, s1, h2)", "fill(s1, h2)", "fill(s1, h1)", "serve(s1)"])
def test_the_next_step_index_with_several_unbound_variables(actions):
    same_with_and_without_index(dsl.loads(SHOTS), None, actions)
