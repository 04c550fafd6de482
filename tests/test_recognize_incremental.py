"""The incremental analysis (`dsl.recognize.frontier`, `InstanceAnalysis._extend`; docs/recognition.md "The exact
semantics"): the tables of a subset of roots whose latest root is a leaf are built from the derivations of
the subset without it, filling one member at their frontier; they must be the tables the search builds.
Property tests over random recursive, hand-written, derived and open-parameter lexicons compare every table
and every group's analysis with an analysis that searches every table; worked cases show the comparison
fails when one frontier case is dropped or the layers are not classified again."""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dsl
import grammars
import dsl.recognize.frontier as frontier
from dsl.recognize import Recognizer, derive_recognition
from dsl.recognize.instances import InstanceAnalysis, _roots_of
from dsl.recognize.tables import Tables
from recognize_strategies import draw_any_case

SEED_STREAMS = (
    ["GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)"],
    ["SEARCH(block1)", "GO_TO(block1)", "GO_TO(block2)", "MOVE_HAND_TO(block1)", "SEARCH(block2)",
     "CLOSE_FINGERS(block1)", "MOVE_HAND_TO(block2)", "MOVE_HAND_UP(block1)", "CLOSE_FINGERS(block2)",
     "MOVE_HAND_UP(block2)"],
)


def _seed() -> dsl.Domain:
    """The seed's pick-up domain with two blocks."""
    text = grammars.path("pick_up.mg").read_text(encoding="utf-8")
    return dsl.loads(text.replace("objects block1: block;", "objects block1, block2: block;"), path="p.mg")


def _with_root(key: tuple, category, start: int) -> tuple:
    """The group `key` with a complete root of `category` that starts at rank `start` (the ranks from it on move
    up by one; past the last: a leaf) and ends after everything else."""
    def up(v: int) -> int:
        return v + 1 if v >= start else v
    roots = [(0, d[1], up(d[2]), up(d[3])) if d[0] == 0 else (1, d[1]) + tuple(map(up, d[2:6])) + (d[6],)
             for d in key]
    top = max(max(d[2:4]) if d[0] == 0 else max(d[2:6]) for d in roots)
    root = (0, category, start, start) if start > top else (0, category, start, top + 1)
    return tuple(sorted(roots + [root], key=lambda d: d[2]))


def _derived_table(analysis: InstanceAnalysis, key: tuple, name: str) -> tuple[dict, int]:
    """The table (key, name) with the table of the key without its latest complete root built first (when it
    has one), so that it is derived from that table's derivations; and how many derivations it has."""
    roots = _roots_of(key)
    full = (1 << len(roots)) - 1
    built = Tables(analysis._build, analysis._tables, analysis.below, roots, key, analysis._items)
    h = built.latest(full)
    if h >= 0 and len(roots) > 1:
        built.get(full & ~(1 << h), name)
    return built.get(full, name), len(built.records(full, name)[0])


def _derived(analysis: InstanceAnalysis) -> int:
    return sum(n for why, n in analysis.counts.items() if why.startswith("derived"))


def _searched(plain: InstanceAnalysis, sub: tuple, name: str) -> tuple[dict, int]:
    """The table (sub, name) as the search builds it, and how many derivations its last round had."""
    roots = _roots_of(sub)
    built = Tables(plain._build, plain._tables, plain.below, roots, sub, plain._items)
    table = built.get((1 << len(roots)) - 1, name)
    return table, len(built.records((1 << len(roots)) - 1, name)[0])


def _differences_of(analysis: InstanceAnalysis, plain: InstanceAnalysis) -> list:
    """Every table of `analysis` that `plain`, an analysis searching every table, builds otherwise (or with
    another number of derivations)."""
    out = []
    for (sub, name), table in list(analysis._tables.items()):
        theirs, derivations = _searched(plain, sub, name)
        if theirs != table or derivations != len(analysis._items[(sub, name)][0]):
            out.append((sub, name))
    return out


def _differences(rec: Recognizer) -> list:
    """Every table and group analysis of `rec`'s run that an analysis searching every table gives otherwise."""
    plain = InstanceAnalysis(rec.lexicon, incremental=False)
    out = _differences_of(rec.instances, plain)
    for key in rec._kinds:
        if plain.analyze(key) != rec.instances.analyze(key):
            out.append(key)
    return out


