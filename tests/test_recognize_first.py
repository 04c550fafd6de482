"""The actions that can begin a category (`dsl.recognize.first.FirstActions`, docs/recognition.md "Reports"): the
least fixpoint over the categories up to the names of their variables, against a plain Kleene iteration written
here (every reachable category recomputed from the last round's sets until no set changes), on random recursive
lexicons with one and two parameters, hand-written, derived and open-parameter lexicons; and the worked case
the top-down computation with a cut cycle got wrong (a recursion that swaps its category's arguments)."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dsl
from dsl.core.category import Atomic, Functor, SetFunctor
from dsl.core.ir import Domain, ObjectDecl, Operator, Param, RecEntry, Recognition, TypeDecl
from dsl.recognize import Recognizer, derive_recognition
from dsl.recognize.first import action_atom, unbound
from dsl.recognize.lexicon import lemma, substitute, unify
from recognize_strategies import (ACTIONS, NAMES, hand_written, method_domains, open_hand_written,
                                  open_method_domains, recursive_lexicons)


def plain_first(makers, constants, cat: Atomic) -> frozenset:
    """`FirstActions.of` by Kleene iteration: the categories reachable from `cat` (lemmas), then rounds in which
    every one's set is rebuilt from the sets of the round before, from empty sets, until a round changes none."""
    def general(a):
        names: dict[str, str] = {}
        return lemma(a, constants, names), {v: k for k, v in names.items()}

    def back(found, names):
        return {Atomic(a.name, a.features, tuple(names.get(p, p) for p in a.params))
                if type(a) is not str and a.params else a for a in found}

    def steps(c):
        """(own first actions, [(member's lemma, its renaming back)]) of the entries that can make `c`."""
        own, members = set(), []
        for e in makers.get(c.name, ()):
            s = unify(e.result, c, {}, constants)
            if s is None:
                continue
            if not e.left:
                own.add(unbound(constants, action_atom(e, s)))
            else:
                members.extend(general(substitute(m, s)) for m in e.left[-1])
        return own, members

    top, names = general(cat)
    graph, todo = {}, [top]
    while todo:
        c = todo.pop()
        if c not in graph:
            graph[c] = steps(c)
            todo.extend(m for m, _ in graph[c][1])
    sets = {c: frozenset() for c in graph}
    while True:
        again = {c: frozenset(own | {unbound(constants, a) for m, b in members for a in back(sets[m], b)})
                 for c, (own, members) in graph.items()}
        if again == sets:
            return frozenset(back(sets[top], names))
        sets = again


XY = (Param("x", "object"), Param("y", "object"))
PATTERNS = (("x", "y"), ("y", "x"), ("x", "x"), ("y", "y"))


@st.composite
def recursive_pairs(draw):
    """Random recursive lexicons over two parameters: every category has two, in a random pattern of the entry's
    two (swapped, repeated), so a recursion may move a category's arguments (``S(x, y) \\ S(y, x)``)."""
    def atom(name):
        return Atomic(name, (), draw(st.sampled_from(PATTERNS)))

    tops = [(a, draw(st.sampled_from(NAMES))) for a in ACTIONS for _ in range(draw(st.integers(1, 2)))]
    made = sorted({t for _, t in tops})
    entries = []
    for action, top in tops:
        cat = atom(top)
        if draw(st.integers(0, 3)) == 0:
            cat = Functor(cat, "/", atom(draw(st.sampled_from(made))))
        for _ in range(draw(st.integers(0, 2))):
            members = tuple(atom(n) for n in draw(st.lists(st.sampled_from(made), min_size=1, max_size=2)))
            cat = Functor(cat, "\\", members[0]) if len(members) == 1 else SetFunctor(cat, "\\", members)
        entries.append(RecEntry(action, cat, XY))
    objects = ("o1", "o2")
    goals = draw(st.lists(st.sampled_from(made), min_size=1, max_size=2, unique=True))
    return Domain("pairs", types=(TypeDecl("object"),), objects=tuple(ObjectDecl(o, "object") for o in objects),
                  operators=tuple(Operator(a, XY) for a in ACTIONS),
                  recognition=Recognition(tuple(dict.fromkeys(entries)), tuple(goals))), objects


def _asked(rec: Recognizer, objects) -> list[Atomic]:
    """Categories to ask for: every name with fresh variables and with each object, and every entry's members."""
    out = []
    for e in rec.lexicon.entries:
        arity = len(e.result.params)
        out.append(Atomic(e.result.name, (), tuple(f"?v{i}" for i in range(arity))))
        out.extend(Atomic(e.result.name, (), (o,) + tuple(f"?v{i}" for i in range(1, arity))) for o in objects if arity)
        out.extend(m for layer in e.left + e.right for m in layer)
    return list(dict.fromkeys(out))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_first_actions_are_the_least_fixpoint(data):
    kind = data.draw(st.sampled_from(("recursive", "recursive pairs", "hand-written", "open", "derived",
                                      "open derived")))
    recognition = None
    if kind == "recursive":
        domain, objects = data.draw(recursive_lexicons())
    elif kind == "recursive pairs":
        domain, objects = data.draw(recursive_pairs())
    elif kind == "hand-written":
        domain, objects = data.draw(hand_written())
    elif kind == "open":
        domain, objects = data.draw(open_hand_written())
    else:
        domain, objects = data.draw(method_domains() if kind == "derived" else open_method_domains())
        recognition = derive_recognition(domain)
    try:
        rec = Recognizer(domain, recognition)
    except dsl.MgError:            # a lexicon the compiler refuses (E851 …): not what this test is about
        return
    analysis = rec.instances
    asked = _asked(rec, objects)
    for cat in asked:              # in order, so later ones find earlier ones' categories cached
        assert analysis.first(cat) == plain_first(analysis._makers, analysis.constants, cat), cat
    fresh = Recognizer(domain, recognition).instances
    for cat in reversed(asked):    # and the other way round, from an empty cache
        assert fresh.first(cat) == analysis.first(cat), cat


SWAP = """
domain swap
types object
objects p, q: object
operator a(x: object, y: object)
operator c(x: object, y: object)
operator h(x: object)
operator g(x: object, y: object)
recognize
  a(x, y) : S(x, y)
  c(x, y) : S(x, y) \\ S(y, x)
  h(x) : H(x)
  g(x, y) : (G(x, y) \\ H(x)) \\ S(x, y)
  goals G
"""


def test_a_recursion_that_swaps_arguments_begins_both_ways():
    """S(x, y) is a(x, y), or an S(y, x) and then c(x, y): so S(?u, ?v) may begin with a(?u, ?v) or a(?v, ?u).
    Computed top-down with the category on the path cut off, the inner S(?v, ?u) — the same category up to the
    names of its variables — gave nothing, and a(?v, ?u) was lost. With an object the cut came later (S(p, ?v)
    asks for S(?v, p), a category of its own), so the recognizer saw both there."""
    rec = Recognizer(dsl.loads(SWAP))
    u, v = "?u", "?v"
    made = ("S",)                   # the category the entry of the action makes (`first.action_atom`)
    assert rec.instances.first(Atomic("S", (), (u, v))) == {Atomic("a", made, (u, v)), Atomic("a", made, (v, u))}
    assert rec.instances.first(Atomic("S", (), ("p", v))) == {Atomic("a", made, ("p", v)), Atomic("a", made, (v, "p"))}
    reports = rec.run(["h(p)", "a(q, p)", "c(p, q)", "g(p, q)"])
    assert not any(r.rejected for r in reports)
    assert [c.task for c in reports[-1].completed] == ["G(p, q)"] and not reports[-1].pending
