"""The incremental recognizer against a direct reading of DESIGN.md's "Plan recognition" (hypothesis).

Reference: observations S are recognized as X when some observation i ∈ S has a category with result X whose
leftward members take disjoint parts of S before i (layer j+1's parts all before layer j's) and whose
rightward members take parts after i (each layer after the one before), the parts and i covering S, each part
recognized as its member. No explanations, no increments: just the definition, by brute force.
"""
from __future__ import annotations

from functools import lru_cache
from itertools import product

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from dsl.core.category import Atomic, Functor, SetFunctor
from dsl.core.ir import Domain, Operator, RecEntry, Recognition
from dsl.recognize import Recognizer
from dsl.recognize.lexicon import compile_entry

NAMES = ("P", "Q")
ACTIONS = ("a", "b", "c")
ALL_ACTIONS = ("a", "b", "c", "d", "e")


@st.composite
def layers(draw, direction, max_layers):
    out = []
    for _ in range(draw(st.integers(0, max_layers))):
        out.append(tuple(Atomic(n) for n in draw(st.lists(st.sampled_from(NAMES), min_size=1, max_size=2))))
    return direction, out


@st.composite
def lexicons(draw):
    entries = []
    for action in ACTIONS:
        if draw(st.booleans()):
            entries.append(RecEntry(action, Atomic(draw(st.sampled_from(NAMES)))))     # a basic category
        for _ in range(draw(st.integers(1, 2))):
            cat = Atomic(draw(st.sampled_from(NAMES)))
            _, right = draw(layers("/", 1))
            _, left = draw(layers("\\", 2))
            for direction, group in (("/", list(reversed(right))), ("\\", list(reversed(left)))):
                for layer in group:
                    cat = Functor(cat, direction, layer[0]) if len(layer) == 1 else SetFunctor(cat, direction, layer)
            entries.append(RecEntry(action, cat))
    return tuple(dict.fromkeys(entries))


def reference(entries, seq):
    """Categories that cover the whole of `seq` by the definition above."""
    compiled = [compile_entry(e, []) for e in entries]

    @lru_cache(maxsize=None)
    def recog(part: frozenset, name: str) -> bool:
        for i in part:
            for e in compiled:
                if e.action != seq[i] or e.result.name != name:
                    continue
                rest = part - {i}
                if fill(rest, [(l, "left") for l in e.left] + [(r, "right") for r in e.right], i, i, None):
                    return True
        return False

    def fill(rest, todo, anchor, right_bound, left_bound) -> bool:
        """Assign `rest` to the members of the remaining layers (left ones outermost first, then right)."""
        if not todo:
            return not rest
        (members, side), more = todo[0], todo[1:]
        if side == "left":
            upper = anchor if left_bound is None else left_bound
            pool = sorted(x for x in rest if x < upper)
        else:
            pool = sorted(x for x in rest if x > right_bound)
        for parts in _partitions(pool, len(members)):
            if any(not p for p in parts):
                continue
            if not all(recog(frozenset(p), m.name) for p, m in zip(parts, members)):
                continue
            used = frozenset(x for p in parts for x in p)
            lo, hi = min(used), max(used)
            if side == "left" and fill(rest - used, more, anchor, right_bound, lo):
                return True
            if side == "right" and fill(rest - used, more, anchor, hi, left_bound):
                return True
        return False

    everything = frozenset(range(len(seq)))
    return {n for n in {e.result.name for e in compiled} if recog(everything, n)}


def _partitions(pool, k):
    """Every way to give disjoint non-empty subsets of `pool` to k members (the rest stays unassigned)."""
    for labels in product(range(k + 1), repeat=len(pool)):
        parts = [[x for x, l in zip(pool, labels) if l == j + 1] for j in range(k)]
        yield parts


P, Q = Atomic("P"), Atomic("Q")
LAYERED = (RecEntry("a", P), RecEntry("b", Q), RecEntry("c", Functor(Functor(P, "\\", P), "\\", Q)),
           RecEntry("c", Functor(Functor(P, "/", P), "/", Q)), RecEntry("b", SetFunctor(Q, "/", (P, Q))))


R, S = Atomic("R"), Atomic("S")
NESTED = (RecEntry("c", Functor(Functor(P, "/", P), "/", Q)), RecEntry("a", Functor(Q, "/", R)),
          RecEntry("b", Functor(P, "/", S)), RecEntry("d", R), RecEntry("e", S))
CONSUMING = (RecEntry("a", R), RecEntry("c", Functor(P, "/", Q)), RecEntry("b", Functor(Q, "\\", R)))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(lexicons(), st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=5))
@example(LAYERED, ["b", "a", "c"])          # leftward layers out of order
@example(LAYERED, ["a", "b", "c"])
@example(LAYERED, ["c", "a", "b"])          # rightward layers out of order
@example(LAYERED, ["c", "b", "a"])
@example(LAYERED, ["b", "a", "b", "c", "a"])
@example(NESTED, ["c", "a", "b", "d", "e"])     # P starts inside Q: not after all of Q
@example(NESTED, ["c", "a", "d", "b", "e"])
@example(CONSUMING, ["a", "c", "b"])            # Q covers an observation before the anchor waiting for it
@example(CONSUMING, ["c", "a", "b"])
def test_incremental_recognizer_agrees_with_the_definition(entries, seq):
    """After every prefix, the categories covering it as one root are exactly the definition's."""
    domain = Domain("ref", operators=tuple(Operator(a) for a in ALL_ACTIONS),
                    recognition=Recognition(entries, NAMES))
    rec = Recognizer(domain, beam=1_000_000)
    state = rec.initial()
    for n, a in enumerate(seq, start=1):
        state = rec.observe(state, rec.parse(a + "()"))
        assert not state.approximate
        assert set(rec.complete_as(state)) == reference(entries, tuple(seq[:n]))
