"""One observation's step shared between explanations (docs/recognition.md, "Packing"): a group's changes
searched for once per (group key, order of its roots, choice) and replayed on every other group with that key
and order give exactly what searching each group gives — the same explanations, in the same order, with the
same weights — and a class is told from its parent and the move exactly as from the explanation built."""
from __future__ import annotations

import math
import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dsl.recognize import Recognizer
from dsl.recognize.classes import classes, move as told_move, weights as told_weights
from dsl.recognize.explain import build, Node, StepMemo
from dsl.recognize.pack import signature, signature_after
from recognize_strategies import draw_case
from recognize_support import DOMAIN, interleaved, LEXICONS


class _NoRecipes(dict):
    """A recipe store that keeps nothing: every group is searched."""

    def __setitem__(self, key, value) -> None:
        pass


class _SearchEveryGroup(StepMemo):
    __slots__ = ()

    def __init__(self, lasting=None) -> None:
        super().__init__()                          # the recognizer's lasting recipes are not used either
        self.recipes = _NoRecipes()


class _Checked(Recognizer):
    """Checks, for every extension, that its class told from the parent and the move is the class of the
    explanation built (`pack.signature_after`; a replayed placing's finished category is its recipe's, and
    `build` recomputes both from the roots when not given them); and that the step's classes as
    `classes.classes` tells them while the moves are found are those of telling each move apart in turn —
    the same classes in the same order, each with the same first parent and move, log weights and count."""

    def _packed(self, entries, choices, consts, limited, objects, approximate, log_p):
        reference: dict = {}
        for lw, n, parent, moves in self._steps(entries, choices, consts, [False]):
            for move in moves:
                key = signature_after(parent, move)
                assert key == signature(build(parent, move, log_p, self.lexicon.is_goal))
                lw_new = lw + move.delta(parent, log_p)
                if move.multiplicity != 1:
                    lw_new += math.log(move.multiplicity)
                c = reference.setdefault(key, [parent, move, [], 0])
                c[2].append(lw_new)
                c[3] += n * move.multiplicity
        admitted, memo = self._sharing(choices)
        told = classes(entries, choices, admitted, memo, consts, self._weigh, self._inert, True, log_p, [False])

        def shown(key, parent, move, lws, count):
            return key, id(parent), move.gi, move.multiplicity, move.placing.key, lws, count
        assert [shown((c[6], c[7]), c[0], told_move(c), told_weights(c), c[5]) for c in told.values()] == \
            [shown(k, *c) for k, c in reference.items()]
        return super()._packed(entries, choices, consts, limited, objects, approximate, log_p)


def _shape(root) -> tuple:
    """Everything of a root: kind, category, indices, awaited layers, and its tree."""
    if type(root) is Node:
        return (0, root.category, root.lo, root.hi, root.anchor, root.action, tuple(map(_shape, root.children)))
    return (1, root.result, root.layers, root.bound, root.layer_hi, root.lo, root.hi, root.anchor, root.action,
            tuple(map(_shape, root.children)))


def _explanations(state) -> list:
    """Every kept class in order: its weight and count, and its representative's groups and finished roots."""
    out = []
    for c in state.components:
        for (lw, e), n in zip(c.explanations, c.counts or (1,) * len(c.explanations)):
            out.append((lw, n, e.kinds, e.done_key, tuple(tuple(map(_shape, g.roots)) for g in e.groups),
                        tuple(map(_shape, e.finished))))
    return out


def same_when_replayed(domain, recognition, actions, beam: int = 1_000_000) -> None:
    fast = _Checked(domain, recognition, beam=beam)
    slow = Recognizer(domain, recognition, beam=beam)
    slow.step_memo = _SearchEveryGroup
    a, b = fast.initial(), slow.initial()
    for i, text in enumerate(actions):
        a, b = fast.observe(a, fast.parse(text, i)), slow.observe(b, slow.parse(text, i))
        assert _explanations(a) == _explanations(b), actions[: i + 1]
        assert fast.report(a).to_json() == slow.report(b).to_json(), actions[: i + 1]


def test_the_seed_streams_are_the_same_replayed():
    """The lexicon derived from all three methods of grammars/pick_up.mg keeps many classes with groups of the
    same key (dangling GO_TOs): replayed, and with a beam that cuts, the step is the same."""
    domain, lexicon = LEXICONS["derived, all methods"]
    for seed in range(3):
        actions = interleaved(random.Random(seed), ("block1", "block2", "block3"), 3)
        same_when_replayed(domain, lexicon, actions)
        same_when_replayed(domain, lexicon, actions, beam=4)
    same_when_replayed(DOMAIN, None, interleaved(random.Random(7), ("block1", "block2"), 2))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_replayed_changes_are_the_searched_ones(data):
    domain, recognition, actions = draw_case(data)
    same_when_replayed(domain, recognition, actions, beam=data.draw(st.sampled_from((3, 1_000_000))))


