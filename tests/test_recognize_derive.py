"""The unified formalism (seed 000, Sections V.A–B): the recognition lexicon derived from the methods."""
from __future__ import annotations

import dataclasses

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import dsl
import grammars
from dsl.core.ir import Domain, Method, ObjectDecl, Operator, Param, Subtask, TaskDecl, TypeDecl
from dsl.recognize import Recognizer, derive, derive_recognition, format_recognition
from recognize_support import accepted, ground_actions, linearizations

BIG_BEAM = 1_000_000
SEED_METHODS = ("m_pickup", "m_grasp")


@pytest.fixture(scope="module")
def domain():
    return dsl.load(grammars.path("pick_up.mg"))


def test_derived_lexicon_of_the_seed_domain(domain):
    d = derive(domain)
    assert d.diagnostics == ()
    text = format_recognition(d.recognition)
    # the seed's PickUp \ Grasp and PreGrasp \ {MoveTo, Search}, read off m_pickup's partial order
    assert r"MOVE_HAND_UP(o) : pick_up(o)\{GO_TO(o), SEARCH(o)}\grasp(o)" in text
    assert r"MOVE_HAND_UP(o) : (pick_up(o)\SEARCH(o))\grasp(o)" in text         # m_pickup_near
    assert r"CLOSE_FINGERS(o) : grasp(o)\MOVE_HAND_TO(o)" in text
    assert d.recognition.derived and set(d.recognition.goals) == {"pick_up", "grasp"}     # both commandable


def test_section_V_A_derived_lexicon_accepts_what_the_seeds_accepts(domain):
    """With the seed's two methods (Section V.B), the derived lexicon accepts exactly the action sequences the
    hand-written lexicon of Section V.A accepts as Pick up — enumerated over every ground action (block1 and
    ground) up to the plan's length."""
    seed_only = dataclasses.replace(domain, methods=tuple(m for m in domain.methods if m.name in SEED_METHODS),
                                    recognition=None)
    alphabet = ground_actions(domain)
    hand = accepted(Recognizer(domain, beam=BIG_BEAM), alphabet, 5, "PickUp(block1)")
    derived = accepted(Recognizer(seed_only, beam=BIG_BEAM), alphabet, 5, "pick_up(block1)")
    assert hand == derived == {
        ("GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)"),
        ("SEARCH(block1)", "GO_TO(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)")}
    # the shipped file adds m_pickup_near (no GO_TO when already near): exactly one more sequence
    full = accepted(Recognizer(domain, derive_recognition(domain), beam=BIG_BEAM), alphabet, 5, "pick_up(block1)")
    assert full - hand == {("SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)",
                            "MOVE_HAND_UP(block1)")}
    assert full == linearizations(domain, "pick_up", ("block1",), 5)


MG = """
domain shapes
operator A()
operator B()
operator C()
operator D()
task t
method {name} = t:
  {body}
"""


def load(body, name="m"):
    return dsl.loads(MG.format(name=name, body=body), path="shapes.mg")


def sequences(d, max_len=5):
    rec = Recognizer(d, derive_recognition(d), beam=BIG_BEAM)
    return accepted(rec, ground_actions(d), max_len, "t")


def test_several_maximal_subtasks_give_lexical_ambiguity():
    d = load("a: A(), b: B()")
    anchors = sorted(e.action for e in derive_recognition(d).entries if "t" in str(e.category))
    assert anchors == ["A", "B"]
    assert sequences(d) == {("A()", "B()"), ("B()", "A()")} == linearizations(d, "t", (), 5)


def test_series_parallel_with_an_intermediate_category():
    d = load("a: A(), b: B(), c: C(), d: D()\n  order a < b, b < d, c < d")
    rec = derive_recognition(d)
    assert any("m_part1" in str(e.category) for e in rec.entries)      # the seed's PreGrasp, generated
    assert sequences(d) == linearizations(d, "t", (), 5) == {
        ("A()", "B()", "C()", "D()"), ("A()", "C()", "B()", "D()"), ("C()", "A()", "B()", "D()")}


