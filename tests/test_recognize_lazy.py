"""The step's cheaper bookkeeping (docs/recognition.md, "Packing"): a replayed placing makes its roots only
when an explanation is built from it, and a class is keyed by the numbers of its multisets (`pack.Signatures`)
— both exactly what making everything at once gives."""
from __future__ import annotations

import random

import dsl.recognize.explain as explain
from dsl.recognize import Recognizer
from dsl.recognize.explain import Explanation
from dsl.recognize.pack import Signatures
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


def test_signatures_number_what_signature_compares():
    """Equal signatures, equal numbers; a finished root or another multiset of keys, other numbers."""
    numbers = Signatures()
    a, b = Explanation(kinds=(1, 3)), Explanation(kinds=(1, 3), done_key=((("P", (), ()), 1),))
    assert numbers.of(a) == numbers.of(Explanation(kinds=(1, 3))) != numbers.of(b)
    assert numbers.of(b)[0] == numbers.of(a)[0] != numbers.of(Explanation(kinds=(1, 1, 3)))[0]


class _Colliding(Signatures):
    """Every multiset of group keys gets the same number: every class is told from the others by comparing
    multisets (`pack.Classes`)."""

    __slots__ = ()

    def _mix(self, kid: int) -> int:
        while len(self.mixed) <= kid:
            self.mixed.append(0)
        return 0


def _classes(state) -> list:
    return [(lw, n, e.kinds, e.done_key) for c in state.components
            for (lw, e), n in zip(c.explanations, c.counts or (1,) * len(c.explanations))]


def test_classes_whose_numbers_meet_are_told_apart_by_their_multisets():
    """With every multiset of keys numbered alike, the classes, their order, weights and counts, and the
    reports are those of the recognizer whose numbers tell them apart."""
    for domain, lexicon in (LEXICONS["derived, all methods"], LEXICONS["hand-written"]):
        fast, slow = Recognizer(domain, lexicon), Recognizer(domain, lexicon)
        slow._signatures = _Colliding()
        a, b = fast.initial(), slow.initial()
        for i, text in enumerate(interleaved(random.Random(11), ("block1", "block2", "block3"), 2)):
            a, b = fast.observe(a, fast.parse(text, i)), slow.observe(b, slow.parse(text, i))
            assert _classes(a) == _classes(b)
            assert fast.report(a).to_json() == slow.report(b).to_json()