TWO_PARTS = """
domain parts
types object
objects p: object
operator A(o: object)
operator B(o: object)
operator C(o: object)
operator D(o: object)
recognize
  A(o) : Ta(o)
  B(o) : Tb(o)
  C(o) : Tc(o) \\ Ta(o)
  D(o) : Goal(o) \\ {Tc(o), Tb(o)}
  goals Goal
"""


def test_a_group_with_the_same_key_and_its_roots_in_another_order_is_searched_not_replayed():
    """Two groups with one key, their roots in opposite orders: the second's changes are its own (the recipe
    of the first, by positions, would consume its `Tb` for the `Ta` that C takes)."""
    import dsl
    from dsl.core import Atomic
    from dsl.recognize.explain import bind, Explanation, extend, Group

    rec = Recognizer(dsl.loads(TWO_PARTS, path="parts.mg"), None)
    ta = Node(Atomic("Ta", (), ("p",)), 0, 0, 0, "A(p)")
    tb = Node(Atomic("Tb", (), ("p",)), 1, 1, 1, "B(p)")
    obs = rec.parse("C(p)", 2)
    choices = [(e, s) for e in rec._by_action["C"] if (s := bind(e, obs, rec.lexicon.constants)) is not None]

    def explanation(roots):
        return Explanation((Group(roots, *rec._weigh(roots)),))

    def moves(e, memo):
        return [(m.gi, m.multiplicity, tuple(map(_shape, m.placing.roots)), m.placing.kid)
                for m in extend(e, choices, obs, rec.lexicon.constants, rec._weigh, rec._inert, True, None, memo)]

    first, second = explanation((ta, tb)), explanation((tb, ta))
    assert first.groups[0].kid == second.groups[0].kid
    shared = StepMemo()
    assert moves(first, shared) == moves(first, StepMemo())
    assert moves(second, shared) == moves(second, StepMemo())
    assert moves(second, StepMemo())                      # C consumes Ta: one change, found by searching


def test_the_step_and_the_report_run_with_the_cyclic_collector_paused(monkeypatch):
    """`observe` and `report` pause the cyclic garbage collector (they allocate many objects and no cycles) and
    resume it after; a collector the caller turned off stays off."""
    import gc

    rec = Recognizer(DOMAIN)
    seen: list[tuple[str, bool]] = []
    steps, summarize = Recognizer._packed, Recognizer._summarize

    def spy_steps(self, *args):
        seen.append(("step", gc.isenabled()))
        return steps(self, *args)

    def spy_summarize(self, *args):
        seen.append(("report", gc.isenabled()))
        return summarize(self, *args)

    monkeypatch.setattr(Recognizer, "_packed", spy_steps)
    monkeypatch.setattr(Recognizer, "_summarize", spy_summarize)
    assert gc.isenabled()
    state = rec.initial()
    for i, text in enumerate(interleaved(random.Random(1), ("block1", "block2"), 2)[:4]):
        state = rec.observe(state, rec.parse(text, i))
        rec.report(state)
        assert gc.isenabled()
    assert {k for k, _ in seen} == {"step", "report"} and not any(on for _, on in seen)
    gc.disable()
    try:
        rec.report(rec.observe(state, rec.parse("GO_TO(block1)", 4)))
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_only_the_classes_the_beam_keeps_are_built(monkeypatch):
    """Every A0 is a P or a Q, so n observations make n + 1 classes: with a beam of 2, each step builds the
    representatives of the 2 classes kept, not of the 3 it found."""
    import dsl
    import dsl.recognize.recognizer as recognizer
    from recognize_support import AMBIGUOUS

    built = []

    def counting(*args):
        built.append(args[1])
        return build(*args)

    monkeypatch.setattr(recognizer, "build", counting)
    rec = Recognizer(dsl.loads(AMBIGUOUS, path="amb.mg"), beam=2)
    state = rec.initial()
    for i in range(4):
        built.clear()
        state = rec.observe(state, rec.parse("A0", i))
        assert len(built) == len(state.components[0].explanations) <= 2


def test_observing_and_reporting_leave_no_cyclic_garbage():
    """Nothing the step, the report or the instance analysis allocates needs the cyclic collector to be freed
    (with the collector paused around them, cycles would pile up until it resumes): after a run with it off,
    a collection finds nothing unreachable. The analysis's recursive search (`InstanceAnalysis._layered`'s
    `go`, which refers to itself through its closure cell) used to leave one cycle per call, holding the
    tables and roots its cells referred to."""
    import gc

    for domain, lexicon in (LEXICONS["derived, all methods"], (DOMAIN, None)):
        rec = Recognizer(domain, lexicon)
        gc.collect()
        gc.disable()
        try:
            state = rec.initial()
            for i, text in enumerate(interleaved(random.Random(3), ("block1", "block2"), 2)):
                state = rec.observe(state, rec.parse(text, i))
                rec.report(state, render=True)
            assert gc.collect() == 0
        finally:
            gc.enable()
