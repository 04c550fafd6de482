"""A replayed placing makes its roots only when an explanation is built from it (docs/recognition.md,
"Packing"), and they are exactly the roots replaying at once makes."""
from __future__ import annotations

import random

import dsl.recognize.explain as explain
from dsl.recognize import Recognizer
from recognize_support import interleaved, LEXICONS
from test_recognize_step import _shape


def test_a_replayed_placing_makes_its_roots_only_when_built(monkeypatch):
    """The lexicon derived from all three methods keeps many classes whose groups share a key (dangling
    GO_TOs): their changes are replayed, and most replays stand for a class another move already stands for,
    or one the beam cuts. Only the placings explanations are built from make their roots."""
    made, replays = [], []
    replayed, replay = explain._replayed, explain._replay

    def counting_replayed(*args):
        made.append(args)
        return replayed(*args)

    def counting_replay(*args):
        replays.append(args)
        return replay(*args)

    monkeypatch.setattr(explain, "_replayed", counting_replayed)
    monkeypatch.setattr(explain, "_replay", counting_replay)
    domain, lexicon = LEXICONS["derived, all methods"]
    rec = Recognizer(domain, lexicon, beam=8)
    state = rec.initial()
    for i, text in enumerate(interleaved(random.Random(3), ("block1", "block2", "block3"), 3)):
        state = rec.observe(state, rec.parse(text, i))
    assert replays and len(made) < len(replays)


def test_a_placing_replayed_later_has_the_roots_replaying_at_once_gives():
    """The roots a lazy placing makes are those `_replayed` makes of the same recipe at once."""
    domain, lexicon = LEXICONS["derived, all methods"]
    rec = Recognizer(domain, lexicon)
    state = rec.initial()
    lazy = []
    replay = explain._replay

    def keeping(*args):
        p = replay(*args)
        lazy.append((p, args))
        return p

    explain._replay = keeping
    try:
        for i, text in enumerate(interleaved(random.Random(5), ("block1", "block2"), 3)):
            state = rec.observe(state, rec.parse(text, i))
    finally:
        explain._replay = replay
    assert lazy
    for p, args in lazy:
        others, placed = explain._replayed(*args)
        assert tuple(map(_shape, p.roots)) == tuple(map(_shape, others + (placed,)))
        assert _shape(p.placed) == _shape(placed)
        assert len(p.others) == len(others) and all(x is y for x, y in zip(p.others, others))  # the group's own