def test_a_parallel_block_keeps_its_place_in_a_long_series():
    """A < B < C < {D, E} < G < F: the series' blocks were sorted by the sum of their elements' predecessors,
    which put the block {D, E} (3 + 3) after G (5), so the entry anchored on F read G before D and E (Monroe's
    ``m_repair_line_with_tree``, where ``{clear_tree, remove_wire}`` came after ``turn_on_power``)."""
    d = dsl.loads("""
domain long
operator A()
operator B()
operator C()
operator D()
operator E()
operator F()
operator G()
task t
method m = t: a: A(), b: B(), c: C(), d: D(), e: E(), g: G(), f: F()
  order a < b, b < c, c < d, c < e, d < g, e < g, g < f
""", path="long.mg")
    assert r"F() : (((t\A)\B)\C)\{D, E}\G" in format_recognition(derive_recognition(d))
    assert sequences(d, 7) == linearizations(d, "t", (), 7) == {
        tuple(f"{x}()" for x in "ABCDEGF"), tuple(f"{x}()" for x in "ABCEDGF")}


def test_non_series_parallel_order_is_reported_with_the_method_name():
    d = load("a: A(), b: B(), c: C(), d: D()\n  order a < b, c < b, c < d", name="n_shape")
    result = derive(d)
    (diag,) = result.diagnostics
    assert diag.code == "W861" and "n_shape" in diag.message
    assert diag.span.file == "shapes.mg" and diag.span.line == 8
    assert not any("t" == e.category.name for e in result.recognition.entries if hasattr(e.category, "name"))


def test_recursion_in_last_position_becomes_a_rightward_argument():
    d = dsl.loads("""
domain loop
operator STEP()
operator END()
task loop
method again = loop: s: STEP(), l: loop()
  order s < l
method stop = loop: s: STEP(), e: END()
  order s < e
""", path="loop.mg")
    result = derive(d)
    assert result.diagnostics == ()
    assert "STEP() : loop/loop" in format_recognition(result.recognition)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    expected = {("STEP()",) * n + ("END()",) for n in range(1, 5)}
    assert accepted(rec, ["STEP()", "END()"], 5, "loop") == expected == linearizations(d, "loop", (), 5)


def test_recursion_beside_other_subtasks_is_reported():
    d = dsl.loads("""
domain par
operator A()
operator B()
task par
method both = par: a: A(), l: par()
method base = par: b: B()
""", path="par.mg")
    result = derive(d)
    assert [x.code for x in result.diagnostics] == ["W862"] and "both" in result.diagnostics[0].message
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    got = accepted(rec, ["A()", "B()"], 3, "par")
    # `A : par \ par` expresses the inner par before A; A before the inner par's B is what is lost
    assert got < linearizations(d, "par", (), 3)
    assert ("B()", "A()") in got and ("A()", "B()") not in got


def test_a_task_that_may_decompose_into_nothing_is_an_optional_subtask():
    """``maybe`` has a method without subtasks (the IPC's "already achieved"): where it is a subtask it may
    be left out, the order kept through it (A < maybe < B keeps A < B)."""
    d = dsl.loads("""
domain opt
operator A()
operator B()
operator C()
task t
task maybe
method m = t: a: A(), x: maybe(), b: B()
  order a < x, x < b
method done = maybe:
method go = maybe: c: C()
""", path="opt.mg")
    result = derive(d)
    assert result.diagnostics == ()
    assert r"B() : t\A" in format_recognition(result.recognition)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    expected = {("A()", "B()"), ("A()", "C()", "B()")}
    assert accepted(rec, ["A()", "B()", "C()"], 4, "t") == expected == linearizations(d, "t", (), 4)


