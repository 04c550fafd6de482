"""Graphviz DOT text for automata (Fig. 10 and Fig. 11 of seed 001 are drawn this way)."""
from __future__ import annotations

from dsl.automata.fa import Dfa, Nfa


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(automaton: Dfa | Nfa, name: str = "automaton") -> str:
    """DOT text: states as circles (accepting: double circles), an arrow into each start state,
    edges labelled by their symbols (ε for ε-moves), parallel edges merged into one comma-separated label."""
    if isinstance(automaton, Dfa):
        n, starts, accepting = automaton.n_states, {automaton.start}, automaton.accepting
        edges = list(automaton.edges())
    else:
        n, starts, accepting = automaton.n_states, automaton.starts, automaton.accepting
        edges = [(q, "ε" if s is None else s, d) for q, s, d in automaton.transitions]
    lines = [f"digraph {_quote(name)} {{", "  rankdir=LR;", '  node [shape=circle, fontname="Helvetica"];',
             '  edge [fontname="Helvetica"];']
    for q in range(n):
        shape = "doublecircle" if q in accepting else "circle"
        lines.append(f"  {q} [shape={shape}];")
    for q in sorted(starts):
        lines.append(f"  start{q} [shape=point];")
        lines.append(f"  start{q} -> {q};")
    merged: dict[tuple[int, int], list[str]] = {}
    for q, s, d in edges:
        merged.setdefault((q, d), []).append(s)
    for (q, d), labels in merged.items():
        lines.append(f"  {q} -> {d} [label={_quote(', '.join(labels))}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
