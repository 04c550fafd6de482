"""Random domains, lexicons and streams for the recognition property tests (`test_recognize_exact`,
`test_recognize_step`, `test_recognize_analysis`, `test_recognize_first`): hand-written lexicons without
recursion, lexicons derived from random partially ordered methods, lexicons with parameters left open,
recursive lexicons, and random interleavings of actions over two or three objects."""
from __future__ import annotations

import networkx as nx
from hypothesis import strategies as st

from dsl.core.category import Atomic, Functor, SetFunctor
from dsl.core.ir import Domain, Method, ObjectDecl, Operator, Param, RecEntry, Recognition, Subtask, TaskDecl, TypeDecl
from dsl.recognize import derive_recognition

OBJECTS = ("o1", "o2", "o3")
ACTIONS = ("a", "b", "c", "d")
X = (Param("x", "object"),)


def domain_of(entries, goals, objects, methods=(), tasks=()):
    """A domain over one kind of object with the operators `ACTIONS` (one parameter), a recognition lexicon of
    `entries` and `goals` (none without entries), and `methods` of `tasks`."""
    return Domain("exact", types=(TypeDecl("object"),), objects=tuple(ObjectDecl(o, "object") for o in objects),
                  operators=tuple(Operator(a, X) for a in ACTIONS), tasks=tuple(tasks), methods=tuple(methods),
                  recognition=Recognition(tuple(entries), tuple(goals)) if entries else None)


# ---------------------------------------------------------------------------------------- hand-written

NAMES = ("A", "B", "C", "D")        # an entry's arguments come before its result in this order: no recursion


def _lexicon(draw, actions, atom):
    """A random recognition lexicon over `actions` and the domain it makes: each entry's category has a result
    of `NAMES` and arguments of the names before it (no recursion), each atom made by ``atom(name)``."""
    entries = []
    for action in actions:
        for _ in range(draw(st.integers(1, 2))):
            top = draw(st.integers(0, len(NAMES) - 1))
            below = NAMES[:top]
            cat = atom(NAMES[top])
            if below:
                def layer():
                    return tuple(atom(n) for n in draw(st.lists(st.sampled_from(below), min_size=1, max_size=2)))
                right = [layer() for _ in range(draw(st.integers(0, 1)))]
                left = [layer() for _ in range(draw(st.integers(0, 2)))]
                for direction, group in (("/", list(reversed(right))), ("\\", list(reversed(left)))):
                    for members in group:
                        cat = Functor(cat, direction, members[0]) if len(members) == 1 else \
                            SetFunctor(cat, direction, members)
            entries.append(RecEntry(action, cat, X))
    entries = tuple(dict.fromkeys(entries))
    results = sorted({_result(e.category) for e in entries})
    goals = draw(st.lists(st.sampled_from(results), min_size=1, max_size=2, unique=True))
    objects = OBJECTS[: draw(st.integers(2, 3))]
    return domain_of(entries, goals, objects), objects


def _result(c):
    while not isinstance(c, Atomic):
        c = c.result
    return c.name


@st.composite
def hand_written(draw):
    return _lexicon(draw, ACTIONS, lambda name: Atomic(name, (), ("x",)))


# ---------------------------------------------------------------------------------------- methods

@st.composite
def partial_orders(draw, labels):
    """A random strict partial order on `labels` (a random DAG along a random permutation, closed)."""
    perm = draw(st.permutations(labels))
    pairs = [(perm[i], perm[j]) for i in range(len(perm)) for j in range(i + 1, len(perm)) if draw(st.booleans())]
    g = nx.DiGraph(pairs)
    g.add_nodes_from(labels)
    return tuple(sorted(nx.transitive_reduction(g).edges()))


@st.composite
def method_domains(draw):
    """Two goals T1, T2 (and maybe a compound subtask S of T1) over shared actions, random partial orders; a
    method's variable may have an object's name (``o1``: still a variable, as the HDDL domains' ``?car1``)."""
    methods, tasks = [], [TaskDecl("T1", X), TaskDecl("T2", X)]
    compound = draw(st.booleans())

    def var():
        v = draw(st.sampled_from(("x", "o1")))
        return (v,), (Param(v, "object"),)

    if compound:
        tasks.append(TaskDecl("S", X))
        steps = draw(st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=2))
        labels = tuple(f"s{i}" for i in range(len(steps)))
        args, params = var()
        methods.append(Method("m_s", "S", args, params, (), tuple(Subtask(l, t, args) for l, t in zip(labels, steps)),
                              draw(partial_orders(labels))))
    for task in ("T1", "T2"):
        for k in range(draw(st.integers(1, 2))):
            steps = draw(st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=3))
            if task == "T1" and compound and k == 0:
                steps = steps + ["S"]
            labels = tuple(f"t{i}" for i in range(len(steps)))
            args, params = var()
            methods.append(Method(f"m_{task}_{k}", task, args, params, (),
                                  tuple(Subtask(l, t, args) for l, t in zip(labels, steps)),
                                  draw(partial_orders(labels))))
    objects = OBJECTS[: draw(st.integers(2, 3))]
    return domain_of((), (), objects, methods, tasks), objects


@st.composite
def streams(draw, objects, longest: int = 6):
    """Random interleavings of actions on the objects (prefixes of instances and strays alike)."""
    return [f"{draw(st.sampled_from(ACTIONS))}({draw(st.sampled_from(objects))})"
            for _ in range(draw(st.integers(1, longest)))]


