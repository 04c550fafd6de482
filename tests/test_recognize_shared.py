"""Explanations built from one change of a group hold one group object (docs/recognition.md, "Packing"): the
next step finds that group's changes once for all of them, as it does for the groups they left untouched."""
from __future__ import annotations

import random

from dsl.recognize import Recognizer
from dsl.recognize.explain import Move
from recognize_support import interleaved, LEXICONS


def _groups(state):
    return [g for c in state.components for _, e in c.explanations for g in e.groups]


def test_explanations_built_from_one_placing_share_its_group():
    """Groups with the very same roots tuple (made once, by one placing) are one object; and it happens: some
    step builds several explanations from one placing (without the sharing each got a group of its own)."""
    domain, lexicon = LEXICONS["derived, all methods"]
    shared = 0
    for seed in range(4):
        rec = Recognizer(domain, lexicon)
        state = rec.initial()
        for i, text in enumerate(interleaved(random.Random(seed), ("block1", "block2"), 3)):
            state = rec.observe(state, rec.parse(text, i))
            by_roots: dict[int, list] = {}
            for g in _groups(state):
                by_roots.setdefault(id(g.roots), []).append(g)
            for gs in by_roots.values():
                assert all(g is gs[0] for g in gs)
                shared += len(gs) > 1
    assert shared


def test_a_step_searches_an_explanation_only_when_it_holds_two_groups_not_seen_yet(monkeypatch):
    """`classes.classes` gives an explanation whose groups the step has searched (all but one) its changes
    from what it kept of them: `explain.blocks` runs for fewer explanations than the step extends (it ran for
    each one before), and the classes are those of searching each one (`test_recognize_step`'s checked
    recognizer compares them on every step)."""
    import dsl.recognize.classes as classes

    searched, extended = [], []
    blocks, known = classes.blocks, classes._known

    def counting_blocks(*args):
        searched.append(1)
        return blocks(*args)

    def counting_known(*args):
        extended.append(1)
        return known(*args)

    monkeypatch.setattr(classes, "blocks", counting_blocks)
    monkeypatch.setattr(classes, "_known", counting_known)
    domain, lexicon = LEXICONS["derived, all methods"]
    rec = Recognizer(domain, lexicon)
    state = rec.initial()
    for i, text in enumerate(interleaved(random.Random(2), ("block1", "block2", "block3"), 3)):
        state = rec.observe(state, rec.parse(text, i))
    assert extended and len(searched) < len(extended) / 2


def test_the_kept_changes_merged_are_the_search_of_each_explanation(monkeypatch):
    """What `classes._known` gives an explanation — the new group's changes and each admitted group's, kept per
    (group object, position, multiplicity) and merged by choice then position — is what `explain.blocks`
    finds for it, block by block in the same order, each placing with its `Move.delta`; and the kept blocks
    are reused (explanations holding one group at one position share them). (Several admitted groups, merged
    by a sort, arise in the IPC domains; `test_recognize_step`'s random lexicons compare the classes with
    searching each explanation there.)"""
    import dsl.recognize.classes as classes

    known = classes._known
    compared, reused = [0], [0]

    def shown(found):
        return [(gi, mult, k, [(p.key, p.log_weight, p.kid, p.finished, p.closed) for p in placings])
                for gi, mult, placings, k in found]

    def checked_known(parent, chosen, reading, constants, weigh, inert, admits, memo, shared):
        before = len(shared.blocks)
        found = known(parent, chosen, reading, constants, weigh, inert, admits, memo, shared)
        if found is not None:
            reference = classes.blocks(parent, chosen, reading, constants, weigh, inert, True, admits, memo)
            assert shown((b[2], b[3], [p for _, p in b[4]], b[0]) for b in found) == shown(reference)
            assert all(d == Move(b[2], p, b[3]).delta(parent, shared.log_p) for b in found for d, p in b[4])
            compared[0] += 1
            reused[0] += bool(found) and len(shared.blocks) == before and any(b[2] is not None for b in found)
        return found

    monkeypatch.setattr(classes, "_known", checked_known)
    for name in ("derived, all methods", "hand-written"):
        domain, lexicon = LEXICONS[name]
        for seed in range(3):
            rec = Recognizer(domain, lexicon)
            state = rec.initial()
            for i, text in enumerate(interleaved(random.Random(seed), ("block1", "block2", "block3"), 3)):
                state = rec.observe(state, rec.parse(text, i))
    assert compared[0] and reused[0]
