"""`enumerate_plans` finds exactly the plans of a brute-force search, on random non-recursive HTN domains.

The reference below explores every choice of Definition 5 / PFD (every unconstrained task, every method)
with no loop cutting and no reordering, and shares no code with `dsl.htn`; the planner's pruning (canonical
order of same-state decompositions, forced steps, loop keys) must not lose or invent a plan.
"""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings, strategies as st

from dsl.htn import enumerate_plans
from dsl.core.ir import Atom, Domain, Method, Operator, PredicateDecl, Subtask, TaskDecl
from dsl.core.network import TaskInstance, TaskNetwork

PROPS = ("p0", "p1", "p2")
OPS = ("o0", "o1", "o2")
MAX_LEN = 6


def literal():
    return st.builds(lambda p, n: Atom(p, (), n), st.sampled_from(PROPS), st.booleans())


def operator(name):
    return st.builds(lambda pre, add, dele: Operator(name, (), tuple(pre), tuple(add), tuple(dele)),
                     st.lists(literal(), max_size=2), st.lists(st.sampled_from(PROPS).map(Atom), max_size=2),
                     st.lists(st.sampled_from(PROPS).map(Atom), max_size=1))


@st.composite
def method(draw, name, task, callable_tasks):
    names = draw(st.lists(st.sampled_from(callable_tasks), max_size=3))
    subs = tuple(Subtask(f"s{i}", n) for i, n in enumerate(names))
    perm = draw(st.permutations(range(len(subs))))
    pairs = draw(st.sets(st.tuples(st.integers(0, 2), st.integers(0, 2)), max_size=3))
    order = tuple(sorted({(f"s{perm[i]}", f"s{perm[j]}") for i, j in pairs if i < j < len(subs)}))
    pre = tuple(draw(st.lists(literal(), max_size=1)))
    return Method(name, task, (), (), pre, subs, order)


@st.composite
def domains(draw):
    ops = tuple(draw(operator(n)) for n in OPS)
    # c1 calls only operators, c0 operators and c1: no recursion, so brute force terminates.
    m1 = [draw(method(f"c1_{i}", "c1", OPS)) for i in range(draw(st.integers(1, 2)))]
    m0 = [draw(method(f"c0_{i}", "c0", OPS + ("c1",))) for i in range(draw(st.integers(1, 2)))]
    init = tuple(Atom(p) for p in draw(st.sets(st.sampled_from(PROPS))))
    return Domain("random", predicates=tuple(PredicateDecl(p) for p in PROPS), init=init, operators=ops,
                  tasks=(TaskDecl("c0"), TaskDecl("c1")), methods=tuple(m0 + m1))


def brute_force(domain: Domain, tasks: list[str]) -> set[tuple[str, ...]]:
    ops = {o.name: o for o in domain.operators}
    out: set[tuple[str, ...]] = set()
    counter = [0]

    def holds(state, lits):
        return all((l.predicate in state) != l.negated for l in lits)

    def search(state: frozenset, net: dict, order: set, plan: tuple):
        if len(plan) + sum(1 for t in net.values() if t in ops) > MAX_LEN:
            return
        if not net:
            out.add(plan)
            return
        for t, name in net.items():
            if any(b == t for _, b in order):
                continue
            rest = {k: v for k, v in net.items() if k != t}
            if name in ops:
                op = ops[name]
                if holds(state, op.pre):
                    new = (state - {a.predicate for a in op.delete}) | {a.predicate for a in op.add}
                    search(new, rest, {p for p in order if t not in p}, plan + (name,))
                continue
            for m in domain.methods:
                if m.task != name or not holds(state, m.pre):
                    continue
                counter[0] += 1
                fresh = {s.label: f"n{counter[0]}_{s.label}" for s in m.subtasks}
                net2 = dict(rest, **{fresh[s.label]: s.task for s in m.subtasks})
                before = {a for a, b in order if b == t}
                after = {b for a, b in order if a == t}
                order2 = {p for p in order if t not in p}
                order2 |= {(fresh[a], fresh[b]) for a, b in m.order}
                order2 |= {(a, f) for a in before for f in fresh.values()}
                order2 |= {(f, b) for b in after for f in fresh.values()}
                if not fresh:
                    order2 |= {(a, b) for a in before for b in after}
                search(state, net2, order2, plan)

    tn = {f"t{i}": n for i, n in enumerate(tasks)}
    search(frozenset(a.predicate for a in domain.init), tn, set(), ())
    return out


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(domains(), st.sampled_from([["c0"], ["c0", "c1"], ["c1", "c1"]]), st.booleans())
def test_enumerate_plans_equals_brute_force(domain, tasks, ordered):
    labels = [(f"t{i}", TaskInstance(n)) for i, n in enumerate(tasks)]
    order = [(f"t{i}", f"t{i + 1}") for i in range(len(tasks) - 1)] if ordered else []
    network = TaskNetwork.build(labels, order)
    want = brute_force_ordered(domain, tasks, ordered)
    got = {tuple(a.name for a in p.actions) for p in enumerate_plans(domain, network, 10_000, max_length=MAX_LEN)}
    assert got == want


def brute_force_ordered(domain, tasks, ordered):
    if not ordered or len(tasks) == 1:
        return brute_force(domain, tasks)
    # Sequential top-level tasks: the same search with the top-level order given.
    ops = {o.name for o in domain.operators}
    assert ops  # the generic search below handles order through a wrapper method
    wrapper = Method("_top", "_top", (), (), (), tuple(Subtask(f"t{i}", n) for i, n in enumerate(tasks)),
                     tuple((f"t{i}", f"t{i + 1}") for i in range(len(tasks) - 1)))
    wrapped = Domain(domain.name, predicates=domain.predicates, init=domain.init, operators=domain.operators,
                     tasks=domain.tasks + (TaskDecl("_top"),), methods=domain.methods + (wrapper,))
    return brute_force(wrapped, ["_top"])