def test_a_unit_recursion_unfolds_until_its_arguments_repeat():
    """``swap = s(x, y): s(y, x)`` (the IPC's ``selectDirection`` shape): s(p, q) is done by A(p, q) or by
    A(q, p); the unfolding stops when the pattern of arguments comes back."""
    d = dsl.loads("""
domain swap
types thing
objects p, q: thing
operator A(x: thing, y: thing)
task s(x: thing, y: thing)
method base = s(x, y): a: A(x, y)
method swap = s(x, y): r: s(y, x)
""", path="swap.mg")
    result = derive(d)
    assert result.diagnostics == ()
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    alphabet = ["A(p, q)", "A(q, p)"]
    assert accepted(rec, alphabet, 2, "s(p, q)") == {("A(p, q)",), ("A(q, p)",)} == \
        linearizations(d, "s", ("p", "q"), 2)


# ----------------------------------------------------------------------------------------------- hypothesis

OPS = ("A0", "A1", "A2")


@st.composite
def small_domains(draw):
    n_tasks = draw(st.integers(1, 3))
    methods = []
    for i in range(n_tasks):
        for k in range(draw(st.integers(1, 2))):
            pool = list(OPS) + [f"T{j}" for j in range(n_tasks)]          # recursion allowed
            names = draw(st.lists(st.sampled_from(pool), min_size=0 if k else 1, max_size=3))   # maybe empty
            labels = [f"s{n}" for n in range(len(names))]
            pairs = [(labels[a], labels[b]) for a in range(len(names)) for b in range(a + 1, len(names))]
            order = tuple(p for p in pairs if draw(st.booleans()))
            subtasks = tuple(Subtask(l, n, ()) for l, n in zip(labels, names))
            methods.append(Method(f"T{i}_{k}", f"T{i}", (), (), (), subtasks, order))
    return Domain("gen", operators=tuple(Operator(o) for o in OPS),
                  tasks=tuple(TaskDecl(f"T{i}") for i in range(n_tasks)), methods=tuple(methods))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_domains())
def test_derived_lexicon_accepts_exactly_the_linearizations(d):
    """Both directions of the round trip, state aside: every linearization of a decomposition of a task is
    recognised as that task complete, and every sequence recognised so is such a linearization. Domains may
    recurse (unit recursions ``T0 → T0`` among them) and have methods without subtasks (their tasks optional
    where they are subtasks); those the derivation reports (W862: recursion beside other subtasks) are left
    out."""
    result = derive(d, goals=d.methods_by_task)           # every task a goal: each task's language
    assume(not result.diagnostics)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    alphabet = [f"{o}()" for o in OPS]
    for task in d.tasks:
        assert accepted(rec, alphabet, 4, task.name) == linearizations(d, task.name, (), 4)


def _unit_domain(methods):
    """A domain of tasks T0…Tn over OPS from ``(name, task, subtasks)`` triples, each method's subtasks in
    sequence."""
    tasks = sorted({t for _, t, _ in methods})
    return Domain("gen", operators=tuple(Operator(o) for o in OPS), tasks=tuple(TaskDecl(t) for t in tasks),
                  methods=tuple(Method(n, t, (), (), (), tuple(Subtask(f"s{i}", x, ()) for i, x in enumerate(sub)),
                                       tuple((f"s{i}", f"s{i + 1}") for i in range(len(sub) - 1)))
                                for n, t, sub in methods))


def test_derived_lexicon_with_a_unit_recursion_under_a_left_recursion():
    """Found by hypothesis in a random run of the property above (T0 → T0 T1 | A0, T1 → A1 | T0): the
    linearizations where T1 becomes T0 inside T0 → T0 T1 and that T0 is itself T0 T1 (A0 A1 A0 =
    ((A0 A1) (A0))) were lost. The T0 that ends T0 → T0 T1 through T1 → T0 is now also read from the left
    (``A0 : T0\\T0``); the right-branching reading alone would need a rightward argument per T1."""
    d = _unit_domain([("T0_0", "T0", ["T0", "T1"]), ("T0_1", "T0", ["A0"]),
                      ("T1_0", "T1", ["A1"]), ("T1_1", "T1", ["T0"])])
    result = derive(d, goals=d.methods_by_task)
    assert not result.diagnostics
    assert r"A0() : T0\T0" in format_recognition(result.recognition)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    for task in ("T0", "T1"):
        assert accepted(rec, [f"{o}()" for o in OPS], 5, task) == linearizations(d, task, (), 5)


