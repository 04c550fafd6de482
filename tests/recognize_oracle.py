"""An exhaustive reference recognizer (docs/recognition.md, "The exact semantics"), by brute force.

For a lexicon without recursion, every goal instance is one of finitely many *trees*: a goal category at the
top, each node an entry instance whose argument slots hold the children. A tree asks its nodes' observation
times to respect the orders its categories encode — for a node ``e : R / R1 … \\ L1 … \\ Lm``: everything under
L(j+1) before everything under Lj, everything under L1 before the node, the node before everything under R1,
everything under Rj before everything under R(j+1).

An *explanation* of the accepted observations is a set partition of them into blocks, each block embedded
in a tree of some goal instance: every observation on a node with its action, the other nodes still to come
— after every observation, so an order `x < y` with `x` to come and `y` observed rules the embedding out.
Explanations are told apart by what has been observed: the partition, each observation's entry and, once
its subtree is complete, the observed node it is a child of (with the slot's side and layer) — the derivation
built so far, as a chart joins a part to its parent when the part is complete — and each block's goal
instance and whether it is complete. Weight: Π_i 1/|C(a_i)| · Π_blocks π(goal). Nothing here is incremental or packed: every
partition and every embedding is enumerated afresh after every observation.
"""
from __future__ import annotations

from itertools import product
from typing import NamedTuple

from dsl.core.category import Atomic
from dsl.recognize.lexicon import CompiledEntry, Lexicon, unify


class Tree(NamedTuple):
    """A goal instance's tree, as far as it matters: a node per entry instance, `observed` or still to come,
    and its argument slots, each a subtree or None — a subtree with nothing observed in it, which only has to
    exist (its category is derivable) and whose nodes all stand in the same order to every node outside it,
    so one placeholder node stands for it."""

    entry: int
    action: str
    category: Atomic
    observed: bool
    children: tuple[tuple[str, int, "Tree | None"], ...]     # (side, layer, subtree or placeholder)


def _ground(a: Atomic, s: dict) -> Atomic:
    return Atomic(a.name, a.features, tuple(s.get(p, p) for p in a.params))


def _sub_multisets(pool: tuple[str, ...]):
    """Every sub-multiset of the sorted tuple `pool`, as sorted tuples (each once)."""
    out = {()}
    for a in pool:
        out |= {tuple(sorted(x + (a,))) for x in out}
    return sorted(out)


def _minus(pool: tuple[str, ...], part: tuple[str, ...]) -> tuple[str, ...]:
    rest = list(pool)
    for a in part:
        rest.remove(a)
    return tuple(rest)


