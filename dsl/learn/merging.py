"""Generalization by state merging: k-tails, RPNI and EDSM (the seed's future work, Section VII).

All three start from the prefix tree of the demonstrations and merge states:

- **k-tails** (Biermann & Feldman 1972): prefix-tree states with the same *k-tail* — the set of words of
  length ≤ k that lead from the state to the end of a demonstration — become one state. Positive
  demonstrations only; larger k generalizes less (k ≥ the longest demonstration gives the seed's DFA).
- **RPNI** (Oncina & García 1992): red-blue merging on the augmented prefix tree of positive *and
  negative* demonstrations. The least blue state (in length-lexicographic order of its prefix) is merged
  with the first red state it is compatible with (folding keeps the automaton deterministic; a merge is
  refused when it would accept a negative demonstration), or becomes red. Identifies every regular
  language in the limit; from a characteristic sample it returns exactly the target's minimal DFA.
- **EDSM** (Lang, Pearlmutter & Price 1998): the same red-blue frame, but the merge made is the one with
  the most evidence — the number of positive/positive and negative/negative state pairs the fold
  identifies — after promoting any blue state that merges with no red one.
"""
from __future__ import annotations

from dataclasses import dataclass

from dsl.automata import Dfa, Nfa, determinize, minimize
from dsl.automata import Word

UNKNOWN, ACCEPT, REJECT = 0, 1, 2


@dataclass
class _Tree:
    """Augmented prefix tree, mutable while merging (local to this module; results are frozen `Dfa`s)."""

    trans: list[dict[str, int]]
    label: list[int]


def prefix_tree(positive: list[Word], negative: list[Word] = ()) -> _Tree:
    """Nodes numbered in length-lexicographic order of their prefixes (breadth first by sorted symbol).

    Built by walking each word down a trie and numbering the trie breadth first: time linear in the
    symbols (times the log of a node's branching), whatever the words' lengths."""
    children: list[dict[str, int]] = [{}]
    ends: dict[Word, int] = {}
    for w in dict.fromkeys([*positive, *negative]):
        node = 0
        for s in w:
            nxt = children[node].get(s)
            if nxt is None:
                nxt = children[node][s] = len(children)
                children.append({})
            node = nxt
        ends[w] = node
    order = [0]
    renumber = {0: 0}
    for node in order:  # breadth first, symbols ascending: length-lexicographic order of the prefixes
        for s in sorted(children[node]):
            renumber[children[node][s]] = len(order)
            order.append(children[node][s])
    trans: list[dict[str, int]] = [{s: renumber[d] for s, d in sorted(children[q].items())} for q in order]
    label = [UNKNOWN] * len(order)
    for w in negative:
        label[renumber[ends[w]]] = REJECT
    for w in positive:
        if label[renumber[ends[w]]] == REJECT:
            raise ValueError(f"demonstration {' '.join(w) or 'ε'} is both positive and negative")
        label[renumber[ends[w]]] = ACCEPT
    return _Tree(trans, label)


def _to_dfa(tree: _Tree, alphabet: tuple[str, ...], alive: set[int] | None = None) -> Dfa:
    nodes = sorted(alive) if alive is not None else list(range(len(tree.trans)))
    renumber = {q: i for i, q in enumerate(nodes)}
    edges = [(renumber[q], s, renumber[d]) for q in nodes for s, d in tree.trans[q].items()]
    accepting = [renumber[q] for q in nodes if tree.label[q] == ACCEPT]
    return minimize(Dfa.from_edges(alphabet, len(nodes), renumber[0], accepting, edges))


# ----------------------------------------------------------------------------------------------- k-tails


def k_tails(positive: list[Word], k: int = 2, alphabet=()) -> Dfa:
    """Merge prefix-tree states with equal k-tails; the quotient NFA is determinized and minimized."""
    tree = prefix_tree(positive)
    n = len(tree.trans)
    tails: list[frozenset[Word]] = [frozenset()] * n
    # tails of depth j from those of depth j-1: bottom-up in reverse node order (children have larger ids)
    by_depth: list[frozenset[Word]] = [frozenset({()}) if tree.label[q] == ACCEPT else frozenset()
                                       for q in range(n)]
    current = by_depth
    for _ in range(k):
        nxt = list(by_depth)
        for q in range(n):
            extra = {(s,) + w for s, d in tree.trans[q].items() for w in current[d]}
            if extra:
                nxt[q] = by_depth[q] | extra
        current = nxt
    tails = current
    classes: dict[frozenset[Word], int] = {}
    cls = [classes.setdefault(t, len(classes)) for t in tails]
    edges = {(cls[q], s, cls[d]) for q in range(n) for s, d in tree.trans[q].items()}
    alpha = tuple(sorted(set(alphabet) | {s for _, s, _ in edges}))
    nfa = Nfa(len(classes), alpha, frozenset({cls[0]}),
              frozenset(cls[q] for q in range(n) if tree.label[q] == ACCEPT), tuple(sorted(edges)))
    return minimize(determinize(nfa))