# ---------------------------------------------------------------------------------------- open parameters

ARITY = {"A": 1, "B": 2, "C": 1, "D": 2}
PARAMS = {1: (("x",), ("y",)), 2: (("x", "y"), ("y", "x"), ("x", "x"))}


@st.composite
def open_hand_written(draw):
    """Lexicons whose categories carry a parameter `y` the observed action does not bind (``a(x) : B(x, y)``):
    it stays open until a later category fixes it, or for good."""
    return _lexicon(draw, ACTIONS[:3], lambda name: Atomic(name, (), draw(st.sampled_from(PARAMS[ARITY[name]]))))


XY = (Param("x", "object"), Param("y", "object"))
OPEN_STEPS = (("a", ("x",)), ("b", ("x",)), ("c", ("y",)), ("e", ("x", "y")), ("e", ("y", "x")), ("S", ("y",)))


@st.composite
def open_method_domains(draw):
    """Methods with a variable `y` of the method, not of its task, that some subtasks take: anchored on an
    action without it, the derived category leaves `y` open (``a(x) : T1(x) \\ …`` or an intermediate part)."""
    tasks = [TaskDecl("T1", X), TaskDecl("T2", XY), TaskDecl("S", X)]
    methods = [Method("m_s", "S", ("x",), X, (), (Subtask("s0", draw(st.sampled_from(("a", "b"))), ("x",)),), ())]
    for task, args in (("T1", ("x",)), ("T2", ("x", "y"))):
        for k in range(draw(st.integers(1, 2))):
            steps = draw(st.lists(st.sampled_from(OPEN_STEPS), min_size=1, max_size=3))
            labels = tuple(f"t{i}" for i in range(len(steps)))
            methods.append(Method(f"m_{task}_{k}", task, args, XY, (),
                                  tuple(Subtask(l, t, a) for l, (t, a) in zip(labels, steps)),
                                  draw(partial_orders(labels))))
    objects = OBJECTS[: draw(st.integers(2, 3))]
    d = Domain("open", types=(TypeDecl("object"),), objects=tuple(ObjectDecl(o, "object") for o in objects),
               operators=tuple(Operator(a, X) for a in ACTIONS[:3]) + (Operator("e", XY),), tasks=tuple(tasks),
               methods=tuple(methods))
    return d, objects


@st.composite
def open_streams(draw, objects):
    acts = [f"{a}({draw(st.sampled_from(objects))})" for a in ACTIONS[:3]]
    pairs = [f"e({x}, {y})" for x in objects for y in objects]
    return [draw(st.sampled_from(acts + pairs)) for _ in range(draw(st.integers(1, 5)))]


def draw_case(data) -> tuple:
    """(domain, recognition lexicon or None, actions): a random hand-written, derived, open-parameter or
    derived open-parameter lexicon, and a random stream over its objects."""
    kind = data.draw(st.sampled_from(("hand-written", "derived", "open", "open derived")))
    if kind == "hand-written":
        domain, objects = data.draw(hand_written())
        actions = data.draw(streams(objects, 8))
    elif kind == "derived":
        domain, objects = data.draw(method_domains())
        actions = data.draw(streams(objects, 8))
    elif kind == "open":
        domain, objects = data.draw(open_hand_written())
        actions = data.draw(streams(objects[:2], 6))
    else:
        domain, objects = data.draw(open_method_domains())
        actions = data.draw(open_streams(objects[:2]))
    return domain, derive_recognition(domain) if kind.endswith("derived") else None, actions


# ---------------------------------------------------------------------------------------- recursion

@st.composite
def recursive_lexicons(draw):
    """Random lexicons (one parameter, results of `NAMES`) whose arguments may name any category some entry
    produces: self and mutual recursion, unary chains (``A\\A``, ``A\\B`` with ``B\\A``) included."""
    tops = [(a, draw(st.sampled_from(NAMES))) for a in ACTIONS for _ in range(draw(st.integers(1, 2)))]
    made = sorted({t for _, t in tops})
    entries = []
    for action, top in tops:
        cat = Atomic(top, (), ("x",))
        if draw(st.integers(0, 3)) == 0:
            cat = Functor(cat, "/", Atomic(draw(st.sampled_from(made)), (), ("x",)))
        for _ in range(draw(st.integers(0, 2))):
            members = tuple(Atomic(n, (), ("x",)) for n in draw(st.lists(st.sampled_from(made), min_size=1, max_size=2)))
            cat = Functor(cat, "\\", members[0]) if len(members) == 1 else SetFunctor(cat, "\\", members)
        entries.append(RecEntry(action, cat, X))
    entries = tuple(dict.fromkeys(entries))
    goals = draw(st.lists(st.sampled_from(made), min_size=1, max_size=2, unique=True))
    objects = ("o1", "o2")[: draw(st.integers(1, 2))]
    return domain_of(entries, goals, objects), objects


def draw_any_case(data) -> tuple:
    """(domain, recognition lexicon or None, actions): half the time a recursive lexicon (`recursive_lexicons`:
    unary cycles, so unfinished tables) with a stream over some of its objects, else `draw_case`."""
    if data.draw(st.booleans()):
        domain, objects = data.draw(recursive_lexicons())
        return domain, None, data.draw(streams(objects[: data.draw(st.integers(1, len(objects)))], 8))
    return draw_case(data)
