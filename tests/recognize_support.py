"""Test support for recognition: an independent enumerator of the action sequences of a task (every
linearization of every decomposition, ignoring the state), the sequences a recognizer accepts, and the seed's
pick-up domain over three blocks with its three lexicons and interleaved pick-up streams."""
from __future__ import annotations

import dataclasses
import random
from itertools import product

import dsl
import grammars
from dsl.core.ir import Domain
from dsl.recognize import derive_recognition, Recognizer

AMBIGUOUS = """
domain amb
operator A0()
recognize
  A0 : P
  A0 : Q
  goals P, Q
"""
"""Every A0 is a P or a Q: 2^n explanations of n observations in n + 1 packed classes (beam tests)."""


def _closure(pairs):
    closed = set(pairs)
    while True:
        more = {(a, d) for a, b in closed for c, d in closed if b == c} - closed
        if not more:
            return closed
        closed |= more


def _interleavings(parts, before):
    """Shuffles of the sequences `parts` in which part i's actions all precede part j's when (i, j) ∈ before."""
    out = set()

    def go(pos, acc):
        if all(p == len(s) for p, s in zip(pos, parts)):
            out.add(tuple(acc))
            return
        for j, s in enumerate(parts):
            if pos[j] == len(s):
                continue
            if any(pos[i] < len(parts[i]) for i, k in before if k == j):
                continue
            go(pos[:j] + (pos[j] + 1,) + pos[j + 1:], acc + [s[pos[j]]])

    go(tuple(0 for _ in parts), [])
    return out


def linearizations(domain: Domain, task: str, args: tuple[str, ...], max_len: int) -> set:
    """Every primitive sequence (``"A(x)"`` strings) of at most `max_len` actions that some decomposition of
    ``task(args)`` linearizes to (Definition 5: orderings carry over to all descendants; a method's variables
    the task does not bind take every object of their type, the state ignored); a method without
    subtasks linearizes to nothing, and the empty sequence is left out of the result. Recursion is cut by the
    length budget and, for a task reached again with the same budget, by iterating to the least fixpoint."""
    memo: dict = {}
    while True:
        before = {k: set(v) for k, v in memo.items()}
        result = _lin(domain, task, args, max_len, memo, set())
        if memo == before:
            return result - {()}


def _lin(domain, task, args, max_len, memo, visiting) -> set:
    if max_len < 0:
        return set()
    if task in domain.operator_map:
        return {(f"{task}({', '.join(args)})",)} if max_len >= 1 else set()
    key = (task, args, max_len)
    if key in visiting:
        return set(memo.get(key, set()))
    visiting.add(key)
    out = set(memo.get(key, set()))
    for m in domain.methods_by_task.get(task, ()):
        labels = [s.label for s in m.subtasks]
        index = {l: i for i, l in enumerate(labels)}
        before = {(index[a], index[b]) for a, b in _closure(m.order)}
        # the method's variables are its task's arguments and its parameters, whatever their names (one named
        # like an object is still a variable); those the task does not bind range over the objects of their type
        extra = [p for p in m.params if p.name not in m.task_args]
        for values in product(*(domain.objects_of_type(p.type) for p in extra)):
            env = dict(zip(m.task_args, args))
            env.update((p.name, v) for p, v in zip(extra, values))
            options = [sorted(_lin(domain, s.task, tuple(env.get(a, a) for a in s.args), max_len, memo, visiting))
                       for s in m.subtasks]
            for choice in product(*options):
                if sum(len(c) for c in choice) <= max_len:
                    out |= _interleavings(list(choice), before)
    visiting.discard(key)
    memo[key] = out
    return out


def accepted(rec: Recognizer, alphabet: list[str], max_len: int, category: str) -> set:
    """Every sequence over `alphabet` of at most `max_len` actions that `rec` explains entirely as one complete
    `category`. Prefixes nothing explains are not extended (no extension of them is explained either)."""
    out = set()
    observations = [rec.parse(a) for a in alphabet]

    def go(state, seq):
        if seq and category in rec.complete_as(state):
            out.add(tuple(seq))
        if len(seq) == max_len:
            return
        for text, obs in zip(alphabet, observations):
            nxt = rec.observe(state, obs)
            assert not nxt.approximate, "the beam cut: the enumeration would not be exact"
            if not nxt.rejected:
                go(nxt, seq + [text])

    go(rec.initial(), [])
    return out


def ground_actions(domain: Domain) -> list[str]:
    """Every ground action of the domain (operators applied to objects of fitting types)."""
    out = []
    for op in domain.operators:
        choices = [domain.objects_of_type(p.type) for p in op.params]
        for args in product(*choices):
            out.append(f"{op.name}({', '.join(args)})")
    return out


BLOCKS = ("block1", "block2", "block3")
STEPS = ("GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP")


def interleaved(rng: random.Random, blocks, rounds: int) -> list[str]:
    """`rounds` rounds of the seed's pick-up steps for each of `blocks` (GO_TO and SEARCH in either order),
    the blocks' streams interleaved at random."""
    out = []
    for _ in range(rounds):
        queues = [[f"{s}({b})" for s in (STEPS if rng.random() < 0.5 else (STEPS[1], STEPS[0]) + STEPS[2:])]
                  for b in blocks]
        while any(queues):
            out.append(rng.choice([q for q in queues if q]).pop(0))
    return out


def _pick_up(blocks=BLOCKS, methods=None):
    text = grammars.path("pick_up.mg").read_text(encoding="utf-8")
    d = dsl.loads(text.replace("objects block1: block;", f"objects {', '.join(blocks)}: block;"), path="p.mg")
    if methods is not None:
        d = dataclasses.replace(d, methods=tuple(m for m in d.methods if m.name in methods))
    return d


DOMAIN = _pick_up()
SEED_ONLY = _pick_up(methods=("m_pickup", "m_grasp"))
LEXICONS = {"hand-written": (DOMAIN, None), "derived, seed methods": (SEED_ONLY, derive_recognition(SEED_ONLY)),
            "derived, all methods": (DOMAIN, derive_recognition(DOMAIN))}
