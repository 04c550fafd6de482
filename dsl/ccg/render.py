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

from dsl.ccg.chart import Derivation, postorder
from dsl.ccg.tokenize import Token

_GAP = 2


def _nodes(d: Derivation) -> list[tuple[Derivation, int]]:
    """Every internal node with its height (leaves are height 0), children before parents."""
    height: dict[int, int] = {}
    out: list[tuple[Derivation, int]] = []
    for node in postorder(d):
        if not node.children:
            height[id(node)] = 0
            continue
        h = height[id(node)] = 1 + max(height[id(c)] for c in node.children)
        out.append((node, h))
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
    """The leaves left to right, one per token (a unary rule above a leaf shares its span)."""
    seen, unique = set(), []
    for node in postorder(d):
        if not node.children and node.start not in seen:
            seen.add(node.start)
            unique.append(node)
    return unique


def derivation_to_json(d: Derivation, tokens: Sequence[Token]) -> dict:
    """``{"rule", "category", "logical_form", "span": [i, j], "text", "children"}``, token indices end-exclusive."""
    done: dict[int, dict] = {}
    for node in postorder(d):
        done[id(node)] = {
            "rule": node.rule,
            "category": str(node.category),
            "logical_form": format_term(node.lf),
            "span": [node.start, node.end],
            "text": " ".join(t.text for t in tokens[node.start:node.end]),
            "children": [done[id(c)] for c in node.children],
        }
    return done[id(d)]


def paraphrase(d: Derivation, tokens: Sequence[Token], start: str = "S") -> str:
    """The command with its constituents bracketed as this derivation groups them: tells readings apart.

    Brackets surround every multi-word constituent of an atomic category other than `start`
    (``pick up [[the block] [on [the table]]]``).
    """
    inner: dict[int, str] = {}  # each node's text as a part of a larger constituent
    for node in postorder(d):
        if not node.children:
            text = tokens[node.start].text
        elif len(node.children) == 1:
            text = inner[id(node.children[0])]
        else:
            text = " ".join(inner[id(c)] for c in node.children)
            name = getattr(node.category, "name", None)
            if name is not None and name != start and node.end - node.start > 1:
                text = f"[{text}]"
        inner[id(node)] = text
    top = d
    while len(top.children) == 1:  # unary rules above the whole command pass it on unbracketed
        top = top.children[0]
    if not top.children:
        return tokens[top.start].text
    return " ".join(inner[id(c)] for c in top.children)
