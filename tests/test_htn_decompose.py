"""Definition 5 (task decomposition) of seed 000, with DESIGN.md's erratum, on hand-made networks and as laws."""
from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import given, settings, strategies as st

from dsl.htn import decompose
from dsl.core.ir import Method, Param, Subtask
from dsl.core.network import TaskInstance, TaskNetwork

from htn_domains import method, network


def test_section_V_B_pickup_decomposition():
    """m_Pickup then m_Grasp on the seed's Goal: Move to, Search ≺ Reach out ≺ Close fingers ≺ Lift up."""
    m_pickup = method("m_pickup", "pick_up", "o", "o: object",
                      "move: GO_TO(o); look: SEARCH(o); grasp: grasp(o); lift: MOVE_HAND_UP(o)",
                      "move < grasp, look < grasp, grasp < lift")
    m_grasp = method("m_grasp", "grasp", "o", "o: object", "reach: MOVE_HAND_TO(o); close: CLOSE_FINGERS(o)",
                     "reach < close")
    tn = decompose(network("goal: pick_up(b)"), "goal", m_pickup, {"o": "b"})
    assert set(tn.labels) == {"goal.move", "goal.look", "goal.grasp", "goal.lift"}
    assert tn.alpha["goal.grasp"] == TaskInstance("grasp", ("b",))
    tn = decompose(tn, "goal.grasp", m_grasp, {"o": "b"})
    reach, close = "goal.grasp.reach", "goal.grasp.close"
    assert tn.order == {("goal.move", reach), ("goal.move", close), ("goal.look", reach), ("goal.look", close),
                        (reach, close), (reach, "goal.lift"), (close, "goal.lift")}
    assert not tn.precedes("goal.move", "goal.look") and not tn.precedes("goal.look", "goal.move")


def test_erratum_inherited_orderings_only_to_new_subtasks():
    """a ≺ t, b unrelated: the paper's T2 would add a ≺ b; the corrected form orders a only before t's subtasks."""
    tn = network("a: A()", "t: T()", "b: B()", "c: C()", order="a < t < c")
    m = method("m", "T", "", "", "x: X(); y: Y()", "x < y")
    out = decompose(tn, "t", m, {})
    assert out.order == {("a", "t.x"), ("a", "t.y"), ("t.x", "c"), ("t.y", "c"), ("t.x", "t.y")}
    assert not out.precedes("a", "b") and not out.precedes("b", "c")
    assert out.alpha["b"] == tn.alpha["b"] and out.alpha["c"] == tn.alpha["c"]


def test_unordered_subtasks_stay_unordered_and_binding_applies():
    m = method("m", "T", "o", "o: thing, z: thing", "x: X(o); y: Y(z, k)")
    out = decompose(network("t: T(obj)"), "t", m, {"o": "obj", "z": "z1"})
    assert out.order == frozenset()
    assert out.alpha["t.x"] == TaskInstance("X", ("obj",)) and out.alpha["t.y"] == TaskInstance("Y", ("z1", "k"))


def test_empty_method_keeps_the_order_through_the_removed_task():
    out = decompose(network("a: A()", "t: T()", "c: C()", order="a < t < c"), "t", method("m", "T", "", "", ""), {})
    assert out.labels == ("a", "c") and out.order == {("a", "c")}


def test_fresh_labels_do_not_clash_and_input_is_unchanged():
    tn = network("t: T()", "t.x: X()")
    before = (tn.labels, dict(tn.alpha), tn.order)
    out = decompose(tn, "t", method("m", "T", "", "", "x: X()"), {})
    assert set(out.labels) == {"t.x", "t.x#2"}
    assert (tn.labels, dict(tn.alpha), tn.order) == before
    with pytest.raises(ValueError):
        decompose(tn, "nope", method("m", "T", "", "", "x: X()"), {})


# ------------------------------------------------------------------------------------------ laws


@st.composite
def dags(draw, prefix: str, min_size: int = 1, max_size: int = 6):
    """A random acyclic order on `n` labels: pairs (i, j) with i < j in a random permutation."""
    n = draw(st.integers(min_size, max_size))
    labels = [f"{prefix}{i}" for i in range(n)]
    perm = draw(st.permutations(labels))
    if n < 2:
        return labels, []
    pairs = draw(st.sets(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda p: p[0] < p[1]),
                         max_size=n * 2))
    return labels, [(perm[i], perm[j]) for i, j in pairs]


@settings(max_examples=150, deadline=None)
@given(dags("n"), dags("s", min_size=0, max_size=4), st.data())
def test_decompose_laws(net, sub, data):
    labels, order = net
    t = data.draw(st.sampled_from(labels))
    tn = TaskNetwork.build([(l, TaskInstance(l.upper())) for l in labels], order)
    sublabels, suborder = sub
    m = Method("m", tn.alpha[t].name, (), (),
               subtasks=tuple(Subtask(s, s.upper()) for s in sublabels), order=tuple(suborder))
    out = decompose(tn, t, m, {})
    graph = nx.DiGraph(list(out.order))
    graph.add_nodes_from(out.labels)
    assert nx.is_directed_acyclic_graph(graph)                      # acyclic in, acyclic out
    new = {f"{t}.{s}" for s in sublabels}
    old = set(labels) - {t}
    assert set(out.labels) == old | new
    closed_in, closed_out = tn.closure(), out.closure()
    # Nothing else changes: the order among the old tasks (on the closure) and their names.
    assert {p for p in closed_out if set(p) <= old} == {p for p in closed_in if set(p) <= old}
    assert all(out.alpha[l] == tn.alpha[l] for l in old)
    for n in new:
        for x in old:
            # predecessors/successors of t carry to every new subtask, and only those
            assert ((x, n) in closed_out) == ((x, t) in closed_in)
            assert ((n, x) in closed_out) == ((t, x) in closed_in)
    # direct inherited pairs are exactly the erratum's sets
    direct_in = {(a, b) for a, b in out.order if b in new and a in old}
    assert direct_in == {(a, n) for a, b in tn.order if b == t for n in new}
    # the method's own order, renamed
    assert {(a, b) for a, b in out.order if a in new and b in new} == {(f"{t}.{a}", f"{t}.{b}") for a, b in suborder}
