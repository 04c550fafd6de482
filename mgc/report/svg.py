"""A DFA drawn as inline SVG without Graphviz: states in layers by breadth-first distance from the start.

Forward edges between neighbouring layers are straight; edges that skip layers, stay in one or go back are
arcs; a self-loop is a small circle above its state. Labels sit at each edge's middle. Good for the small
task automata of the demo (Fig. 11 has 11 states); `to_svg` refuses nothing, but past a few dozen states
the transition table of the report is easier to read.
"""
from __future__ import annotations

from collections import deque
from html import escape
from typing import Iterable

LAYER_GAP = 150
"""Horizontal distance between layers (px): room for a label such as ``1.0-0→0.0-0``."""
ROW_GAP = 70
RADIUS = 16
MARGIN = 40
HALO = 'paint-order="stroke" stroke="#fff" stroke-width="3"'
"""Edge labels get a white outline so that they stay readable where they cross a line."""


def layers(n_states: int, start: int, edges: Iterable[tuple[int, str, int]]) -> dict[int, tuple[int, int]]:
    """State → (layer, row): layer = breadth-first distance from `start` (unreachable states last)."""
    succ: dict[int, list[int]] = {}
    for s, _, d in edges:
        succ.setdefault(s, []).append(d)
    depth = {start: 0}
    queue = deque([start])
    while queue:
        q = queue.popleft()
        for d in sorted(succ.get(q, [])):
            if d not in depth:
                depth[d] = depth[q] + 1
                queue.append(d)
    last = max(depth.values(), default=0) + 1
    rows: dict[int, int] = {}
    where = {}
    for q in sorted(range(n_states), key=lambda q: (depth.get(q, last), q)):
        layer = depth.get(q, last)
        where[q] = (layer, rows.get(layer, 0))
        rows[layer] = rows.get(layer, 0) + 1
    return where


def to_svg(n_states: int, start: int, accepting: Iterable[int], edges: Iterable[tuple[int, str, int]],
           title: str = "") -> str:
    """The automaton as a standalone ``<svg>`` element (labels escaped)."""
    edges = list(edges)
    accepting = set(accepting)
    where = layers(n_states, start, edges)
    height_rows = {}
    for layer, row in where.values():
        height_rows[layer] = max(height_rows.get(layer, 0), row + 1)
    tallest = max(height_rows.values(), default=1)

    def pos(q: int) -> tuple[float, float]:
        layer, row = where[q]
        offset = (tallest - height_rows[layer]) * ROW_GAP / 2
        return MARGIN + 30 + layer * LAYER_GAP, MARGIN + 20 + offset + row * ROW_GAP

    width = MARGIN * 2 + 60 + max((l for l, _ in where.values()), default=0) * LAYER_GAP
    height = MARGIN * 2 + 40 + (tallest - 1) * ROW_GAP
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="dfa" width="{width:.0f}" height="{height:.0f}" '
           f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="sans-serif" font-size="10" role="img" aria-label="{escape(title or "automaton")}">',
           '<defs><marker id="arrow" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="7" markerHeight="7" '
           'orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="#333"/></marker></defs>']
    # merge parallel edges into one labelled edge
    merged: dict[tuple[int, int], list[str]] = {}
    for s, sym, d in edges:
        merged.setdefault((s, d), []).append(sym)
    for (s, d), syms in sorted(merged.items()):
        label = escape(", ".join(syms))
        (x1, y1), (x2, y2) = pos(s), pos(d)
        if s == d:
            out.append(f'<path d="M {x1 - 8:.1f} {y1 - RADIUS + 2:.1f} C {x1 - 25:.1f} {y1 - 55:.1f} '
                       f'{x1 + 25:.1f} {y1 - 55:.1f} {x1 + 8:.1f} {y1 - RADIUS + 2:.1f}" fill="none" '
                       f'stroke="#333" marker-end="url(#arrow)"/>')
            out.append(f'<text x="{x1:.1f}" y="{y1 - 50:.1f}" text-anchor="middle" {HALO}>{label}</text>')
            continue
        dx, dy = x2 - x1, y2 - y1
        length = max((dx * dx + dy * dy) ** 0.5, 1e-9)
        ux, uy = dx / length, dy / length
        sx, sy, ex, ey = x1 + ux * RADIUS, y1 + uy * RADIUS, x2 - ux * RADIUS, y2 - uy * RADIUS
        straight = where[d][0] == where[s][0] + 1
        if straight:
            out.append(f'<line x1="{sx:.1f}" y1="{sy:.1f}" x2="{ex:.1f}" y2="{ey:.1f}" stroke="#333" '
                       f'marker-end="url(#arrow)"/>')
            f = 0.35 if dy >= 0 else 0.65  # not the middle, where two crossing edges would share it
            mx, my = sx + f * (ex - sx), sy + f * (ey - sy) - 4
        else:
            bend = 0.25 * length + 20
            cx, cy = (sx + ex) / 2 + uy * bend, (sy + ey) / 2 - ux * bend
            out.append(f'<path d="M {sx:.1f} {sy:.1f} Q {cx:.1f} {cy:.1f} {ex:.1f} {ey:.1f}" fill="none" '
                       f'stroke="#333" marker-end="url(#arrow)"/>')
            mx, my = (sx + 2 * cx + ex) / 4, (sy + 2 * cy + ey) / 4 - 4
        out.append(f'<text x="{mx:.1f}" y="{my:.1f}" text-anchor="middle" {HALO}>{label}</text>')
    for q in range(n_states):
        x, y = pos(q)
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{RADIUS}" fill="#fff" stroke="#222"/>')
        if q in accepting:
            out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{RADIUS - 4}" fill="none" stroke="#222"/>')
        out.append(f'<text x="{x:.1f}" y="{y + 4:.1f}" text-anchor="middle" class="state">{q}</text>')
        if q == start:
            out.append(f'<line x1="{x - RADIUS - 26:.1f}" y1="{y:.1f}" x2="{x - RADIUS:.1f}" y2="{y:.1f}" '
                       f'stroke="#333" marker-end="url(#arrow)"/>')
    out.append("</svg>")
    return "\n".join(out)
