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
its subtree is complete, the observed node it is a child of and the member it fills (side, layer, position:
two equal members are two slots) — the derivation
built so far, as a chart joins a part to its parent when the part is complete — and each block's goal
instance and whether it is complete. Weight: Π_i 1/|C(a_i)| · Π_blocks π(goal). Nothing here is incremental or packed: every
partition and every embedding is enumerated afresh after every observation.

Parameters: a tree's are the most general solution of its equations (each node's entry renamed apart, an
observed node's parameters equal to its action's arguments, a child's result equal to its parent's member).
A parameter nothing fixes is *open* (printed ``?1``, ``?2`` … here): the goal instance is the most general
one the tree allows, and a root's category is what its own observations determine. Of the goal instances
one block's structure allows, one that is another with open parameters bound (``T(o1, o1)`` beside
``T(o1, ?1)``) is that instance, not another one.
"""
from __future__ import annotations

from itertools import product
from typing import NamedTuple

from dsl.core.category import Atomic
from dsl.recognize.lexicon import CompiledEntry, Lexicon, unify

WORK_LIMIT = 300_000
"""Most units of work one `Oracle` spends (a tree built, a slot filled, an embedding tried, a partition or an
explanation weighed) before it gives up with `TooMuchWork`. Brute force is exponential in the stream's length
and the lexicon's ambiguity, and hypothesis, drawing at random, now and then draws a lexicon and a stream that
would keep it busy for many minutes; at this bound a run takes a few CPU seconds at most, and the property tests
reject such draws (`hypothesis.reject`) instead of waiting. Raise it with `Oracle(..., limit=N)`."""


class TooMuchWork(Exception):
    """The reference would spend more than its work limit on this lexicon and stream."""


class Tree(NamedTuple):
    """A goal instance's tree, as far as it matters: a node per entry instance, `observed` (with the observed
    action it stands on) or still to come, and its argument slots, each a subtree or None — a subtree with
    nothing observed in it, which only has to exist (its category's name is derivable: the test lexicons name
    no objects) and whose nodes all stand in the same order to every node outside it, so one placeholder node
    stands for it. Parameters are not fixed here: they are the most general solution of the tree's equations
    (`Oracle._solve`)."""

    entry: int
    action: str | None
    observed: bool
    children: tuple[tuple[str, int, int, "Tree | None"], ...]     # (side, layer, member, subtree or placeholder)


def _args(action: str) -> tuple[str, tuple[str, ...]]:
    name, _, rest = action.partition("(")
    return name, tuple(a.strip() for a in rest.rstrip(")").split(",") if a.strip())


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


class _Solver:
    """Most general unifier by union-find over parameter names (constants: the declared objects)."""

    def __init__(self, constants: frozenset[str]):
        self.constants = constants
        self.parent: dict[str, str] = {}

    def find(self, x: str) -> str:
        while x in self.parent:
            x = self.parent[x]
        return x

    def equal(self, a: str, b: str) -> bool:
        a, b = self.find(a), self.find(b)
        if a == b:
            return True
        if a in self.constants and b in self.constants:
            return False
        if a in self.constants:
            a, b = b, a
        self.parent[a] = b
        return True


def canonical(a: Atomic, value, constants: frozenset[str]) -> Atomic:
    """`a` under the solution `value`, open parameters renamed ``?1``, ``?2`` … in order of appearance."""
    names: dict[str, str] = {}
    out = []
    for p in a.params:
        v = value(p)
        out.append(v if v in constants else names.setdefault(v, f"?{len(names) + 1}"))
    return Atomic(a.name, a.features, tuple(out))


def instance_of(special: Atomic, general: Atomic, constants: frozenset[str]) -> bool:
    """`special` is `general` with some of its open parameters bound."""
    if special.name != general.name or len(special.params) != len(general.params):
        return False
    match: dict[str, str] = {}
    return all((s == g) if g in constants else match.setdefault(g, s) == s
               for s, g in zip(special.params, general.params))


class Oracle:
    """Brute-force recognition over `lexicon` (compiled) for goal instances on `objects`."""

    def __init__(self, lexicon: Lexicon, objects: tuple[str, ...], limit: int = WORK_LIMIT):
        self.limit = limit
        self.work = 0
        self.lexicon = lexicon
        self.entries: tuple[CompiledEntry, ...] = lexicon.entries
        self.constants = lexicon.constants
        self.prior = dict(lexicon.priors)
        self.goals = tuple(g for g in lexicon.goals if self.prior.get(g, 0.0) > 0)
        self.actions = tuple(sorted({f"{e.action}({', '.join(args)})" for e in self.entries
                                     for args in product(objects, repeat=len(e.params))}))
        self._cache: dict[tuple, frozenset] = {}
        self._earlier: dict[tuple, set] = {}
        self._kept: dict[tuple, dict] = {}
        self._trees: dict[tuple, tuple[Tree, ...]] = {}
        derivable: set[str] = set()
        changed = True
        while changed:
            changed = False
            for e in self.entries:
                if e.result.name not in derivable and all(m.name in derivable for l in e.left + e.right for m in l):
                    derivable.add(e.result.name)
                    changed = True
        self.derivable = frozenset(derivable)

    def _spend(self, units: int = 1) -> None:
        """Count work; past `limit`, give up (`TooMuchWork`)."""
        self.work += units
        if self.work > self.limit:
            raise TooMuchWork(f"the reference spent more than {self.limit} units of work")

    @staticmethod
    def _slots(e: CompiledEntry):
        return [("left", li, k, m) for li, layer in enumerate(e.left) for k, m in enumerate(layer)] + \
               [("right", li, k, m) for li, layer in enumerate(e.right) for k, m in enumerate(layer)]

    def trees(self, name: str, pool: tuple[str, ...], depth: int = 0) -> tuple[Tree, ...]:
        """Every tree of a category named `name` whose observed nodes' actions are exactly the multiset `pool`
        (non-empty)."""
        assert depth < 12, "the reference needs a lexicon without recursion"
        key = (name, pool)
        if key in self._trees:
            return self._trees[key]
        out = []
        for i, e in enumerate(self.entries):
            if e.result.name != name:
                continue
            slots = self._slots(e)
            choices = [(None, pool)] if pool else []
            for action in dict.fromkeys(pool):
                a_name, args = _args(action)
                if a_name == e.action and len(args) == len(e.params):
                    choices.append((action, _minus(pool, (action,))))
            for action, rest in choices:
                for children in self._fill(slots, rest, depth):
                    self._spend()
                    out.append(Tree(i, action, action is not None, children))
        self._trees[key] = tuple(out)
        return self._trees[key]

    def _fill(self, slots, pool: tuple[str, ...], depth: int):
        if not slots:
            if not pool:
                yield ()
            return
        (side, li, k, m), more = slots[0], slots[1:]
        for part in _sub_multisets(pool):
            self._spend()
            if not part:
                if m.name in self.derivable:
                    for rest in self._fill(more, pool, depth):
                        yield ((side, li, k, None),) + rest
                continue
            for t in self.trees(m.name, part, depth + 1):
                for rest in self._fill(more, _minus(pool, part), depth):
                    yield ((side, li, k, t),) + rest

    # ------------------------------------------------------------------------------------------ equations

    def _solve(self, nodes, keep, unobserved: int | None = None) -> "_Solver | None":
        """The most general unifier of the equations of the nodes in `keep`: each node's parameters renamed
        apart (``x#n``), an observed node's parameters equal to its action's arguments, a child's result equal
        to its parent's member in that slot (`unobserved`: a node whose action is left out, as if still to
        come). None if they have no solution."""
        solver = _Solver(self.constants)

        def term(n: int, p: str) -> str:
            return p if p in self.constants else f"{p}#{n}"

        for n in keep:
            entry, action, _, parent, slot, _ = nodes[n][:6]
            if entry is None:
                continue
            e = self.entries[entry]
            if action is not None and n != unobserved:
                for p, a in zip(e.params, _args(action)[1]):
                    if not solver.equal(term(n, p), a):
                        return None
            if parent is not None and parent in keep:
                pe = self.entries[nodes[parent][0]]
                member = pe.left[slot[1]][slot[2]] if slot[0] == "left" else pe.right[slot[1]][slot[2]]
                for p, q in zip(e.result.params, member.params):
                    if not solver.equal(term(n, p), term(parent, q)):
                        return None
        solver.term = term
        return solver

    def _category(self, nodes, n: int, solver: _Solver) -> Atomic:
        e = self.entries[nodes[n][0]]
        return canonical(e.result, lambda p: solver.find(solver.term(n, p)), self.constants)

    # ------------------------------------------------------------------------------------------ one tree

    @staticmethod
    def _flatten(tree: Tree):
        """Nodes (entry, action, observed, parent position, slot (side, layer, member), observed) — a
        placeholder is a node with entry None — and the orders `x < y` of the tree."""
        nodes: list = []
        before: list[tuple[int, int]] = []

        def walk(t: Tree | None, parent, slot) -> list[int]:
            me = len(nodes)
            if t is None:
                nodes.append((None, None, False, parent, slot, False))
                return [me]
            nodes.append((t.entry, t.action, t.observed, parent, slot, t.observed))
            below: dict[tuple[str, int], list[int]] = {}
            for s, li, k, child in t.children:
                below.setdefault((s, li), []).extend(walk(child, me, (s, li, k)))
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

        walk(tree, None, None)
        return nodes, before

    def _embeddings(self, block: tuple[tuple[int, str], ...]):
        """Every (structure, roots, goal, complete) a block of (index, action) observations can be in one tree:
        the goal the most general instance the tree allows, the roots' categories as their own observations
        determine them; of the goals one structure allows, only those no instance of another."""
        found: dict[tuple, set] = {}
        pool = tuple(sorted(a for _, a in block))
        for goal in self.goals:
            for tree in self.trees(goal, pool):
                nodes, before = self._flatten(tree)
                self._spend(len(nodes))
                whole = self._solve(nodes, range(len(nodes)))
                if whole is None:
                    continue
                observed = [n for n, node in enumerate(nodes) if node[5]]
                complete = {n: self._complete(n, nodes) for n in observed}
                joined = {n for n in observed if nodes[n][3] is not None and nodes[nodes[n][3]][5] and complete[n]}
                tops = [n for n in observed if n not in joined]
                roots = []
                for n in tops:
                    part = self._subtree(n, nodes, joined)
                    solver = self._solve(nodes, part)
                    roots.append((str(self._category(nodes, n, solver)), complete[n]))
                roots = tuple(sorted(roots))
                label = self._category(nodes, 0, whole)
                whole_done = len(observed) == len(nodes)
                candidates = [[n for n in observed if nodes[n][1] == action] for _, action in block]
                for choice in product(*candidates):
                    self._spend()
                    if len(set(choice)) != len(choice):
                        continue
                    at = {n: i for n, (i, _) in zip(choice, block)}
                    if any((x not in at and y in at) or (x in at and y in at and at[x] >= at[y])
                           for x, y in before):
                        continue
                    # the state this tree was in before its last observation (that node still to come)
                    newest = next(n for n, i in at.items() if i == max(at.values()))
                    earlier = self._before(nodes, block, choice, newest)
                    structure = []
                    for n, (i, _) in zip(choice, block):
                        entry, parent, slot = nodes[n][0], nodes[n][3], nodes[n][4]
                        if n in joined:                     # a subtree joins its parent once complete
                            structure.append((i, entry, at[parent]) + slot)
                        else:
                            structure.append((i, entry, None, None, None))
                    found.setdefault((tuple(structure), roots, whole_done), {}).setdefault(label, set()).add(earlier)
        out = set()
        for (structure, roots, done), labels in found.items():
            for g in labels:
                general = [h for h in labels if h != g and instance_of(g, h, self.constants)
                           and not instance_of(h, g, self.constants)]
                if not general:
                    out.add((structure, roots, g, done))
                for h in general or [g]:
                    self._earlier.setdefault((block, structure, roots, h, done), set()).update(labels[g])
                    self._kept.setdefault((block, structure, roots, done), {}).setdefault(g, set()).add(h)
        return out

    def _before(self, nodes, block, choice, newest: int) -> tuple:
        """The block without its newest observation, embedded in the same tree with that node still to come:
        (the smaller block, its structure, roots and completeness, and the goal the tree then allows) — the
        key under which that smaller block's report lists its goals (`_kept`)."""
        seen = [node[:5] + (node[5] and n != newest,) for n, node in enumerate(nodes)]
        observed = [n for n, node in enumerate(seen) if node[5]]
        complete = {n: self._complete(n, seen) for n in observed}
        joined = {n for n in observed if seen[n][3] is not None and seen[seen[n][3]][5] and complete[n]}
        roots = []
        for n in observed:
            if n not in joined:
                solver = self._solve(seen, self._subtree(n, seen, joined))
                roots.append((str(self._category(seen, n, solver)), complete[n]))
        at = {n: i for n, (i, _) in zip(choice, block) if n != newest}
        smaller = tuple((i, a) for n, (i, a) in zip(choice, block) if n != newest)
        structure = tuple((i, seen[n][0], at[seen[n][3]]) + seen[n][4] if n in joined else (i, seen[n][0], None, None, None)
                          for n, (i, _) in zip(choice, block) if n != newest)
        # a subtree with nothing observed left in it is what `trees` makes a placeholder: no equations
        alive: set[int] = set()
        for n in observed:
            while n is not None and n not in alive:
                alive.add(n)
                n = seen[n][3]
        label = self._category(seen, 0, self._solve(seen, alive, newest))
        return smaller, structure, tuple(sorted(roots)), False, label

    @staticmethod
    def _subtree(n: int, nodes, joined) -> list[int]:
        out = [n]
        for k, node in enumerate(nodes):
            if node[3] == n and k in joined:
                out.extend(Oracle._subtree(k, nodes, joined))
        return out

    @staticmethod
    def _complete(n: int, nodes) -> bool:
        kids = [k for k, node in enumerate(nodes) if node[3] == n]
        return all(nodes[k][5] and Oracle._complete(k, nodes) for k in kids)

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
            self._spend()
            options = [list(self._embeddings_cached(tuple(b))) for b in blocks]
            for pick in product(*options):
                self._spend()
                w = choice
                for _, _, goal, _ in pick:
                    w *= self.prior[goal.name]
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
        nxt: dict[Atomic, set] = {g: set() for g in pending}
        index = (history[-1][0] + 1) if history else 0
        observed = dict(history)
        for action in self.actions:
            for w, blocks in self.explanations(history + ((index, action),)):
                for b in blocks:
                    if b[0][-1][0] != index or len(b[0]) == 1:
                        continue
                    # the instance it continues: what its tree was before this observation (a goal pending
                    # now, or an instance of one with open parameters bound)
                    block = tuple((i, observed.get(i, action)) for i, *_ in b[0])
                    for before in self._earlier[(block,) + b]:
                        self._spend()
                        self._embeddings_cached(before[0])
                        # the goal the smaller block is reported as: the most general label of its structure
                        # that this tree's label (with the new node still to come) is an instance of
                        for g, kept in self._kept.get(before[:4], {}).items():
                            if instance_of(before[4], g, self.constants):
                                for h in kept & nxt.keys():
                                    nxt[h].add(action)
        return {"completed": completed, "pending": {str(g): p for g, p in pending.items()}, "explanations": count,
                "next": {str(g): v for g, v in nxt.items()}}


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
