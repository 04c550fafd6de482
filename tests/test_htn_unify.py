"""Lifted unification (`dsl.htn.ground.unify`) agrees with brute-force enumeration of typed bindings, and the
search's join (`run_join`, which filters some scans by set algebra instead of testing each candidate) yields
the same bindings in the same order."""
from __future__ import annotations

import itertools

from hypothesis import given, settings, strategies as st

from dsl.htn.ground import Typing, run_join, unify
from dsl.htn.state import State
from dsl.core.ir import Atom, Domain, ObjectDecl, TypeDecl

DOMAIN = Domain("u", types=(TypeDecl("thing"), TypeDecl("block", "thing"), TypeDecl("ball", "thing")),
                objects=(ObjectDecl("a", "block"), ObjectDecl("b", "block"), ObjectDecl("c", "ball"),
                         ObjectDecl("d", "thing")))
OBJECTS = ("a", "b", "c", "d")
TERMS = ("x", "y", "z", "a", "c")
PREDICATES = {"p": 1, "s": 1, "t": 1, "q": 2, "r": 2, "h": 0}

atoms = st.sampled_from(sorted(PREDICATES)).flatmap(
    lambda p: st.tuples(st.just(p), st.tuples(*[st.sampled_from(OBJECTS)] * PREDICATES[p])))
literals = st.sampled_from(sorted(PREDICATES)).flatmap(
    lambda p: st.builds(Atom, st.just(p), st.tuples(*[st.sampled_from(TERMS)] * PREDICATES[p]), st.booleans()))


def brute_force(state, literals, var_types, binding):
    free = [v for v in var_types if v not in binding]
    out = []
    for values in itertools.product(*[DOMAIN.objects_of_type(var_types[v]) for v in free]):
        b = dict(binding, **dict(zip(free, values)))
        if all(state.holds(l.predicate, tuple(b.get(a, a) for a in l.args)) != l.negated for l in literals):
            out.append(b)
    return out


@settings(max_examples=500, deadline=None)
@given(st.sets(atoms, max_size=16), st.lists(literals, max_size=4),
       st.fixed_dictionaries({"x": st.sampled_from(("thing", "block", "ball"))},
                             optional={"y": st.sampled_from(("thing", "block")), "z": st.just("thing")}),
       st.one_of(st.just({}), st.sampled_from(OBJECTS).map(lambda o: {"x": o})))
def test_unify_equals_brute_force(facts, lits, var_types, binding):
    if "x" in binding and binding["x"] not in DOMAIN.objects_of_type(var_types["x"]):
        binding = {}
    state = State.from_atoms(facts)
    lits = tuple(l for l in lits if all(a in var_types or a in OBJECTS for a in l.args))
    typing = Typing(DOMAIN)
    got = list(unify(state, typing, lits, var_types, binding))
    want = brute_force(state, lits, var_types, binding)
    steps = typing.join_plan(lits, var_types, frozenset(binding))
    assert list(run_join(steps, 0, state, typing, dict(binding))) == got
    assert sorted(map(sorted, (g.items() for g in got))) == sorted(map(sorted, (w.items() for w in want)))
    assert len(got) == len({tuple(sorted(g.items())) for g in got})     # no binding twice


def test_scan_filtered_by_set_algebra():
    """``p(x), s(x), not t(x)``: the scan of p is filtered by s and t at once; the order is the sorted one."""
    state = State.from_atoms([("p", (o,)) for o in OBJECTS] + [("s", ("a",)), ("s", ("b",)), ("s", ("d",)),
                                                               ("t", ("b",))])
    typing = Typing(DOMAIN)
    lits = (Atom("p", ("x",)), Atom("s", ("x",)), Atom("t", ("x",), True))
    steps = typing.join_plan(lits, {"x": "thing"}, frozenset())
    assert steps[0][-1] == (("s",), ("t",))          # compiled as a filter
    assert list(run_join(steps, 0, state, typing, {})) == [{"x": "a"}, {"x": "d"}]
    assert list(run_join(steps, 0, state, typing, {})) == list(unify(state, typing, lits, {"x": "thing"}, {}))
