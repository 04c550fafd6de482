"""An automaton drawn as inline SVG without Graphviz: the layered drawing every report and notebook display
uses where ``dot`` is not installed (`verify.automaton_svg` prefers Graphviz when it is).

The drawing puts states in layers by breadth-first distance from the start, orders each layer by the
mean row of its predecessors (fewer crossings), and places every edge label where it overlaps no other label
and no state: it tries points along its edge from the middle outwards, then above and below them
(`automaton_layout` returns the boxes, so a test can check that no two overlap). Forward edges between neighbouring
layers are straight; edges that skip layers, stay in one or go back are arcs; a self-loop is a small loop
above its state. Good for the task automata of the seeds (Fig. 11 has 11 states); past a few dozen states the
transition tables of the reports are easier to read.
"""
from __future__ import annotations

from collections import deque
from html import escape
from typing import Iterable, NamedTuple

LAYER_GAP = 150
"""Least horizontal distance between layers (px); longer labels widen it (up to `MAX_LAYER_GAP`)."""
MAX_LAYER_GAP = 360
ROW_GAP = 70
RADIUS = 16
MARGIN = 40
CHAR_WIDTH = 6.5
"""Width of one label character at font-size 10 (px, generous for sans-serif: boxes err on the large side)."""
LABEL_HEIGHT = 12
MAX_LABEL = 48
"""Labels longer than this many characters are cut with ``…`` (the full text is the label's tooltip)."""
HALO = 'paint-order="stroke" stroke="#fff" stroke-width="3"'
"""Edge labels get a white outline so that they stay readable where they cross a line."""


class Box(NamedTuple):
    """An axis-aligned box: left, top, right, bottom (px)."""

    x0: float
    y0: float
    x1: float
    y1: float

    def overlaps(self, other: "Box") -> bool:
        return self.x0 < other.x1 and other.x0 < self.x1 and self.y0 < other.y1 and other.y0 < self.y1


class Label(NamedTuple):
    """An edge label: its text (as shown), full text, anchor point (text-anchor middle, baseline) and box."""

    text: str
    full: str
    x: float
    y: float
    box: Box


class Layout(NamedTuple):
    """Where everything goes: state → centre, the edges' SVG elements, the labels, and the canvas (its top-left
    corner `x0`, `y0` and its size: the SVG's viewBox)."""

    states: dict[int, tuple[float, float]]
    edges: list[str]
    labels: list[Label]
    x0: float
    y0: float
    width: float
    height: float


def layers(n_states: int, start: int, edges: Iterable[tuple[int, str, int]]) -> dict[int, tuple[int, int]]:
    """State → (layer, row): layer = breadth-first distance from `start` (unreachable states last); rows ordered
    by the mean row of each state's predecessors in earlier layers."""
    edges = list(edges)
    succ: dict[int, list[int]] = {}
    pred: dict[int, list[int]] = {}
    for s, _, d in edges:
        succ.setdefault(s, []).append(d)
        pred.setdefault(d, []).append(s)
    depth = {start: 0} if 0 <= start < n_states else {}
    queue = deque(depth)
    while queue:
        q = queue.popleft()
        for d in sorted(succ.get(q, [])):
            if d not in depth:
                depth[d] = depth[q] + 1
                queue.append(d)
    last = max(depth.values(), default=-1) + 1
    by_layer: dict[int, list[int]] = {}
    for q in range(n_states):
        by_layer.setdefault(depth.get(q, last), []).append(q)
    row: dict[int, float] = {}
    for layer in sorted(by_layer):
        def barycentre(q: int) -> tuple[float, int]:
            before = [row[p] for p in pred.get(q, ()) if p in row and depth.get(p, last) < layer]
            return (sum(before) / len(before) if before else float("inf"), q)
        by_layer[layer].sort(key=barycentre)
        for i, q in enumerate(by_layer[layer]):
            row[q] = i
    return {q: (layer, i) for layer, qs in by_layer.items() for i, q in enumerate(qs)}


def _label_text(symbols: list[str]) -> tuple[str, str]:
    full = ", ".join(symbols)
    return (full if len(full) <= MAX_LABEL else full[:MAX_LABEL - 1] + "…"), full


