"""The first actions' caches are bounded (`dsl.recognize.first.MAX_CACHED`): emptied when full, they are
computed again when asked for, and the reports do not change."""
from __future__ import annotations

import dsl.recognize.first as first
from dsl.recognize import Recognizer, derive_recognition
from test_recognize_incremental import SEED_STREAMS, _seed
from test_recognize_shortcuts import CASES


def _reports(domain, recognition, actions) -> list:
    return [r.to_json() for r in Recognizer(domain, recognition, beam=100_000).run(actions)]


def test_full_caches_are_emptied_and_change_no_report(monkeypatch):
    cases = [(domain, None, actions) for domain, actions in CASES] + \
        [(_seed(), None, SEED_STREAMS[1]), (_seed(), derive_recognition(_seed()), SEED_STREAMS[1])]
    expected = [_reports(*case) for case in cases]
    monkeypatch.setattr(first, "MAX_CACHED", 2)
    sizes = []
    real = first.FirstActions.of

    def of(self, cat):
        out = real(self, cat)
        sizes.append(max(len(self._of), len(self._unbound)))
        return out
    monkeypatch.setattr(first.FirstActions, "of", of)
    assert [_reports(*case) for case in cases] == expected
    assert sizes and max(sizes) <= 2
