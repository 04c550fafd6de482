"""Exact packing (docs/recognition.md, "Packing"): packed recognition reports exactly what ELEXIR's unpacked
explanations give (hypothesis), on the seed's lexicon, both lexicons derived from grammars/pick_up.mg and
generated lexicons with zero, one and two parameters per action; the beam bounds packed explanations."""
from __future__ import annotations

import random

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import dsl
from dsl.core.category import Atomic, Functor, SetFunctor
from dsl.core.ir import Domain, ObjectDecl, Operator, Param, RecEntry, Recognition, TypeDecl
from dsl.recognize import Recognizer
from recognize_support import BLOCKS, LEXICONS, STEPS


def snapshot(rec: Recognizer, state, report) -> tuple:
    """Everything a report says, probabilities apart; and the probabilities. Pending goals are sorted by
    probability, and rounding (packed sums add the same weights in another order) decides the order of goals
    whose probabilities are equal: those are compared by name; sentences, which depend on that order and on
    probabilities of exactly 1/2, only when there is no such tie."""
    pending = sorted(report.pending, key=lambda p: (-round(p.probability, 9), p.goal))
    probabilities = [c.probability for c in report.completed] + [p.probability for p in pending]
    ties = any(abs(a.probability - b.probability) < 1e-9 for a, b in zip(pending, pending[1:])) or \
        any(abs(p - 0.5) < 1e-9 for p in probabilities)
    # what was done is told in the order observed, read from the explanations kept (packed: one per class):
    # the same phrases, in an order that may differ where equivalent explanations differ in their indices
    said = None if ties else tuple(done_phrases(x) if x.startswith("I have done: ") else x for x in report.sentences)
    facts = (report.rejected, [(c.task, c.goal) for c in report.completed],
             [(p.goal, p.missing, p.next) for p in pending], report.explanations, report.approximate,
             said, sorted(rec.complete_as(state)))
    return facts, probabilities


def done_phrases(sentence: str) -> tuple[str, ...]:
    """The phrases of ``I have done: a; b.`` in sorted order (the sentence's prefix and full stop apart, so
    ``a; b.`` and ``b; a.`` compare equal).

    >>> done_phrases("I have done: pick up the block; move to the block.")
    ('move to the block', 'pick up the block')
    """
    return tuple(sorted(sentence.removeprefix("I have done: ").removesuffix(".").split("; ")))


def assert_same(domain, recognition, actions, render=False, beam=2_000):
    """Packed and unpacked reports agree after every action, as long as neither beam cuts (`beam` bounds the
    unpacked explanations, which grow with the partitions of the roots into goal instances)."""
    packed = Recognizer(domain, recognition, beam=beam)
    plain = Recognizer(domain, recognition, beam=beam, pack=False)
    assert packed.pack and not plain.pack
    a, b = packed.initial(), plain.initial()
    for i, text in enumerate(actions):
        a = packed.observe(a, packed.parse(text, i))
        b = plain.observe(b, plain.parse(text, i))
        if b.approximate:
            assert a.count >= beam or a.approximate
            break
        fa, pa = snapshot(packed, a, packed.report(a, render=render))
        fb, pb = snapshot(plain, b, plain.report(b, render=render))
        assert fa == fb, (actions[: i + 1], fa, fb)
        assert pa == pytest.approx(pb, abs=1e-9, rel=0), actions[: i + 1]
        assert a.count == b.count
        assert sum(len(c.explanations) for c in a.components) <= sum(len(c.explanations) for c in b.components)
    return a, b


@st.composite
def pick_up_streams(draw):
    """Interleavings of whole or partial pick-ups (either first order, with or without GO_TO) of a few blocks,
    with stray actions, bare action names (every block) and repeats, at most 10 actions."""
    queues = []
    for b in draw(st.lists(st.sampled_from(BLOCKS), min_size=1, max_size=3)):
        first = draw(st.sampled_from([["GO_TO", "SEARCH"], ["SEARCH", "GO_TO"], ["SEARCH"]]))
        steps = first + ["MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]
        queues.append([f"{s}({b})" for s in steps[: draw(st.integers(1, len(steps)))]])
    out = []
    while any(queues) and len(out) < 10:
        i = draw(st.sampled_from([i for i, q in enumerate(queues) if q]))
        out.append(queues[i].pop(0))
        if draw(st.integers(0, 5)) == 0:
            stray = draw(st.sampled_from(STEPS))
            out.insert(draw(st.integers(0, len(out))), stray if draw(st.booleans())
                       else f"{stray}({draw(st.sampled_from(BLOCKS))})")
    return out[:10]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(LEXICONS)), pick_up_streams())
