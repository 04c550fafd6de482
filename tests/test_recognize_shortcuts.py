"""The analysis's shortcuts (`dsl.recognize.prefixes`, `tables.Tables.get`; docs/recognition.md "Cost"): work
skipped because it cannot change a table — a derivation of a prefix class merged before (`_emit_node`), an
innermost layer's ways found before (`prefixes.shared`), an unfinished table asked for again while no table
has changed (`Tables.get`). They must leave every table, its derivations and every group's analysis as the
analysis without them builds them. Property tests over random recursive, hand-written, derived and
open-parameter lexicons compare the two; worked cases show the comparison fails when a shortcut is made
wrong on purpose."""
from __future__ import annotations

from collections import Counter
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dsl
import dsl.recognize.prefixes as prefixes
import dsl.recognize.tables as tables
from dsl.recognize import Recognizer, derive_recognition
from dsl.recognize.frontier import renumbered
from dsl.recognize.instances import InstanceAnalysis
from recognize_strategies import draw_any_case
from test_recognize_incremental import SEED_STREAMS, _seed


def _run(domain, recognition, actions, analysis=InstanceAnalysis, **options) -> Recognizer:
    rec = Recognizer(domain, recognition, beam=100_000)
    rec.instances = analysis(rec.lexicon, **options)
    rec.run(actions)
    return rec


def _differences(domain, recognition, actions, analysis=InstanceAnalysis) -> list:
    """What the run of `analysis` (shortcuts on) gives otherwise than the run without the shortcuts: tables
    (their contents or numbers of derivations), group analyses, reports."""
    fast = Recognizer(domain, recognition, beam=100_000)
    fast.instances = analysis(fast.lexicon)
    fast_reports = [r.to_json() for r in fast.run(actions)]
    slow = Recognizer(domain, recognition, beam=100_000)
    slow.instances = InstanceAnalysis(slow.lexicon, shortcuts=False)
    slow_reports = [r.to_json() for r in slow.run(actions)]
    out: list = [i for i, (a, b) in enumerate(zip(fast_reports, slow_reports)) if a != b]
    mine, theirs = fast.instances, slow.instances
    for at in set(mine._tables) | set(theirs._tables):     # (a table never asked for is an empty one)
        if (mine._tables.get(at) or {}) != (theirs._tables.get(at) or {}) or \
                _derivations(mine._items.get(at)) != _derivations(theirs._items.get(at)):
            out.append(at)
    for key in slow._kinds:
        if mine.analyze(key) != theirs.analyze(key):
            out.append(key)
    return out


def _derivations(kept) -> Counter:
    """A final table's derivations (`tables.Tables.items`) as a multiset, numbered as the subset's own roots:
    the semi-naive rounds keep those an earlier round found ahead of the last round's, so their order may
    differ — and with it the order the tables are asked for in, and so the group a table is made final in (a
    part's `lo`, the rank of its first root's start in that group, is left out: nothing reads it)."""
    if kept is None:
        return Counter()
    items, bits = kept
    return Counter((str(item[0]) if type(item[0]) is not int else item[0],
                    tuple(p if p is None or p[0] == "root" else p._replace(lo=None) for p in item.parts), *item[2:])
                   for item in renumbered(items, bits, list(range(len(bits)))))


def _domain(recognize: str, objects: str = "o1") -> dsl.Domain:
    """A domain over one kind of object with the actions a, b, c, d (one parameter) and this lexicon."""
    return dsl.loads(f"domain worked\ntypes object\nobjects {objects}: object\n" + "".join(
        f"operator {a}(x: object)\n" for a in "abcd") + "recognize\n" + recognize)


PREFIXES = _domain("""
  a(x) : B(x)
  b(x) : C(x)
  c(x) : D(x)
  d(x) : (T(x)\\B(x))\\C(x)
  d(x) : ((T(x)\\B(x))\\D(x))\\C(x)
  d(x) : ((T(x)\\B(x))\\C(x))\\D(x)
  d(x) : (T(x)/D(x))\\B(x)
  goals T
""", "o1, o2")
"""Entries of one result that begin alike (B first: the innermost layer), then go on with layers of other
members and tails of other lengths — Minecraft's ``buildhouse`` in small: after ``a(o1)`` the next step is
``b(o1)``, ``c(o1)`` (from the longer entry only) or ``d(o1)``."""