# ----------------------------------------------------------------------------------------------- red-blue


class _Merger:
    """Merge-and-fold on the tree with an undo log, so a refused merge costs only what it touched."""

    def __init__(self, tree: _Tree):
        self.t = tree
        self.log: list[tuple] = []

    def _set_trans(self, q: int, s: str, d: int) -> None:
        self.log.append(("t", q, s, self.t.trans[q].get(s)))
        self.t.trans[q][s] = d

    def _set_label(self, q: int, value: int) -> None:
        self.log.append(("l", q, self.t.label[q]))
        self.t.label[q] = value

    def undo(self, mark: int) -> None:
        while len(self.log) > mark:
            entry = self.log.pop()
            if entry[0] == "t":
                _, q, s, old = entry
                if old is None:
                    del self.t.trans[q][s]
                else:
                    self.t.trans[q][s] = old
            else:
                self.t.label[entry[1]] = entry[2]

    def merge(self, parent: int, symbol: str, red: int, blue: int) -> int | None:
        """Redirect ``parent -symbol-> blue`` to `red` and fold blue's subtree into red's states.

        Returns the evidence (pairs of equal known labels identified) or None on a conflict; the change
        stays applied, call `undo` to revert it.
        """
        self._set_trans(parent, symbol, red)
        score = 0
        stack = [(red, blue)]
        while stack:
            r, b = stack.pop()
            if r == b:  # a node met itself through a grafted edge: nothing to fold
                continue
            lr, lb = self.t.label[r], self.t.label[b]
            if lb != UNKNOWN:
                if lr == UNKNOWN:
                    self._set_label(r, lb)
                elif lr != lb:
                    return None
                else:
                    score += 1
            for s, bd in list(self.t.trans[b].items()):
                rd = self.t.trans[r].get(s)
                if rd is None:
                    self._set_trans(r, s, bd)
                else:
                    stack.append((rd, bd))
        return score


def _reachable(tree: _Tree) -> list[int]:
    seen = {0}
    order = [0]
    for q in order:
        for _, d in sorted(tree.trans[q].items()):
            if d not in seen:
                seen.add(d)
                order.append(d)
    return order


def _blue_states(tree: _Tree, red: list[int]) -> list[tuple[int, int, str]]:
    """Blue states (children of red states that are not red) as (node, parent, symbol), least node first."""
    reds = set(red)
    blue = {}
    for r in red:
        for s, d in tree.trans[r].items():
            if d not in reds and d not in blue:
                blue[d] = (r, s)
    return [(b, *blue[b]) for b in sorted(blue)]


def _red_blue(positive: list[Word], negative: list[Word], alphabet, evidence: bool) -> Dfa:
    tree = prefix_tree(positive, negative)
    merger = _Merger(tree)
    red = [0]
    while True:
        blues = _blue_states(tree, red)
        if not blues:
            break
        if not evidence:  # RPNI: least blue, first compatible red
            b, parent, symbol = blues[0]
            for r in red:
                mark = len(merger.log)
                if merger.merge(parent, symbol, r, b) is not None:
                    merger.log.clear()
                    break
                merger.undo(mark)
            else:
                red.append(b)
            continue
        best = None  # EDSM: promote a blue state that merges nowhere, else the merge with most evidence
        promoted = False
        for b, parent, symbol in blues:
            options = []
            for r in red:
                mark = len(merger.log)
                score = merger.merge(parent, symbol, r, b)
                merger.undo(mark)
                if score is not None:
                    options.append((score, r))
            if not options:
                red.append(b)
                promoted = True
                break
            score, r = max(options, key=lambda o: (o[0], -o[1]))
            if best is None or score > best[0]:
                best = (score, r, b, parent, symbol)
        if promoted:
            continue
        _, r, b, parent, symbol = best
        merger.merge(parent, symbol, r, b)
        merger.log.clear()
    alpha = tuple(sorted(set(alphabet) | {s for w in positive + negative for s in w}))
    return _to_dfa(tree, alpha, set(_reachable(tree)))


def rpni(positive: list[Word], negative: list[Word] = (), alphabet=()) -> Dfa:
    """RPNI: the canonical minimal DFA consistent with the sample (accepts every positive, no negative)."""
    return _red_blue(list(positive), list(negative), alphabet, evidence=False)


def edsm(positive: list[Word], negative: list[Word] = (), alphabet=()) -> Dfa:
    """Blue-fringe EDSM: like RPNI but merging where the evidence is greatest."""
    return _red_blue(list(positive), list(negative), alphabet, evidence=True)
