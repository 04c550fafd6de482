"""Planner and recognizer: the two readings of one domain (seed 000, Section V), both ways, up to a length
bound — every plan the planner produces for a task is recognized as that task complete (with the lexicon
derived from the methods), and every action sequence recognized so is a linearization of some decomposition."""
from __future__ import annotations

from itertools import product

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import dsl
import grammars
from dsl.htn import enumerate_plans, task_network
from dsl.core.ir import Atom, Domain, Method, ObjectDecl, Operator, Param, Subtask, TaskDecl, TypeDecl
from dsl.core.network import TaskInstance
from dsl.recognize import Recognizer, derive
from recognize_support import accepted, linearizations

BIG_BEAM = 1_000_000
MAX_LEN = 5
SHIPPED = [p for p in grammars.shipped_grammars() if dsl.load(p).methods]


def recognized_as(rec, actions):
    state = rec.initial()
    for a in actions:
        state = rec.observe(state, rec.parse(a))
    return rec.complete_as(state)


def instances(d, task, limit=3):
    return list(product(*(d.objects_of_type(p.type) for p in task.params)))[:limit]


def test_there_are_shipped_domains_with_methods():
    assert {p.name for p in SHIPPED} >= {"pick_up.mg"}


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_round_trip_every_task_of_every_shipped_domain(path):
    d = dsl.load(path)
    derivation = derive(d, goals=d.methods_by_task)     # every task a goal: each task's language on its own
    assert derivation.diagnostics == ()
    rec = Recognizer(d, derivation.recognition, beam=BIG_BEAM)
    # every category's parameters are its action's: a root's objects are its task's
    assert all(set(a.params) <= set(e.params) for e in rec.lexicon.entries
               for a in (e.result,) + tuple(m for layer in e.left + e.right for m in layer))
    checked_plans = 0
    for task in d.tasks:
        for args in instances(d, task):
            term = str(TaskInstance(task.name, args))
            expected = linearizations(d, task.name, args, MAX_LEN)
            # planner → recognizer
            net = task_network(d, [TaskInstance(task.name, args)])
            for plan in enumerate_plans(d, net, 200, max_length=MAX_LEN):
                seq = tuple(str(a) for a in plan.actions)
                assert seq in expected
                assert term in recognized_as(rec, seq), seq
                checked_plans += 1
            # recognizer → decompositions: over the actions on the task's own objects (a sequence touching
            # another object cannot be one root on these arguments, the lexicon being factored)
            alphabet = [f"{op.name}({', '.join(a)})" for op in d.operators
                        for a in product(*(d.objects_of_type(p.type) for p in op.params)) if set(a) <= set(args)]
            assert accepted(rec, alphabet, MAX_LEN, term) == expected
    assert checked_plans > 0


# ----------------------------------------------------------------------------------------------- hypothesis

OPS = ("A0", "A1", "A2")


@st.composite
def small_domains(draw):
    """Small HTN domains with one object type, one-parameter operators and tasks, acyclic task hierarchy."""
    n_tasks = draw(st.integers(1, 3))
    methods = []
    o = (Param("o", "thing"),)
    for i in range(n_tasks):
        for k in range(draw(st.integers(1, 2))):
            pool = list(OPS) + [f"T{j}" for j in range(i + 1, n_tasks)]
            names = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=3))
            labels = [f"s{n}" for n in range(len(names))]
            pairs = [(labels[a], labels[b]) for a in range(len(names)) for b in range(a + 1, len(names))]
            order = tuple(p for p in pairs if draw(st.booleans()))
            subtasks = tuple(Subtask(l, n, ("o",)) for l, n in zip(labels, names))
            methods.append(Method(f"T{i}_{k}", f"T{i}", ("o",), o, (), subtasks, order))
    ops = tuple(Operator(name, o, add=(Atom(f"did_{name}", ("o",)),)) for name in OPS)
    return Domain("gen", types=(TypeDecl("thing"),), objects=(ObjectDecl("x", "thing"), ObjectDecl("y", "thing")),
                  operators=ops, tasks=tuple(TaskDecl(f"T{i}", o) for i in range(n_tasks)), methods=tuple(methods))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_domains())
def test_round_trip_on_generated_domains(d):
    derivation = derive(d, goals=d.methods_by_task)
    assume(not derivation.diagnostics)
    rec = Recognizer(d, derivation.recognition, beam=BIG_BEAM)
    for task in d.tasks:
        plans = {tuple(str(a) for a in p.actions)
                 for p in enumerate_plans(d, task_network(d, [TaskInstance(task.name, ("x",))]), 10_000,
                                          max_length=4)}
        expected = linearizations(d, task.name, ("x",), 4)
        assert plans == expected        # no preconditions: every linearization is a plan
        assert accepted(rec, [f"{op}(x)" for op in OPS], 4, f"{task.name}(x)") == expected
        for seq in plans:
            assert f"{task.name}(x)" in recognized_as(rec, seq)