CHAIN = [("T0_0", "T0", ["T0", "T1"]), ("T0_1", "T0", ["A0"]), ("T1_0", "T1", ["T2"]),
         ("T2_0", "T2", ["A1"]), ("T2_1", "T2", ["T0"])]


def test_a_unit_chain_under_a_left_recursion_for_the_left_recursive_task():
    """The same through two units (T1 → T2 → T0): T0's own language is complete."""
    d = _unit_domain(CHAIN)
    result = derive(d, goals=d.methods_by_task)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    assert accepted(rec, [f"{o}()" for o in OPS], 5, "T0") == linearizations(d, "T0", (), 5)


@pytest.mark.parametrize("task", ["T1", "T2"])
def test_a_unit_chain_under_a_left_recursion_for_the_tasks_above_it(task):
    """Once a strict xfail: T1 and T2 reach T0 → T0 T1 through units and lost A0 A0 A1 A0 (their unfolding of
    T0 cut the recursion where T0's own did not). A unit is now its task's root entries under another name
    (``A1() : T1\\T0`` from T0's ``A1() : T0\\T0``), so its language is the task's, whatever recursion that
    went through; unfolding the left reading for every task on the path instead multiplied Minecraft-Player's
    lexicon by five and without a bound did not end."""
    d = _unit_domain(CHAIN)
    result = derive(d, goals=d.methods_by_task)
    assert not result.diagnostics
    assert rf"A1() : {task}\T0" in format_recognition(result.recognition)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    assert accepted(rec, [f"{o}()" for o in OPS], 5, task) == linearizations(d, task, (), 5)


@pytest.mark.parametrize("above", [["T1", "A2"], ["A2", "T1"]])
def test_a_method_ending_in_a_finished_task_takes_its_root_entries(above):
    """T3 → A2 T1 over CHAIN: T1 is finished before T3 (it leads nowhere back to T3), so T3's method reads T1
    from T1's root entries with A2 before them (``A1() : (T3\\A2)\\T0``) instead of unfolding T1's methods
    again; T3 → T1 A2 keeps T1 as a leftward argument."""
    d = _unit_domain(CHAIN + [("T3_0", "T3", above)])
    result = derive(d, goals=d.methods_by_task)
    assert not result.diagnostics
    if above[0] == "A2":
        assert r"A1() : (T3\A2)\T0" in format_recognition(result.recognition)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    got = accepted_as_each(rec, [f"{o}()" for o in OPS], 5, ["T0", "T1", "T2", "T3"])
    for task, sequences in got.items():
        assert sequences == linearizations(d, task, (), 5), task


@st.composite
def unit_chains(draw):
    """Three or four tasks over A0 and A1: T0 left-recursive (``T0 → T0 T1 | A``), each other task a unit of a
    later task or of T0 (so T1 reaches T0 through a chain of units, ``T1 → T2 → T0``) and perhaps one more
    method of one or two actions or tasks — the shape where a task reaches a left recursion through units of
    others (CHAIN is one; a draw of the general property above rarely is)."""
    tasks = [f"T{i}" for i in range(draw(st.integers(3, 4)))]
    methods = [("T0_rec", "T0", ["T0", "T1"]), ("T0_base", "T0", [draw(st.sampled_from(["A0", "A1"]))])]
    for i, t in enumerate(tasks[1:], 1):
        methods.append((f"{t}_unit", t, [draw(st.sampled_from(tasks[i + 1:] + ["T0"]))]))
        if draw(st.booleans()):
            pool = ["A0", "A1"] + tasks[i + 1:]
            methods.append((f"{t}_other", t, draw(st.lists(st.sampled_from(pool), min_size=1, max_size=2))))
    return _unit_domain(methods)


