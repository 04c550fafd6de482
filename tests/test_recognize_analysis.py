"""The instance analysis on recursive lexicons (`dsl.recognize.instances`, docs/recognition.md "The exact
semantics"): tables are built on demand per (subset of a group's roots, category name), and a unary chain at
one subset — ``B(o) : S(o)\\S(o)``, or through another name, ``D(o) : T(o)\\S(o)`` with ``E(o) : S(o)\\T(o)`` —
asks for a table still being built. The exhaustive reference needs a lexicon without recursion, so here: a
worked example checked by hand, and the property that what a group can become does not depend on which
groups were analysed before it (tables cached across groups, including those that read an unfinished one, are
the same as a fresh analysis's)."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dsl
import grammars
from dsl.recognize import Recognizer, derive_recognition
from dsl.recognize.instances import InstanceAnalysis
from recognize_strategies import hand_written, method_domains, recursive_lexicons, streams

def _source(entries: str, goals: str) -> str:
    """A domain over one kind of object whose operators are the actions the recognition `entries` name."""
    actions = sorted({line.split("(")[0].strip() for line in entries.strip().splitlines()})
    return ("domain loops\ntypes object\nobjects p, q: object\n"
            + "".join(f"operator {a}(o: object)\n" for a in actions)
            + "recognize\n" + "".join(f"  {line.strip()}\n" for line in entries.strip().splitlines())
            + f"  goals {goals}\n")


LOOPS = _source(r"""
A(o) : S(o)
B(o) : S(o) \ S(o)
C(o) : G(o) \ S(o)
D(o) : T(o) \ S(o)
E(o) : S(o) \ T(o)
""", "G")


def _pending(report):
    return [(p.goal, p.missing, p.next, round(p.probability, 9)) for p in report.pending]


def test_unary_cycles_through_one_and_two_names():
    """G → S C, S → A | S B | T E, T → S D: after A, an S is observed; what may come next is B (S → S B), C
    (G's own anchor) and D — the last only through the cycle S → T → S (a future E node over a future D node
    over the observed S). After A D it is E; after A D E the same as after A."""
    rec = Recognizer(dsl.loads(LOOPS))
    after_a = [("G(p)", ("C(p)",), ("B(p)", "C(p)", "D(p)"), 1.0)]
    reports = rec.run(["A(p)", "D(p)", "E(p)", "B(p)", "C(p)"])
    assert _pending(reports[0]) == after_a
    assert _pending(reports[1]) == [("G(p)", ("E(p)", "C(p)"), ("E(p)",), 1.0)]
    assert _pending(reports[2]) == after_a and _pending(reports[3]) == after_a
    assert [c.task for c in reports[4].completed] == ["G(p)"] and not reports[4].pending
    assert not any(r.rejected for r in reports) and all(r.explanations == 1 for r in reports)
    assert Recognizer(dsl.loads(LOOPS)).run(["A(p)", "E(p)"])[1].rejected      # E needs a T before it


CYCLE = _source(r"""
A(o) : S(o)
F(o) : S(o) \ U(o)
B(o) : S(o) \ S(o)
C(o) : G(o) \ S(o)
D(o) : T(o) \ S(o)
E(o) : U(o) \ T(o)
X(o) : H(o) \ T(o)
""", "G, H")


def test_a_table_that_read_an_unfinished_one_is_built_again():
    """S → A | U F | S B, T → S D, U → T E, G → S C, H → T X. Analysing G after A, the table of T (at the one
    observed S) is first built while S's is unfinished — before S → S B is in it — so it must not be kept
    as it is: H, asked for next, would then miss B (H → T X, T → S D, S → S B). Checked by hand; the code
    before the demand-driven analysis (bottom-up over every category) gave the same."""
    reports = Recognizer(dsl.loads(CYCLE)).run(["A(p)", "D(p)"])
    assert _pending(reports[0]) == [("G(p)", ("C(p)",), ("B(p)", "C(p)", "D(p)"), 0.5),
                                    ("H(p)", ("D(p)", "X(p)"), ("B(p)", "D(p)"), 0.5)]
    assert _pending(reports[1]) == [("G(p)", ("E(p)", "F(p)", "C(p)"), ("E(p)",), 0.5),
                                    ("H(p)", ("X(p)",), ("E(p)", "X(p)"), 0.5)]


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_a_group_analysed_afresh_or_after_others_is_the_same(data):
    domain, objects = data.draw(recursive_lexicons())
    try:
        rec = Recognizer(domain, beam=100_000)
    except dsl.MgError:            # a lexicon the compiler refuses (E851 …): not what this test is about
        return
    actions = data.draw(streams(objects, 6))
    rec.run(actions)
    keys = list(rec._kinds)
    backwards = InstanceAnalysis(rec.lexicon)
    for key in reversed(keys):
        assert backwards.analyze(key) == rec.instances.analyze(key), key
    for key in keys:
        assert InstanceAnalysis(rec.lexicon).analyze(key) == rec.instances.analyze(key), key


def test_a_leaf_joined_to_a_group_gets_the_key_group_key_gives():
    """`Recognizer._weigh` derives the key of a group with the latest observation's leaf after it from the
    group's key (`key_with_leaf`) instead of ranking every root again; on the seed's domain and on the loops
    above, every derived key equals `group_key` of the roots."""
    from dsl.recognize.keys import group_key

    checked = []

    class Checking(Recognizer):
        def _weigh(self, roots, joined=None):
            out = super()._weigh(roots, joined)
            if joined is not None:
                assert out[0] == group_key(roots)
                checked.append(out[0])
            return out

    Checking(dsl.loads(LOOPS)).run(["A(p)", "D(p)", "E(p)", "B(p)", "C(p)", "A(q)", "B(q)", "B(p)"])
    seed = dsl.load(grammars.path("pick_up.mg"))
    Checking(seed).run(["GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)",
                        "MOVE_HAND_UP(block1)"])
    assert checked


class _Everything(frozenset):
    """A set of names that holds every name: the analysis's pruning by names (`_covers`) then cuts nothing."""

    def __contains__(self, name) -> bool:
        return True


