"""Repetition inference: a block repeated back to back in a demonstration becomes one-or-more.

``a b b b c`` → ``a b+ c``; ``a (x y) (x y) c`` → ``a (x y)+ c``. Each demonstration is scanned left to
right; at each position the shortest block that repeats immediately (at least `min_repeats` times) is
taken with its whole run. The generalization is the union of the rewritten demonstrations.
"""
from __future__ import annotations

from dsl.automata import Word
from dsl.automata import Plus, Regex, Sym, regex_concat, regex_union


def repetition_regex(word: Word, min_repeats: int = 2, max_block: int = 8) -> Regex:
    """`word` with every back-to-back run (≥ `min_repeats` copies of a block ≤ `max_block` long) as ``+``."""
    items: list[Regex] = []
    i, n = 0, len(word)
    while i < n:
        for m in range(1, min(max_block, (n - i) // min_repeats) + 1):
            block = word[i:i + m]
            count = 1
            while word[i + count * m:i + (count + 1) * m] == block:
                count += 1
            if count >= min_repeats:
                items.append(Plus(regex_concat(*map(Sym, block))))
                i += count * m
                break
        else:
            items.append(Sym(word[i]))
            i += 1
    return regex_concat(*items)


def repetitions(words: list[Word], min_repeats: int = 2, max_block: int = 8) -> Regex:
    """The union of the demonstrations with their repetitions generalized."""
    return regex_union(*(repetition_regex(w, min_repeats, max_block) for w in words))
