"""The leaves of the instance analysis ask each question once (docs/recognition.md, "The exact semantics"):
`frontier.Extending._extend` asks `_fills` once per (member name, part's subset, position, direct, start bound)
when the table it reads is final, and `lexicon.lemma` keeps the lemma of an atom per set of constants. Both are
compared with the analysis that asks every time: the same reports, tables and derivations."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dsl
import dsl.recognize.lexicon as lexicon
from dsl.core import Atomic
from dsl.recognize import Recognizer, derive_recognition
from dsl.recognize.instances import InstanceAnalysis
from recognize_strategies import draw_any_case
from test_recognize_incremental import SEED_STREAMS, _seed
from test_recognize_shortcuts import CASES, _derivations


class _AskedEveryTime(InstanceAnalysis):
    """`_extend` without its answers kept: `_fills` asked for every member of every derivation, as before."""

    def _kept_fills(self, kept, ask, m, part, position, direct, h, latest, after, built, roots):
        return self._fills(m, part, position, direct, h, latest, after, built, roots)


def _counted(analysis):
    """`analysis` with its `_fills` calls counted (`analysis.asked`)."""
    analysis.asked = 0
    real = analysis._fills

    def fills(*args):
        analysis.asked += 1
        return real(*args)
    analysis._fills = fills
    return analysis


def _run(domain, recognition, actions, analysis) -> tuple:
    rec = Recognizer(domain, recognition, beam=100_000)
    rec.instances = _counted(analysis(rec.lexicon))
    reports = [r.to_json() for r in rec.run(actions)]
    a = rec.instances
    return a.asked, reports, a._tables, {k: _derivations(v) for k, v in a._items.items()}


def _cases():
    for domain, actions in CASES:
        yield domain, None, actions
    for actions in SEED_STREAMS:
        yield _seed(), None, actions
        yield _seed(), derive_recognition(_seed()), actions


def test_fills_are_asked_once_per_question_and_change_nothing():
    """On the worked cases and the seed's streams: the same reports, tables and derivations as asking every
    time, with fewer questions (fails without the kept answers: as many)."""
    kept = every = 0
    for domain, recognition, actions in _cases():
        mine = _run(domain, recognition, actions, InstanceAnalysis)
        theirs = _run(domain, recognition, actions, _AskedEveryTime)
        assert mine[1:] == theirs[1:]
        kept, every = kept + mine[0], every + theirs[0]
    assert 0 < kept < every


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(st.data())
def test_kept_fills_change_no_table(data):
    """On random recursive, hand-written, derived and open-parameter lexicons' runs: the same reports, tables and
    derivations with the answers kept as asking every time."""
    domain, recognition, actions = draw_any_case(data)
    try:
        Recognizer(domain, recognition, beam=100_000)
    except dsl.MgError:            # a lexicon the compiler refuses (E851 …): not what this test is about
        return
    assert _run(domain, recognition, actions, InstanceAnalysis)[1:] == \
        _run(domain, recognition, actions, _AskedEveryTime)[1:]


def test_a_lemma_is_kept_per_atom_and_is_the_renaming_in_order():
    constants = frozenset({"home"})
    a = Atomic("At", (), ("x", "home", "x", "y"))
    names: dict[str, str] = {}
    first = lexicon.lemma(a, constants, names)
    assert first == lexicon.renamed_in_order(a, constants.__contains__, "?_", {})
    assert names == {"x": "?_0", "y": "?_1"}
    again: dict[str, str] = {}
    assert lexicon.lemma(Atomic("At", (), ("x", "home", "x", "y")), constants, again) is first    # kept
    assert again == names
    shared = {"y": "?_0"}                     # a renaming shared with another atom: extended, not kept
    assert lexicon.lemma(a, constants, shared) == Atomic("At", (), ("?_1", "home", "?_1", "?_0"))
    assert shared == {"y": "?_0", "x": "?_1"}


def test_the_lemma_cache_is_bounded_and_changes_no_report(monkeypatch):
    cases = list(_cases())
    expected = [[r.to_json() for r in Recognizer(d, rec, beam=100_000).run(acts)] for d, rec, acts in cases]
    monkeypatch.setattr(lexicon, "MAX_LEMMAS", 2)
    lexicon._lemmas.clear()
    lexicon._lemma_count[0] = 0
    sizes = []
    real = lexicon.renamed_in_order

    def renamed(*args):
        sizes.append(sum(map(len, lexicon._lemmas.values())))
        return real(*args)
    monkeypatch.setattr(lexicon, "renamed_in_order", renamed)
    assert [[r.to_json() for r in Recognizer(d, rec, beam=100_000).run(acts)] for d, rec, acts in cases] == expected
    assert sizes and max(sizes) <= 2