class _Unpruned(InstanceAnalysis):
    """The analysis without its necessary conditions on names and layers (`_covers`, `_may_layer`): what it
    computes is what the pruned analysis must compute."""

    def _covers(self, members):
        return (_Everything(),) * (len(members) + 1)

    def _layer_facts(self, e):
        inner, productive, own = super()._layer_facts(e)
        return tuple(_Everything() for _ in inner), productive, own

    def _may_layer(self, e, kinds):
        return True


def _same_as_unpruned(rec, actions):
    rec.run(actions)
    plain = _Unpruned(rec.lexicon)
    for key in rec._kinds:
        assert plain.analyze(key) == rec.instances.analyze(key), key


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_the_pruned_analysis_is_the_plain_one(data):
    """The distribution's cuts (a root no later member can take, the subsets a member must and may take) and
    the layers' fit (`_may_layer`) are necessary conditions only: on random recursive and hand-written
    lexicons and on lexicons derived from random partially ordered methods, every group a run analysed gets
    what the analysis without them gives."""
    kind = data.draw(st.sampled_from(("recursive", "hand-written", "derived")))
    if kind == "recursive":
        domain, objects = data.draw(recursive_lexicons())
        recognition = None
    elif kind == "hand-written":
        domain, objects = data.draw(hand_written())
        recognition = None
    else:
        domain, objects = data.draw(method_domains())
        recognition = derive_recognition(domain)
    try:
        rec = Recognizer(domain, recognition, beam=100_000)
    except dsl.MgError:            # a lexicon the compiler refuses (E851 …): not what this test is about
        return
    _same_as_unpruned(rec, data.draw(streams(objects, 6)))