CASES = (
    (PREFIXES, ["a(o1)"]), (PREFIXES, ["a(o1)", "a(o2)", "c(o1)", "c(o2)", "b(o1)", "d(o1)"]),
    # found by the property test with a shortcut made wrong (hypothesis `find`, shrunk)
    (_domain("""
  a(x) : A(x)
  b(x) : B(x)
  c(x) : A(x)\\{B(x), A(x)}
  d(x) : (A(x)/A(x))\\{B(x), A(x)}
  goals A
"""), ["a(o1)"]),
    (_domain("""
  a(x) : A(x)/A(x)
  b(x) : (A(x)/A(x))\\{A(x), A(x)}
  b(x) : A(x)/B(x)
  c(x) : A(x)
  c(x) : A(x)\\{A(x), A(x)}
  d(x) : (B(x)/A(x))\\A(x)
  goals A
"""), ["b(o1)", "a(o1)"]),
    (_domain("""
  a(x) : A(x)
  a(x) : A(x)\\A(x)
  b(x) : A(x)/B(x)
  b(x) : B(x)
  c(x) : A(x)/A(x)
  d(x) : (B(x)/A(x))\\{B(x), A(x)}
  goals A, B
"""), ["a(o1)", "a(o1)", "a(o1)", "c(o1)", "a(o1)", "a(o1)", "a(o1)", "a(o1)"]),
    (_domain("""
  a(x) : A(x)
  b(x) : A(x)\\C(x)
  b(x) : A(x)/A(x)
  c(x) : (C(x)/A(x))\\A(x)
  c(x) : (A(x)/A(x))\\{A(x), A(x)}
  d(x) : A(x)/A(x)
  d(x) : B(x)/A(x)
  goals A
"""), ["a(o1)", "a(o1)"]),
    (_domain("""
  a(x) : A(x)\\{A(x), A(x)}
  b(x) : A(x)
  c(x) : A(x)/A(x)
  d(x) : B(x)/A(x)
  goals A
"""), ["b(o1)"]),
    # found by the property test with `_SettledRegardless` once the rounds were semi-naive (which keeps a
    # derivation an earlier round found: the cases above then no longer tell it)
    (_domain("""
  a(x) : A(x)/A(x)
  a(x) : A(x)\\{A(x), C(x)}
  b(x) : A(x)/A(x)
  b(x) : A(x)
  c(x) : A(x)/A(x)
  c(x) : (C(x)/A(x))\\A(x)
  d(x) : A(x)/A(x)
  d(x) : B(x)/A(x)
  goals A
"""), ["b(o1)", "a(o1)"]),
    # found by the property test once the derivations were compared as multisets: a table made final in
    # another group than without the shortcuts (its derivations numbered as that group's roots)
    (_domain("""
  a(x) : A(x)\\B(x)
  a(x) : C(x)\\A(x)
  b(x) : ((A(x)/A(x))\\C(x))\\A(x)
  b(x) : A(x)/A(x)
  c(x) : A(x)
  c(x) : (B(x)/A(x))\\{C(x), A(x)}
  d(x) : A(x)/A(x)
  goals B
"""), ["b(o1)", "b(o1)", "c(o1)"]),
)


PRUNED = dsl.loads("domain pruned\ntypes object\nobjects o1: object\n" + "".join(
    f"operator {a}(x: object)\n" for a in "abcdef") + """recognize
  a(x) : A(x)\\A(x)
  b(x) : X(x)
  c(x) : A(x)\\{X(x), Y(x)}
  d(x) : B(x)\\{X(x), Y(x)}
  e(x) : X(x)\\X(x)
  f(x) : Y(x)
  goals A, B
""")
"""A semi-naive round that leaves ways out of a layer other entries begin with too: after ``b(o1)`` the second
round of ``A`` (a unary cycle) needs none of the ways to fill ``{X, Y}`` (its first found them all), and
reads no table still being built there (``X``'s cycle is over) — ``B``, which begins with that layer as well,
needs them all."""


