"""The fifteenth pass's two shortcuts of the instance analysis (docs/recognition.md "Cost"): the ways to fill an
entry's leftward layers kept for the entries with the same layers (`tables.kept`), and the derivations of
dominated entries that change no table (`layering.dominated`). Like the others (`test_recognize_shortcuts`),
they must leave every table, its derivations and every group's analysis as the analysis without the shortcuts
builds them; worked cases show the comparison fails when one is made wrong on purpose."""
from __future__ import annotations

import pytest

import dsl

import dsl.recognize.instances as instances
import dsl.recognize.tables as tables
from dsl.recognize import Recognizer
from dsl.recognize.instances import InstanceAnalysis
from test_recognize_shortcuts import _cases, _differences, _domain, _Patched

SHARED = _domain("""
  a(x) : B(x)
  c(x) : C(x)
  d(x) : (T(x)\\B(x))\\C(x)
  b(x) : ((T(x)/C(x))\\B(x))\\C(x)
  b(x) : ((T(x)/{C(x), C(x)})\\B(x))\\C(x)
  c(x) : ((U(x)/C(x))\\B(x))\\C(x)
  goals T, U
""", "o1, o2")
"""Entries of ``T`` with the same leftward layers (``B`` then ``C``) and tails of other lengths — Minecraft's
``buildhouse`` in small: after ``a(o1)`` the next step of ``T(o1)`` is ``c(o1)``, and what it lacks is the
shortest entry's remainder; after ``a(o1), c(o1)`` every anchor (``d``, ``b``) is next."""

FREE = dsl.loads("""domain free
types object
objects o1, o2: object
operator a(x: object)
operator c(x: object)
operator d(x: object, y: object)
recognize
  a(x) : B(x)
  c(x) : C(x)
  d(x, y) : (T(x)\\B(x))\\C(y)
  d(x, y) : (T(x)\\B(y))\\C(y)
  d(x, y) : (T(y)\\B(y))\\C(x)
  d(u, v) : ((T(v)/C(v))\\B(v))\\C(u)
  goals T
""")
"""Entries whose leftward layers have the same names but not the same atoms: after ``a(o2), c(o1)`` the second
has no way to fill them (its ``B`` and ``C`` are of one object), the first and the third have the same ways up
to the names of their variables (``T(o2)`` either way; the next step ``d(o2, o1)`` or ``d(o1, o2)``); the
fourth is the third with other names and a rightward member more (dominated)."""

CASES = ((SHARED, ["a(o1)"]), (SHARED, ["a(o1)", "c(o1)"]), (SHARED, ["a(o1)", "a(o2)", "c(o2)", "c(o1)"]),
         (FREE, ["a(o2)", "c(o1)"]))


def _all_cases():
    yield from ((domain, None, actions) for domain, actions in CASES)
    yield from _cases()


def test_the_worked_cases_are_the_same_with_and_without_the_shortcuts():
    for domain, recognition, actions in _all_cases():
        assert not _differences(domain, recognition, actions)


def test_the_next_steps_are_those_of_every_entry():
    rec = Recognizer(SHARED)
    first, second = rec.run(["a(o1)", "c(o1)"])
    (t,) = [p for p in first.pending if p.goal == "T(o1)"]
    assert set(t.next) == {"c(o1)"} and len(t.missing) == 2
    (t,) = [p for p in second.pending if p.goal == "T(o1)"]
    assert set(t.next) == {"d(o1)", "b(o1)"}
    (t,) = Recognizer(FREE).run(["a(o2)", "c(o1)"])[-1].pending
    assert t.goal == "T(o2)" and set(t.next) == {"d(o2, o1)", "d(o1, o2)"}


def _counted(actions, **options) -> tuple[int, int]:
    """How many future nodes the run tries (`_as_future_node`) and how many times their ways are searched for
    (`_layered`), and how many derivations it merges (`_emit_node` calls that get past the shortcuts)."""
    rec = Recognizer(SHARED, beam=100_000)
    rec.instances = analysis = InstanceAnalysis(rec.lexicon, **options)
    count = {"layered": 0, "nodes": 0}
    layered, node = analysis._layered, analysis._as_future_node

    def counted_layered(*args):
        count["layered"] += 1
        return layered(*args)

    def counted_node(*args):
        count["nodes"] += 1
        return node(*args)
    analysis._layered, analysis._as_future_node = counted_layered, counted_node
    rec.run(actions)
    return count["nodes"], count["layered"]


