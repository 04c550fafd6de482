"""Lifted unification (`dsl.htn.ground.unify`) agrees with brute-force enumeration of typed bindings."""
from __future__ import annotations

import itertools

from hypothesis import given, settings, strategies as st

from dsl.htn.ground import Typing, unify
from dsl.htn.state import State
from dsl.ir import Atom, Domain, ObjectDecl, TypeDecl

DOMAIN = Domain("u", types=(TypeDecl("thing"), TypeDecl("block", "thing"), TypeDecl("ball", "thing")),
                objects=(ObjectDecl("a", "block"), ObjectDecl("b", "block"), ObjectDecl("c", "ball"),
                         ObjectDecl("d", "thing")))
OBJECTS = ("a", "b", "c", "d")
TERMS = ("x", "y", "z", "a", "c")
PREDICATES = {"p": 1, "q": 2, "r": 2, "h": 0}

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


@settings(max_examples=300, deadline=None)
@given(st.sets(atoms, max_size=14), st.lists(literals, max_size=4),
       st.fixed_dictionaries({"x": st.sampled_from(("thing", "block", "ball"))},
                             optional={"y": st.sampled_from(("thing", "block")), "z": st.just("thing")}),
       st.one_of(st.just({}), st.sampled_from(OBJECTS).map(lambda o: {"x": o})))
def test_unify_equals_brute_force(facts, lits, var_types, binding):
    if "x" in binding and binding["x"] not in DOMAIN.objects_of_type(var_types["x"]):
        binding = {}
    state = State.from_atoms(facts)
    lits = tuple(l for l in lits if all(a in var_types or a in OBJECTS for a in l.args))
    got = list(unify(state, Typing(DOMAIN), lits, var_types, binding))
    want = brute_force(state, lits, var_types, binding)
    assert sorted(map(sorted, (g.items() for g in got))) == sorted(map(sorted, (w.items() for w in want)))
    assert len(got) == len({tuple(sorted(g.items())) for g in got})     # no binding twice