def accepted_as_each(rec, alphabet, max_len, tasks):
    """`accepted` for several categories at once (one enumeration of the sequences shared by all)."""
    out = {t: set() for t in tasks}
    observations = [rec.parse(a) for a in alphabet]

    def go(state, seq):
        if seq:
            complete = rec.complete_as(state)
            for t in tasks:
                if t in complete:
                    out[t].add(tuple(seq))
        if len(seq) < max_len:
            for text, obs in zip(alphabet, observations):
                nxt = rec.observe(state, obs)
                assert not nxt.approximate
                if not nxt.rejected:
                    go(nxt, seq + [text])

    go(rec.initial(), [])
    return out


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(unit_chains())
def test_derived_lexicon_with_unit_chains_accepts_exactly_the_linearizations(d):
    """For every task of a random recursive domain with unit chains, the sequences of at most four actions
    the derived lexicon accepts as that task are exactly its linearizations (the `linearizations`
    reference). Four, not five: these lexicons read a T0 both from the left and the right, and enumerating
    every sequence through the recognizer costs about ten times more per action (CHAIN's lost A0 A0 A1 A0
    has four); length five was checked outside the suite on 150 draws of this shape and 200 of the general
    property's."""
    result = derive(d, goals=d.methods_by_task)
    assume(not result.diagnostics)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    tasks = [t.name for t in d.tasks]
    got = accepted_as_each(rec, [f"{o}()" for o in OPS[:2]], 4, tasks)
    for task in tasks:
        assert got[task] == linearizations(d, task, (), 4), task


# ------------------------------------------------------------------------------- variables named like objects

ARGS = ("v", "w", "o1", "o2")        # o1, o2 are objects: a variable when the method declares it, else constant
THING = (Param("x", "thing"),)


def _ir_domain(methods, tasks, objects=("o1", "o2")):
    return Domain("named", types=(TypeDecl("thing"),), objects=tuple(ObjectDecl(o, "thing") for o in objects),
                  operators=(Operator("A0", THING), Operator("A1", THING)), tasks=tuple(tasks),
                  methods=tuple(methods))


def test_a_method_variable_named_like_an_object_stays_a_variable():
    """Hiking's methods have variables ``?car1``, ``?car2`` and its problems objects ``car1``, ``car2``: the
    derived lexicon read them as the objects, so a trip by any other car (car3) was rejected at its first step.
    A method's variables are variables whatever their names; a name it does not declare is a constant."""
    tasks = [TaskDecl("trip", THING), TaskDecl("tour", THING)]
    methods = [
        # task argument named o1, extra variable named o2 (not bound by the task), constant o1 nowhere
        Method("m_trip", "trip", ("o1",), (Param("o1", "thing"), Param("o2", "thing")), (),
               (Subtask("a", "A0", ("o1",)), Subtask("b", "A1", ("o2",)), Subtask("c", "A0", ("o1",))),
               (("a", "b"), ("b", "c"))),
        # o2 undeclared: the object o2
        Method("m_tour", "tour", ("v",), (Param("v", "thing"),), (),
               (Subtask("a", "A1", ("v",)), Subtask("b", "A1", ("o2",))), (("a", "b"),)),
    ]
    d = _ir_domain(methods, tasks, ("o1", "o2", "o3"))
    result = derive(d)
    assert result.diagnostics == ()
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    reports = rec.run(["A0(o3)", "A1(o1)", "A0(o3)"])
    assert not any(r.rejected for r in reports)
    assert "trip(o3)" in {c.task for c in reports[-1].completed}
    alphabet = ground_actions(d)
    for task in ("trip", "tour"):
        for o in ("o1", "o3"):
            assert accepted(rec, alphabet, 3, f"{task}({o})") == linearizations(d, task, (o,), 3)