def test_the_ways_are_found_once_per_leftward_layers():
    nodes, layered = _counted(["a(o1)", "c(o1)"])
    assert layered < nodes
    assert _counted(["a(o1)", "c(o1)"], shortcuts=False) == (nodes, nodes)


def test_the_dominated_entries():
    rec = Recognizer(SHARED)
    analysis = rec.instances
    names = {id(e): (e.action, sum(len(layer) for layer in e.right)) for e in rec.lexicon.entries}
    assert sorted(names[i] for i in analysis._dominated) == [("b", 1), ("b", 2)]
    rec = Recognizer(FREE)
    assert [e.params for e in rec.lexicon.entries if id(e) in rec.instances._dominated] == [("u", "v")]


def _kept_regardless(built, mask, left, ways):
    """`tables.recorded` made wrong: the ways kept whatever they read."""
    found = built.layered[(mask, left[0])] = list(ways)
    return found


class _KeptRegardless(_Patched):
    """Made wrong on purpose: the ways to fill an entry's layers are kept even when they read an unfinished table
    or a semi-naive round left some out."""

    replaced = (instances, "recorded", _kept_regardless)


def _kept_unless_reads_changed(built, mask, left, ways):
    """`tables.recorded` made wrong: the ways kept unless what they read changed, even when a round left some out."""
    reads, found = built.unfinished, list(ways)
    if built.unfinished == reads:
        built.layered[(mask, left[0])] = found
    return found


class _KeptPruned(_Patched):
    """Made wrong on purpose: the ways are kept even when a semi-naive round left some out."""

    replaced = (instances, "recorded", _kept_unless_reads_changed)


class _KeptByShape(InstanceAnalysis):
    """Made wrong on purpose: the ways kept per the names of the leftward members (their shape), not the atoms."""

    def __init__(self, lexicon, **options):
        super().__init__(lexicon, **options)
        for e in (e for es in self._makers.values() for e in es if e.left):
            names = tuple(dict.fromkeys(p for layer in e.left for m in layer for p in m.params))
            self._lefts[id(e)] = (-1 - self._shape(e), self._shape(e), names)


class _NotRenamed(_Patched):
    """Made wrong on purpose: the ways of one entry given to another with the same layers up to the names of their
    variables as they are."""

    replaced = (tables, "renamed", lambda ways, names, into: ways)


class _DominatedAlways(InstanceAnalysis):
    """Made wrong on purpose: a dominated entry's derivations are not merged even when every layer is observed
    (the anchor is next)."""

    def _emit_node(self, e, parts, s, mixed, future, out, noted=None):
        if id(e) in self._dominated:
            return False
        return super()._emit_node(e, parts, s, mixed, future, out, noted)


class _DominatedByResult(InstanceAnalysis):
    """Made wrong on purpose: an entry is dominated by any of the same result with fewer rightward members."""

    def __init__(self, lexicon, **options):
        super().__init__(lexicon, **options)
        fewest: dict = {}
        for es in self._makers.values():
            for e in es:
                n = sum(len(layer) for layer in e.right)
                fewest[e.result.name] = min(n, fewest.get(e.result.name, n))
        self._dominated = frozenset(id(e) for es in self._makers.values() for e in es if e.left and sum(
            len(layer) for layer in e.right) > fewest[e.result.name])


@pytest.mark.parametrize("wrong", [_KeptRegardless, _KeptPruned, _KeptByShape, _NotRenamed, _DominatedAlways,
                                   _DominatedByResult])
def test_the_comparison_fails_when_a_shortcut_is_made_wrong(wrong):
    assert any(_differences(domain, recognition, actions, wrong) for domain, recognition, actions in _all_cases())


def test_the_kept_ways_are_those_of_the_tables():
    """`tables.kept` is what `_layered` found, with every table it read final."""
    rec = Recognizer(SHARED, beam=100_000)
    kept = []
    real = tables.recorded

    def spy(built, mask, left, ways):
        kept.append((built, (mask, left[0])))
        return real(built, mask, left, ways)
    instances.recorded = spy
    try:
        rec.run(["a(o1)", "c(o1)"])
    finally:
        instances.recorded = real
    assert any(key in built.layered for built, key in kept)