@example("derived, seed methods", ["GO_TO(block1)"] * 3 + ["SEARCH(block1)", "MOVE_HAND_TO(block1)",
                                                         "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)"])
def test_packed_reports_equal_unpacked_on_pick_up_lexicons(name, actions):
    domain, recognition = LEXICONS[name]
    assert_same(domain, recognition, actions, render=True)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(sorted(LEXICONS)),
       st.lists(st.tuples(st.sampled_from(STEPS), st.sampled_from(BLOCKS[:2])), min_size=1, max_size=9))
def test_packed_reports_equal_unpacked_on_random_actions(name, actions):
    domain, recognition = LEXICONS[name]
    assert_same(domain, recognition, [f"{a}({b})" for a, b in actions])


# ------------------------------------------------------------------------------ generated lexicons

NAMES = ("P", "Q", "R")
ACTIONS = ("a", "b", "c")
OBJECTS = ("o1", "o2")


@st.composite
def categories(draw, params):
    """An entry's category: a result, up to one rightward and two leftward layers (sets of 1–2 members)."""
    def atom():
        n = draw(st.sampled_from(NAMES))
        if len(params) == 2:
            return Atomic(n, (), draw(st.sampled_from([params[:1], params[1:], params])))
        return Atomic(n, (), params)

    cat = atom()
    for direction, count in (("/", draw(st.integers(0, 1))), ("\\", draw(st.integers(0, 2)))):
        for _ in range(count):
            layer = tuple(atom() for _ in range(draw(st.integers(1, 2))))
            cat = Functor(cat, direction, layer[0]) if len(layer) == 1 else SetFunctor(cat, direction, layer)
    return cat


@st.composite
def generated(draw, arity):
    """A domain whose actions take `arity` objects, with a generated recognition lexicon."""
    params = ("x", "y")[:arity]
    entries = []
    for action in ACTIONS:
        if draw(st.booleans()):
            entries.append(RecEntry(action, Atomic(draw(st.sampled_from(NAMES)), (), params),
                                    tuple(Param(p, "object") for p in params)))
        for _ in range(draw(st.integers(1, 2))):
            entries.append(RecEntry(action, draw(categories(params)), tuple(Param(p, "object") for p in params)))
    goals = tuple(draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=2, unique=True)))
    domain = Domain("gen", types=(TypeDecl("object"),), objects=tuple(ObjectDecl(o, "object") for o in OBJECTS),
                    operators=tuple(Operator(a, tuple(Param(p, "object") for p in params)) for a in ACTIONS),
                    recognition=Recognition(tuple(dict.fromkeys(entries)), goals))
    args = [()] if arity == 0 else [(o,) for o in OBJECTS] if arity == 1 else [(o, p) for o in OBJECTS
                                                                                 for p in OBJECTS]
    actions = draw(st.lists(st.tuples(st.sampled_from(ACTIONS), st.sampled_from(args)), min_size=1, max_size=8))
    return domain, [f"{a}({', '.join(xs)})" for a, xs in actions]


def _free(*entries, goals=("G",)):
    """A domain over actions a–d without parameters, with the given (action, category) entries."""
    return Domain("free", operators=tuple(Operator(a) for a in "abcd"),
                  recognition=Recognition(tuple(RecEntry(a, c) for a, c in entries), goals))


P, R, G = Atomic("P"), Atomic("R"), Atomic("G")
# c takes one of two equal P roots; which one is R's start, and d then needs a P before R starts
SURVIVING = _free(("a", P), ("c", Functor(R, "\\", P)), ("d", Functor(Functor(G, "\\", P), "\\", R)))
# the same with equal roots in an outer layer (never R's start) and a finished result
OUTER = _free(("a", P), ("b", R), ("c", Functor(Functor(G, "\\", P), "\\", R)), ("d", Functor(R, "\\", P)),
              goals=("G", "R"))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2).flatmap(generated))