def test_the_seed_domain_derives_its_tables_and_they_are_the_searched_ones():
    for lexicon in (None, derive_recognition(_seed())):
        for actions in SEED_STREAMS:
            rec = Recognizer(_seed(), lexicon)
            rec.run(actions)
            assert _derived(rec.instances) > 0
            assert not _differences(rec)


def test_switched_off_it_searches_every_table():
    rec = Recognizer(_seed())
    rec.instances = InstanceAnalysis(rec.lexicon, incremental=False)
    rec.run(SEED_STREAMS[1])
    assert _derived(rec.instances) == 0 and rec.instances.counts["searched: switched off"] > 0


class _NoDirectLeaf(InstanceAnalysis):
    """Made wrong on purpose: the leaf never fills an open member directly."""

    def _fills(self, m, part, position, direct, *rest):
        return super()._fills(m, part, position, False, *rest)


class _NoLeafSubtree(InstanceAnalysis):
    """Made wrong on purpose: an open member never takes a subtree of the leaf alone."""

    def _fills(self, m, part, *rest):
        out = super()._fills(m, part, *rest)
        return out if part is not None else [f for f in out if f[0] == "root"]


class _NotReclassified(InstanceAnalysis):
    """Made wrong on purpose: a layer the leaf completes stays the frontier (the next layer out never comes)."""

    def _extend(self, *args):
        real = frontier.reclassified
        frontier.reclassified = lambda item, starts, k, parts: (
            item.mixed if item.mixed is not None else item.future, None)
        try:
            return super()._extend(*args)
        finally:
            frontier.reclassified = real


@pytest.mark.parametrize("wrong", [_NoDirectLeaf, _NoLeafSubtree, _NotReclassified])
def test_the_comparison_fails_when_the_derivation_is_made_wrong(wrong):
    """Each frontier case is needed: without it some table of the seed's streams differs from the searched one."""
    found = []
    for lexicon in (None, derive_recognition(_seed())):
        for actions in SEED_STREAMS:
            rec = Recognizer(_seed(), lexicon)
            rec.instances = wrong(rec.lexicon)
            rec.run(actions)
            found += _differences(rec)
    assert found


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_the_derived_tables_are_the_searched_ones(data):
    """On random recursive, hand-written, derived and open-parameter lexicons' runs, every table the incremental
    analysis built (derived or searched) equals the searched one, with as many derivations, and so does every
    group's analysis — also when each key is analysed cold, last first (its tables derived from those of
    its own subsets, not of the groups before it)."""
    domain, recognition, actions = draw_any_case(data)
    try:
        rec = Recognizer(domain, recognition, beam=100_000)
    except dsl.MgError:            # a lexicon the compiler refuses (E851 …): not what this test is about
        return
    rec.run(actions)
    assert not _differences(rec)
    cold = InstanceAnalysis(rec.lexicon)             # every key analysed first: its tables derived from scratch
    plain = InstanceAnalysis(rec.lexicon, incremental=False)
    done = list(dict.fromkeys((d[1], d[2] == d[3]) for key in rec._kinds for d in key
                              if d[0] == 0 and not any(p[0] == "?" for p in d[1].params)))
    for key in reversed(rec._kinds):
        assert cold.analyze(key) == plain.analyze(key), key
    # and the groups with one more complete root that ends after everything in them — a leaf, or a larger root
    # that starts anywhere before — of any category the run saw complete: what a key becomes is the
    # analysis's function of the key alone, whether or not this stream leads to it
    names = sorted(set(rec.lexicon.goals) | {d[1].name for key in rec._kinds for d in key})[:4]
    for key in rec._kinds[:40]:
        top = max(max(d[2:4]) if d[0] == 0 else max(d[2:6]) for d in key)
        for category, leaf in done[:6]:
            for start in ((top + 1,) if leaf else (0, top // 2 + 1, top)):
                grown = _with_root(key, category, start)
                if len(grown) <= 6:
                    assert cold.analyze(grown) == plain.analyze(grown), grown
                    canonical = cold._canonical(grown)[0]
                    for name in names:
                        assert _derived_table(cold, canonical, name) == _searched(plain, canonical, name), name
    assert not _differences_of(cold, plain)
