"""Printing CCG derivations in the seed's style (derivation (1) of Section IV), as JSON, and as paraphrases.

The text form stacks each combination under the words it spans, with the rule at the right end of the line
and the resulting category centred beneath::

     the    robot      grasp      the    block
    NP/N      N      (S\\NP)/NP   NP/N     N
    ------------->               ------------->
         NP                           NP
                    ----------------------------->
                                S\\NP
    ---------------------------------------------<
                          S
"""
from __future__ import annotations

from typing import Sequence

from dsl.core import format_term

from dsl.ccg.chart import Derivation
from dsl.ccg.tokenize import Token

_GAP = 2


def _nodes(d: Derivation) -> list[tuple[Derivation, int]]:
    """Every internal node with its height (leaves are height 0), children before parents."""
    out: list[tuple[Derivation, int]] = []

    def walk(node: Derivation) -> int:
        if not node.children:
            return 0
        h = 1 + max(walk(c) for c in node.children)
        out.append((node, h))
        return h

    walk(d)
    return out


def format_derivation(d: Derivation, tokens: Sequence[Token]) -> str:
    """The derivation as text in the seed's fraction style (see the module docstring)."""
    leaves = _leaves(d)
    widths = [max(len(tokens[leaf.start].text), len(str(leaf.category))) + _GAP for leaf in leaves]
    nodes = _nodes(d)
    for node, _ in nodes:  # widen the last column of a span whose category or rule would not fit
        need = max(len(str(node.category)) + _GAP, len(node.rule) + 4)
        have = sum(widths[node.start:node.end])
        if have < need:
            widths[node.end - 1] += need - have
    offsets = [0]
    for w in widths:
        offsets.append(offsets[-1] + w)
    total = offsets[-1]
    lines = [_row([(offsets[l.start], widths[l.start], tokens[l.start].text) for l in leaves], total),
             _row([(offsets[l.start], widths[l.start], str(l.category)) for l in leaves], total)]
    height = max((h for _, h in nodes), default=0)
    for level in range(1, height + 1):
        bars, labels = [' '] * total, []
        for node, h in nodes:
            if h != level:
                continue
            left, width = offsets[node.start], offsets[node.end] - offsets[node.start] - 1
            bar = "-" * max(1, width - len(node.rule)) + node.rule
            bars[left:left + len(bar)] = bar
            labels.append((left, width, str(node.category)))
        lines.append("".join(bars).rstrip())
        lines.append(_row(labels, total))
    return "\n".join(lines)


def _row(cells: list[tuple[int, int, str]], total: int) -> str:
    chars = [' '] * (total + 1)
    for left, width, text in cells:
        start = left + max(0, (width - len(text)) // 2)
        chars[start:start + len(text)] = text
    return "".join(chars).rstrip()


def _leaves(d: Derivation) -> list[Derivation]:
    if not d.children:
        return [d]
    out: list[Derivation] = []
    for c in d.children:
        out.extend(_leaves(c))
    seen, unique = set(), []
    for leaf in out:  # a unary rule above a leaf shares its span; keep one leaf per token
        if leaf.start not in seen:
            seen.add(leaf.start)
            unique.append(leaf)
    return unique


def derivation_to_json(d: Derivation, tokens: Sequence[Token]) -> dict:
    """``{"rule", "category", "logical_form", "span": [i, j], "text", "children"}``, token indices end-exclusive."""
    return {
        "rule": d.rule,
        "category": str(d.category),
        "logical_form": format_term(d.lf),
        "span": [d.start, d.end],
        "text": " ".join(t.text for t in tokens[d.start:d.end]),
        "children": [derivation_to_json(c, tokens) for c in d.children],
    }


def paraphrase(d: Derivation, tokens: Sequence[Token], start: str = "S") -> str:
    """The command with its constituents bracketed as this derivation groups them: tells readings apart.

    Brackets surround every multi-word constituent of an atomic category other than `start`
    (``pick up [[the block] [on [the table]]]``).
    """
    def walk(node: Derivation, top: bool) -> str:
        if not node.children:
            return tokens[node.start].text
        if len(node.children) == 1:
            return walk(node.children[0], top)
        text = " ".join(walk(c, False) for c in node.children)
        name = getattr(node.category, "name", None)
        if not top and name is not None and name != start and node.end - node.start > 1:
            return f"[{text}]"
        return text

    return walk(d, True)