def automaton_layout(n_states: int, start: int, accepting: Iterable[int], edges: Iterable[tuple[int, str, int]]) -> Layout:
    """Positions of states and labels (no two labels overlap, no label covers a state) and the edge paths."""
    edges = list(edges)
    where = layers(n_states, start, edges)
    merged: dict[tuple[int, int], list[str]] = {}
    for s, sym, d in edges:
        merged.setdefault((s, d), []).append(sym)
    texts = {key: _label_text(syms) for key, syms in merged.items()}
    longest = max((len(t) for t, _ in texts.values()), default=0)
    gap = min(MAX_LAYER_GAP, max(LAYER_GAP, longest * CHAR_WIDTH + 2 * RADIUS + 30))
    rows: dict[int, int] = {}
    for layer, r in where.values():
        rows[layer] = max(rows.get(layer, 0), r + 1)
    tallest = max(rows.values(), default=1)
    top = MARGIN + 50  # room for the self-loops of the first row

    def pos(q: int) -> tuple[float, float]:
        layer, r = where[q]
        offset = (tallest - rows[layer]) * ROW_GAP / 2
        return MARGIN + 40 + layer * gap, top + offset + r * ROW_GAP

    states = {q: pos(q) for q in range(n_states)}
    taken = [Box(x - RADIUS - 2, y - RADIUS - 2, x + RADIUS + 2, y + RADIUS + 2) for x, y in states.values()]
    paths: list[str] = []
    labels: list[Label] = []

    def place(text: str, full: str, points: list[tuple[float, float]]) -> None:
        w = len(text) * CHAR_WIDTH + 4
        candidates = []
        for x, y in points:
            for dy in (-4, LABEL_HEIGHT + 2, -LABEL_HEIGHT - 6, 2 * LABEL_HEIGHT + 4, -2 * LABEL_HEIGHT - 8):
                candidates.append((x, y + dy))
        best = None
        for x, y in candidates:
            box = Box(x - w / 2, y - LABEL_HEIGHT + 2, x + w / 2, y + 3)
            clashes = sum(box.overlaps(b) for b in taken)
            if best is None or clashes < best[0]:
                best = (clashes, x, y, box)
            if clashes == 0:
                break
        if best[0]:  # everything near the edge is taken: go below the drawing's lowest box
            x = best[1]
            y = max(b.y1 for b in taken) + LABEL_HEIGHT + 2
            best = (0, x, y, Box(x - w / 2, y - LABEL_HEIGHT + 2, x + w / 2, y + 3))
        _, x, y, box = best
        taken.append(box)
        labels.append(Label(text, full, x, y, box))

    for (s, d), _ in sorted(merged.items()):
        text, full = texts[(s, d)]
        (x1, y1), (x2, y2) = states[s], states[d]
        if s == d:
            paths.append(f'<path d="M {x1 - 8:.1f} {y1 - RADIUS + 2:.1f} C {x1 - 25:.1f} {y1 - 55:.1f} '
                         f'{x1 + 25:.1f} {y1 - 55:.1f} {x1 + 8:.1f} {y1 - RADIUS + 2:.1f}" fill="none" '
                         f'stroke="#333" marker-end="url(#arrow)"/>')
            place(text, full, [(x1, y1 - 48), (x1, y1 - 62)])
            continue
        dx, dy = x2 - x1, y2 - y1
        length = max((dx * dx + dy * dy) ** 0.5, 1e-9)
        ux, uy = dx / length, dy / length
        sx, sy, ex, ey = x1 + ux * RADIUS, y1 + uy * RADIUS, x2 - ux * RADIUS, y2 - uy * RADIUS
        if where[d][0] == where[s][0] + 1:
            paths.append(f'<line x1="{sx:.1f}" y1="{sy:.1f}" x2="{ex:.1f}" y2="{ey:.1f}" stroke="#333" '
                         f'marker-end="url(#arrow)"/>')

            def point(t: float) -> tuple[float, float]:
                return sx + t * (ex - sx), sy + t * (ey - sy)
        else:
            bend = 0.25 * length + 20
            cx, cy = (sx + ex) / 2 + uy * bend, (sy + ey) / 2 - ux * bend
            paths.append(f'<path d="M {sx:.1f} {sy:.1f} Q {cx:.1f} {cy:.1f} {ex:.1f} {ey:.1f}" fill="none" '
                         f'stroke="#333" marker-end="url(#arrow)"/>')

            def point(t: float, cx=cx, cy=cy) -> tuple[float, float]:
                a, b, c = (1 - t) ** 2, 2 * t * (1 - t), t * t
                return a * sx + b * cx + c * ex, a * sy + b * cy + c * ey
        place(text, full, [point(t) for t in (0.5, 0.4, 0.6, 0.3, 0.7, 0.22, 0.78)])
    x0 = min(0.0, min((b.x0 for b in taken), default=0) - 8)
    y0 = min(0.0, min((b.y0 for b in taken), default=0) - 8)
    rightmost = max((b.x1 for b in taken), default=0)
    lowest = max((b.y1 for b in taken), default=0)
    width = max(MARGIN * 2 + 80 + max((l for l, _ in where.values()), default=0) * gap, rightmost + MARGIN) - x0
    height = max(top + (tallest - 1) * ROW_GAP + RADIUS + MARGIN, lowest + MARGIN / 2) - y0
    return Layout(states, paths, labels, x0, y0, width, height)


def automaton_drawing(n_states: int, start: int, accepting: Iterable[int], edges: Iterable[tuple[int, str, int]],
           title: str = "") -> str:
    """The automaton as a standalone ``<svg>`` element (labels escaped).

    >>> svg = automaton_drawing(2, 0, {1}, [(0, "a", 1)])
    >>> svg.startswith("<svg") and svg.count("<circle") == 3
    True
    """
    accepting = set(accepting)
    lay = automaton_layout(n_states, start, accepting, edges)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="dfa" width="{lay.width:.0f}" '
           f'height="{lay.height:.0f}" viewBox="{lay.x0:.0f} {lay.y0:.0f} {lay.width:.0f} {lay.height:.0f}" '
           'font-family="sans-serif" '
           f'font-size="10" role="img" aria-label="{escape(title or "automaton")}">',
           '<defs><marker id="arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" markerHeight="7" '
           'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="#333"/></marker></defs>']
    out.extend(lay.edges)
    for lab in lay.labels:
        tip = f"<title>{escape(lab.full)}</title>" if lab.full != lab.text else ""
        out.append(f'<text class="label" x="{lab.x:.1f}" y="{lab.y:.1f}" text-anchor="middle" {HALO}>'
                   f'{tip}{escape(lab.text)}</text>')
    for q, (x, y) in sorted(lay.states.items()):
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{RADIUS}" fill="#fff" stroke="#222"/>')
        if q in accepting:
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{RADIUS - 4}" fill="none" stroke="#222"/>')
        out.append(f'<text x="{x:.1f}" y="{y + 4:.1f}" text-anchor="middle" class="state">{q}</text>')
        if q == start:
            out.append(f'<line x1="{x - RADIUS - 26:.1f}" y1="{y:.1f}" x2="{x - RADIUS:.1f}" y2="{y:.1f}" '
                       f'stroke="#333" marker-end="url(#arrow)"/>')
    out.append("</svg>")
    return "\n".join(out)