def _cases():
    yield PRUNED, None, ["b(o1)"]
    for domain, actions in CASES:
        yield domain, None, actions
    yield _seed(), None, SEED_STREAMS[1]
    yield _seed(), derive_recognition(_seed()), SEED_STREAMS[1]


def test_the_worked_cases_are_the_same_with_and_without_the_shortcuts():
    for domain, recognition, actions in _cases():
        assert not _differences(domain, recognition, actions)


def test_the_shortcuts_skip_work():
    """In the small Minecraft the derivations of a prefix class are merged once per filling, and after
    ``a(o1)`` the next step of T(o1) is ``b(o1)``, ``c(o1)`` (from the longer entry only) or ``d(o1)``."""
    rec = Recognizer(PREFIXES)
    (report,) = rec.run(["a(o1)"])
    assert any(getattr(t, "emitted", None) for t in rec.instances._tables.values())
    (pending,) = report.pending
    assert pending.goal == "T(o1)" and set(pending.next) == {"b(o1)", "c(o1)", "d(o1)"}


class _Patched(InstanceAnalysis):
    """An analysis made wrong on purpose by one attribute replaced while it analyses: `replaced` is the
    object, the attribute's name and its stand-in."""

    replaced: tuple = ()

    def _analyze(self, key):
        with mock.patch.object(*self.replaced):
            return super()._analyze(key)


class _AnyFilling(_Patched):
    """Made wrong on purpose: a derivation of a prefix class counts as merged before whatever fills it."""

    replaced = (prefixes, "filling", lambda parts: ())


class _InnermostClass(InstanceAnalysis):
    """Made wrong on purpose: the prefix class is the result and the innermost layer, whatever the frontier."""

    def __init__(self, lexicon, **options):
        super().__init__(lexicon, **options)
        real = self._prefixes.of
        self._prefixes.of = lambda e, layer: (real(e, len(e.left) - 1)[0], real(e, layer)[1], True)


class _NoWrites:
    """A `tables.Writes` that never counts: every table looks unchanged."""

    __slots__ = ()
    count = property(lambda self: 0, lambda self, value: None)


class _SettledRegardless(_Patched):
    """Made wrong on purpose: an unfinished table is given as it is when asked for again, changed or not."""

    replaced = (tables, "Writes", _NoWrites)


def _ways_kept(built, at, ways):
    """`prefixes._recorded` made wrong: an innermost layer's ways kept whatever they read."""
    found = list(ways)
    built.shared[at] = found
    return iter(found)


class _WaysRegardless(_Patched):
    """Made wrong on purpose: an innermost layer's ways are kept even when they read an unfinished table."""

    replaced = (prefixes, "_recorded", _ways_kept)


class _UncountedTable(tables._Table):
    """A `tables._Table` that never counts its own writes: every unfinished table it is looks unchanged."""

    own = property(lambda self: 0, lambda self, value: None)


class _ReadsRegardless(_Patched):
    """Made wrong on purpose: a round that changed its table is the last whatever the tables it read did."""

    replaced = (tables, "_Table", _UncountedTable)


class _NothingFresh(_Patched):
    """Made wrong on purpose: a semi-naive round takes every table entry for one the round before it read."""

    replaced = (tables.Tables, "entry_fresh", lambda built, table, atom: False)


def _ways_kept_unless_reads_changed(built, at, ways):
    """`prefixes._recorded` made wrong: an innermost layer's ways kept unless what they read changed, even
    when a semi-naive round left some out."""
    reads, found = built.unfinished, list(ways)
    if built.unfinished == reads:
        built.shared[at] = found
    return iter(found)


class _PrunedKept(_Patched):
    """Made wrong on purpose: an innermost layer's ways are kept even when a semi-naive round left some out."""

    replaced = (prefixes, "_recorded", _ways_kept_unless_reads_changed)