@example((SURVIVING, ["a()", "a()", "c()", "a()", "d()"]))
@example((SURVIVING, ["a()", "a()", "a()", "c()", "a()", "d()", "c()"]))
@example((OUTER, ["a()", "b()", "a()", "a()", "c()", "d()", "a()", "c()"]))
@example((OUTER, ["a()", "a()", "d()", "a()", "b()", "c()", "c()"]))
def test_packed_reports_equal_unpacked_on_generated_lexicons(case):
    domain, actions = case
    try:
        rec = Recognizer(domain)
    except dsl.MgError:          # a generated category the compiler rejects (E851/E852)
        return
    assert_same(domain, None, actions)


def test_components_only_where_instances_stay_on_one_object():
    """One component per object exactly when every entry has one parameter carried by all its categories."""
    for domain, recognition in LEXICONS.values():
        assert Recognizer(domain, recognition).factored
    free = Domain("f", operators=(Operator("a"),), recognition=Recognition((RecEntry("a", Atomic("P")),), ("P",)))
    assert not Recognizer(free).factored
    two = Domain("t", types=(TypeDecl("object"),), objects=tuple(ObjectDecl(o, "object") for o in OBJECTS),
                 operators=(Operator("a", (Param("x", "object"), Param("y", "object"))),),
                 recognition=Recognition((RecEntry("a", Atomic("P", (), ("x", "y")),
                                                   (Param("x", "object"), Param("y", "object"))),), ("P",)))
    assert not Recognizer(two).factored


# ------------------------------------------------------------------------------ what packing buys


def _interleaved(blocks, rounds, seed):
    rng = random.Random(seed)
    queues = [[f"{s}({b})" for s in (["GO_TO", "SEARCH"] if rng.random() < 0.5 else ["SEARCH", "GO_TO"])
               + ["MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]] for _ in range(rounds) for b in blocks]
    out = []
    for r in range(rounds):
        active = queues[r * len(blocks):(r + 1) * len(blocks)]
        while any(active):
            out.append(rng.choice([q for q in active if q]).pop(0))
    return out


def test_all_methods_lexicon_stays_exact_where_the_unpacked_beam_cuts():
    """m_pickup_near leaves GO_TOs that later pick-ups may take: unpacked, the explanations multiply; packed,
    the classes stay few, and the reports are those of the exact unpacked recognizer on the prefix it can
    still hold."""
    domain, recognition = LEXICONS["derived, all methods"]
    actions = _interleaved(BLOCKS[:2], 6, 1)
    packed = Recognizer(domain, recognition)
    reports = packed.run(actions)
    assert not any(r.approximate for r in reports)
    assert reports[-1].explanations > 256 ** 2
    state = packed.initial()
    for i, a in enumerate(actions):
        state = packed.observe(state, packed.parse(a, i))
    assert max(len(c.explanations) for c in state.components) < 16
    unpacked = Recognizer(domain, recognition, pack=False).run(actions)
    assert any(r.approximate for r in unpacked)
    exact = [i for i, r in enumerate(unpacked) if not r.approximate]
    assert_same(domain, recognition, actions[: exact[-1] + 1])


def test_beam_bounds_packed_explanations_and_flags_exactly_when_it_cuts():
    domain, recognition = LEXICONS["derived, all methods"]
    actions = _interleaved(BLOCKS[:2], 3, 2)
    rec = Recognizer(domain, recognition)
    state, most = rec.initial(), 0
    for i, a in enumerate(actions):
        state = rec.observe(state, rec.parse(a, i))
        most = max(most, max(len(c.explanations) for c in state.components))
    assert most > 1
    assert not any(r.approximate for r in Recognizer(domain, recognition, beam=most).run(actions))
    cut = Recognizer(domain, recognition, beam=most - 1).run(actions)
    assert cut[-1].approximate and not cut[0].approximate