@st.composite
def named_like_objects(draw):
    """One-parameter tasks whose methods name their variables — the task's and extra ones — from `ARGS`, some
    of them names of objects; subtask arguments from the method's variables and the objects (an object's name
    the method does not declare is that object). T0 may use T1."""
    tasks = [TaskDecl("T0", THING), TaskDecl("T1", THING)]
    methods = []
    for task, pool in (("T1", ["A0", "A1"]), ("T0", ["A0", "A1", "T1"])):
        for k in range(draw(st.integers(1, 2))):
            own = draw(st.sampled_from(ARGS))
            extra = draw(st.lists(st.sampled_from([a for a in ARGS if a != own]), max_size=1))
            params = tuple(Param(v, "thing") for v in (own, *extra))
            names = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=3))
            args = [own] + [draw(st.sampled_from([own, *extra, "o1", "o2"])) for _ in names[1:]]
            labels = [f"s{n}" for n in range(len(names))]
            pairs = [(labels[a], labels[b]) for a in range(len(names)) for b in range(a + 1, len(names))]
            order = tuple(p for p in pairs if draw(st.booleans()))
            methods.append(Method(f"{task}_{k}", task, (own,), params, (),
                                  tuple(Subtask(l, n, (a,)) for l, n, a in zip(labels, names, args)), order))
    return _ir_domain(methods, tasks)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(named_like_objects())
def test_derived_lexicon_with_variables_named_like_objects_accepts_exactly_the_linearizations(d):
    """The round trip of `test_derived_lexicon_accepts_exactly_the_linearizations` with parameters: a
    method's variables may have objects' names (the HDDL domains' ``?car1`` beside the object ``car1``) and a
    subtask may name an object the method does not declare (a constant)."""
    result = derive(d, goals=d.methods_by_task)
    assume(not result.diagnostics)
    rec = Recognizer(d, result.recognition, beam=BIG_BEAM)
    alphabet = ground_actions(d)
    for task in ("T0", "T1"):
        for o in ("o1", "o2"):
            assert accepted(rec, alphabet, 3, f"{task}({o})") == linearizations(d, task, (o,), 3)


# ------------------------------------------------------------------------------------------------------ goals

MUTUAL = """
domain mutual
types thing
objects o: thing
operator MOVE(x: thing)
operator LOAD(x: thing)
task at(x: thing)
task inside(x: thing)
method by_load = at(x): i: inside(x), m: MOVE(x)
method done = at(x): m: MOVE(x)
method load = inside(x): a: at(x), l: LOAD(x)
"""


def test_the_goals_are_the_tasks_the_initial_network_asks_for():
    """``at`` and ``inside`` lead to each other, so both are the top of the hierarchy (one source component).
    Without a problem both are goals; with an initial network asking for ``at``, only ``at`` is — the
    asked-for task's sub-task no longer outranks it (Logistics' ACHIEVE_AT ↔ ACHIEVE_IN0)."""
    d = dsl.loads(MUTUAL, path="mutual.mg")
    assert derive(d).recognition.goals == ("at", "inside")
    asked = dsl.loads(MUTUAL + "init tasks t: at(o)\n", path="mutual.mg")
    assert derive(asked).recognition.goals == ("at",)
    rec = Recognizer(asked, derive(asked).recognition, beam=BIG_BEAM)
    state = rec.initial()
    for i, action in enumerate(["MOVE(o)", "LOAD(o)", "MOVE(o)"]):
        state = rec.observe(state, rec.parse(action, i))
    report = rec.report(state)
    assert {c.task for c in report.completed if c.goal} == {"at(o)"}
    assert all(not c.goal for c in report.completed if c.task.startswith("inside"))