@pytest.mark.parametrize("wrong", [_AnyFilling, _InnermostClass, _SettledRegardless, _WaysRegardless, _ReadsRegardless,
                                   _NothingFresh, _PrunedKept])
def test_the_comparison_fails_when_a_shortcut_is_made_wrong(wrong):
    assert any(_differences(domain, recognition, actions, wrong) for domain, recognition, actions in _cases())


def _rounds(domain, recognition, actions, **options) -> int:
    rec = _run(domain, recognition, [], **options)
    count = [0]
    build = rec.instances._build

    def counted(*args):
        count[0] += 1
        return build(*args)
    rec.instances._build = counted
    rec.run(actions)
    return count[0]


def test_a_round_whose_unfinished_reads_stayed_as_they_were_is_the_last():
    """A table of a unary cycle that read only tables which did not change after it read them (the cycle's
    lowest member does not change while the tables above it are built) goes no second round to find that
    out: one round instead of two for ``A`` below, and 2,888 instead of 3,551 over the eight observations of the
    cycles through ``A/A`` and ``A\\A`` (the same tables: the worked cases above)."""
    (one, _), (many, _) = CASES[2], CASES[4]
    assert _rounds(one, None, ["a(o1)"]) == 1 < _rounds(one, None, ["a(o1)"], shortcuts=False) == 2
    assert _rounds(many, None, CASES[4][1]) < _rounds(many, None, CASES[4][1], shortcuts=False)


def _emitted(domain, recognition, actions, naive: bool = False) -> int:
    """How many derivations the run merges into tables (`_emit_node`, `_emit_wait`); `naive`: every round
    derives every derivation again (every table entry taken for one written since the round before)."""
    rec = _run(domain, recognition, [])
    count = [0]
    for name in ("_emit_node", "_emit_wait"):
        def counted(*args, real=getattr(rec.instances, name), **options):
            count[0] += 1
            return real(*args, **options)
        setattr(rec.instances, name, counted)
    real = tables.Tables.entry_fresh
    if naive:
        tables.Tables.entry_fresh = lambda built, table, atom: True
    try:
        rec.run(actions)
    finally:
        tables.Tables.entry_fresh = real
    return count[0]


def test_a_round_after_the_first_derives_only_what_reads_an_entry_written_since():
    """The semi-naive rounds (`tables.Tables.fresh`): a table searched again derives only the derivations that
    read an entry written since its round before began — in the cycles through ``A/A`` and ``A\\A`` above,
    and through ``A\\{A, C}`` and ``C\\A``, fewer than when every round derives everything again (the same
    tables: the worked cases above)."""
    for domain, actions in (CASES[4], CASES[7]):
        assert _emitted(domain, None, actions) < _emitted(domain, None, actions, naive=True)


def test_a_table_the_shortcuts_never_ask_for_is_an_empty_one():
    """A case hypothesis found: with the shortcuts, the empty table of D over both of o1's observations is never
    asked for; without them it is built, empty. Nothing else differs."""
    domain = _domain("""
      a(x) : (B(x)/B(x))\\D(x)
      a(x) : B(x)/B(x)
      b(x) : (C(x)/B(x))\\B(x)
      b(x) : C(x)\\{B(x), D(x)}
      c(x) : D(x)
      c(x) : B(x)\\C(x)
      d(x) : B(x)
      goals C
    """, "o1, o2")
    assert not _differences(domain, None, ["c(o2)", "a(o1)", "a(o1)", "c(o2)"])


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_the_shortcuts_change_no_table(data):
    """On random recursive (unary cycles: the unfinished tables), hand-written, derived and open-parameter
    lexicons' runs, every table, its number of derivations, every group's analysis and every report are
    those of the analysis without the shortcuts."""
    domain, recognition, actions = draw_any_case(data)
    try:
        Recognizer(domain, recognition)
    except dsl.MgError:            # a lexicon the compiler refuses (E851 …): not what this test is about
        return
    assert not _differences(domain, recognition, actions)