class Oracle:
    """Brute-force recognition over `lexicon` (compiled) for ground goal instances on `objects`."""

    def __init__(self, lexicon: Lexicon, objects: tuple[str, ...]):
        self.lexicon = lexicon
        self.entries: tuple[CompiledEntry, ...] = lexicon.entries
        self.constants = lexicon.constants
        self.prior = dict(lexicon.priors)
        goals = []
        for g in lexicon.goals:
            arities = {len(e.result.params) for e in self.entries if e.result.name == g}
            for n in arities:
                goals.extend(Atomic(g, (), args) for args in product(objects, repeat=n))
        self.goals = tuple(goals)
        self.actions = tuple(sorted({f"{e.action}({', '.join(args)})" for e in self.entries
                                     for args in product(objects, repeat=len(e.params))}))
        self._cache: dict[tuple, frozenset] = {}
        self._derivable: dict[Atomic, bool] = {}
        self._trees: dict[tuple, tuple[Tree, ...]] = {}

    def _instances(self, cat: Atomic):
        """(entry position, entry, ground action, slots) for every entry whose result is `cat`."""
        for i, e in enumerate(self.entries):
            if e.result.name != cat.name:
                continue
            s = unify(e.result, cat, {}, self.constants)
            if s is None or set(e.params) - set(s):
                continue
            action = f"{e.action}({', '.join(s[p] for p in e.params)})"
            slots = [("left", li, _ground(m, s)) for li, layer in enumerate(e.left) for m in layer] + \
                    [("right", li, _ground(m, s)) for li, layer in enumerate(e.right) for m in layer]
            yield i, e, action, slots

    def derivable(self, cat: Atomic, depth: int = 0) -> bool:
        """Some finite tree derives `cat`."""
        assert depth < 12, "the reference needs a lexicon without recursion"
        if cat not in self._derivable:
            self._derivable[cat] = any(all(self.derivable(m, depth + 1) for _, _, m in slots)
                                       for _, _, _, slots in self._instances(cat))
        return self._derivable[cat]

    def trees(self, cat: Atomic, pool: tuple[str, ...], depth: int = 0) -> tuple[Tree, ...]:
        """Every tree of `cat` whose observed nodes' actions are exactly the multiset `pool` (non-empty)."""
        assert depth < 12, "the reference needs a lexicon without recursion"
        key = (cat, pool)
        if key in self._trees:
            return self._trees[key]
        out = []
        for i, _, action, slots in self._instances(cat):
            for observed in (True, False):
                if observed and action not in pool:
                    continue
                rest = _minus(pool, (action,)) if observed else pool
                if not observed and not rest:
                    continue
                for children in self._fill(slots, rest, depth):
                    out.append(Tree(i, action, cat, observed, children))
        self._trees[key] = tuple(out)
        return self._trees[key]

    def _fill(self, slots, pool: tuple[str, ...], depth: int):
        if not slots:
            if not pool:
                yield ()
            return
        (side, li, m), more = slots[0], slots[1:]
        for part in _sub_multisets(pool):
            if not part:
                if self.derivable(m, depth + 1):
                    for rest in self._fill(more, pool, depth):
                        yield ((side, li, None),) + rest
                continue
            for t in self.trees(m, part, depth + 1):
                for rest in self._fill(more, _minus(pool, part), depth):
                    yield ((side, li, t),) + rest

    # ------------------------------------------------------------------------------------------ one tree

    @staticmethod
    def _flatten(tree: Tree):
        """Nodes (entry, action, category, parent position, side, layer, observed) — a placeholder is a node
        with entry None — and the orders `x < y` of the tree."""
        nodes: list = []
        before: list[tuple[int, int]] = []

        def walk(t: Tree | None, category, parent, side, layer) -> list[int]:
            me = len(nodes)
            if t is None:
                nodes.append((None, None, category, parent, side, layer, False))
                return [me]
            nodes.append((t.entry, t.action, t.category, parent, side, layer, t.observed))
            below: dict[tuple[str, int], list[int]] = {}
            for s, li, child in t.children:
                below.setdefault((s, li), []).extend(walk(child, None, me, s, li))
            for (s, li), xs in below.items():
                for x in xs:
                    if s == "left":                  # L(li+1) before L(li); L0 before the node
                        before.extend((y, x) for y in below.get(("left", li + 1), ()))
                        if li == 0:
                            before.append((x, me))
                    else:                            # the node before R0; R(li) before R(li+1)
                        if li == 0:
                            before.append((me, x))
                        before.extend((x, y) for y in below.get(("right", li + 1), ()))
            return [me] + [n for v in below.values() for n in v]

        walk(tree, tree.category, None, None, None)
        return nodes, before

    def _embeddings(self, block: tuple[tuple[int, str], ...]):
        """Every (structure, roots, goal, complete) a block of (index, action) observations can be in one tree."""
        out = set()
        pool = tuple(sorted(a for _, a in block))
        for goal in self.goals:
            for tree in self.trees(goal, pool):
                nodes, before = self._flatten(tree)
                observed = [n for n, node in enumerate(nodes) if node[6]]
                candidates = [[n for n in observed if nodes[n][1] == action] for _, action in block]
                for choice in product(*candidates):
                    if len(set(choice)) != len(choice):
                        continue
                    at = {n: i for n, (i, _) in zip(choice, block)}
                    if any((x not in at and y in at) or (x in at and y in at and at[x] >= at[y])
                           for x, y in before):
                        continue
                    structure = []
                    roots = []
                    for n, (i, _) in zip(choice, block):
                        entry, _, category, parent, side, layer, _ = nodes[n]
                        complete = self._complete(n, nodes, at)
                        if parent in at and complete:      # a subtree joins its parent once complete
                            structure.append((i, entry, at[parent], side, layer))
                        else:
                            structure.append((i, entry, None, None, None))
                            roots.append((str(category), complete))
                    out.add((tuple(structure), tuple(sorted(roots)), str(goal), len(at) == len(nodes)))
        return out

    @staticmethod
    def _complete(n: int, nodes, at) -> bool:
        kids = [k for k, node in enumerate(nodes) if node[3] == n]
        return all(k in at and Oracle._complete(k, nodes, at) for k in kids)

    # ------------------------------------------------------------------------------------------ histories

    def explanations(self, history: tuple[tuple[int, str], ...]):
        """Every explanation of `history` as (weight, blocks), each block (structure, roots, goal, complete)."""
        choice = 1.0
        for _, action in history:
            n = sum(1 for e in self.entries if self._binds(e, action))
            if not n:
                return []
            choice /= n
        out = []
        for blocks in _partitions(list(history)):
            options = [list(self._embeddings_cached(tuple(b))) for b in blocks]
            for pick in product(*options):
                w = choice
                for _, _, goal, _ in pick:
                    w *= self.prior[goal.partition("(")[0]]
                if w > 0:
                    out.append((w, pick))
        return out

    def _binds(self, e: CompiledEntry, action: str) -> bool:
        """The entry is a category of the observed action (a repeated or constant parameter must agree)."""
        name, _, rest = action.partition("(")
        args = tuple(a.strip() for a in rest.rstrip(")").split(",") if a.strip())
        if e.action != name or len(e.params) != len(args):
            return False
        bound: dict[str, str] = {}
        return all((p == a) if p in self.constants else bound.setdefault(p, a) == a for p, a in zip(e.params, args))

    def _embeddings_cached(self, block: tuple) -> frozenset:
        if block not in self._cache:
            self._cache[block] = frozenset(self._embeddings(block))
        return self._cache[block]

    def report(self, history: tuple[tuple[int, str], ...]) -> dict:
        """Completed categories and pending goals with their probabilities, the number of explanations, and
        for each pending goal the actions that can come next in one of its instances."""
        expls = self.explanations(history)
        z = sum(w for w, _ in expls)
        completed: dict[str, float] = {}
        pending: dict[str, float] = {}
        for w, blocks in expls:
            for cat in {c for b in blocks for c, complete in b[1] if complete}:
                completed[cat] = completed.get(cat, 0.0) + w / z
            for goal in {b[2] for b in blocks if not b[3]}:
                pending[goal] = pending.get(goal, 0.0) + w / z
        count = len({tuple((b[0], b[1]) for b in blocks) for _, blocks in expls})
        nxt = {g: set() for g in pending}
        index = (history[-1][0] + 1) if history else 0
        for action in self.actions:
            for w, blocks in self.explanations(history + ((index, action),)):
                for b in blocks:
                    if b[0][-1][0] == index and len(b[0]) > 1 and b[2] in nxt:
                        nxt[b[2]].add(action)
        return {"completed": completed, "pending": pending, "explanations": count, "next": nxt}


def _partitions(items: list):
    """Every set partition of `items` (blocks keep the items' order)."""
    if not items:
        yield []
        return
    first, rest = items[0], items[1:]
    for p in _partitions(rest):
        yield [[first]] + p
        for i in range(len(p)):
            yield p[:i] + [[first] + p[i]] + p[i + 1:]


def run(oracle: Oracle, actions: list[str]) -> list[dict]:
    """One reference report per observation; a rejected observation (no explanation) is left out."""
    history: tuple[tuple[int, str], ...] = ()
    out = []
    for i, a in enumerate(actions):
        trial = history + ((i, a),)
        rejected = not oracle.explanations(trial)
        if not rejected:
            history = trial
        report = oracle.report(history) if history else {"completed": {}, "pending": {}, "explanations": 1,
                                                         "next": {}}
        report["rejected"] = rejected
        out.append(report)
    return out
