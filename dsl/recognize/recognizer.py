"""The incremental plan recognizer: a `Recognizer` (domain + compiled lexicon) steps `State` values.

Probability model (docs/recognition.md): each observation a_i picks one of its |C(a_i)| categories uniformly;
each root r of an explanation E is explained by one goal from G(r) — itself if it is a complete goal, or a goal
it can still become part of — with prior π(g). So, summing over those choices,

    W(E) = Π_i 1/|C(a_i)| · Π_{r ∈ roots(E)} w(r),      w(r) = Σ_{g ∈ G(r)} π(g),

and explanations with a root that can become no goal (w(r) = 0) are inconsistent. With Z = Σ_E W(E),
P(g complete | h) = Σ_E W(E)·[g is a complete root of E] / Z and
P(g pending | h) = Σ_E W(E)·(1 − Π_{r: g ∈ G'(r)} (1 − π(g)/w(r))) / Z, G'(r) = G(r) minus r's own completion.

When no entry can link categories on different objects, the state is kept as independent components (one
per set of objects, each with its own beam) and combined as 1 − Π_c (1 − P_c).

Explanations equivalent for every future and every report are packed into one, their weights summed
(`pack`, docs/recognition.md "Packing"); `Recognizer(..., pack=False)` keeps ELEXIR's explanations one by one
(the reference the packed reports are tested against).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping

from dsl.core import Atomic
from dsl.core import LimitExceeded, MgError, Span
from dsl.core import Domain, Recognition
from dsl.recognize.explain import Explanation, Node, Root, Waiting, bind, extend
from dsl.recognize.goals import GoalAnalysis
from dsl.recognize.pack import EXACT, grouping, signature, twins
from dsl.recognize.lexicon import (Lexicon, Observation, check_observation, compile_lexicon, complete_arguments,
                      parse_observation)

BEAM = 256
"""Most explanations kept after each observation (the most probable ones). Ambiguous lexicons multiply
explanations with every observation; past the beam the report's probabilities are marked approximate.
Raise it with ``mgc recognize --beam N`` or ``Recognizer(..., beam=N)``."""


_BY_OBJECT = 65_536
"""Entries of the per-recognizer cache keyed by category objects before it is emptied (memory, not limits)."""

MAX_JOINT = 100_000
"""Most joint explanations `State.explanations` builds from the independent components (inspection only)."""


@dataclass(frozen=True)
class Component:
    """Explanations (log weight, explanation) of the observations on one set of objects.

    Packed, each is a class of equivalent explanations: its summed log weight and a representative, with
    `best` (the representative's own log weight) and `counts` (how many explanations the class stands for).
    They are in ELEXIR's order of the representatives — each the first of its class in the order unpacked
    recognition keeps, most probable first — so reports that read "the first explanation where …" agree.

    When no lexicon entry can link categories on different objects (every category has parameters and all of
    them are the action's), goals on disjoint objects are independent: the explanations of the whole history
    are the products of the components' explanations, and each component keeps its own beam.
    """

    objects: frozenset[str]
    explanations: tuple[tuple[float, Explanation], ...]
    approximate: bool = False
    best: tuple[float, ...] = ()
    counts: tuple[int, ...] = ()

    def packed(self) -> tuple[tuple[float, Explanation, float, int], ...]:
        """(log weight of the class, representative, the representative's own log weight, how many
        explanations the class stands for) per kept explanation; unpacked ones stand for themselves."""
        best = self.best or tuple(lw for lw, _ in self.explanations)
        counts = self.counts or (1,) * len(self.explanations)
        return tuple((lw, e, b, n) for (lw, e), b, n in zip(self.explanations, best, counts))

    @property
    def count(self) -> int:
        """How many explanations (ELEXIR's, unpacked) the component stands for."""
        return sum(self.counts) if self.counts else len(self.explanations)


@dataclass(frozen=True)
class State:
    """The recognizer's state after some observations: independent components of explanations."""

    components: tuple[Component, ...] = ()
    observed: tuple[Observation, ...] = ()
    rejected: tuple[int, ...] = ()

    @property
    def approximate(self) -> bool:
        """True once some beam cut explanations: the probabilities are then approximate."""
        return any(c.approximate for c in self.components)

    @property
    def count(self) -> int:
        """How many joint explanations (ELEXIR's, unpacked) the components stand for."""
        return math.prod(c.count for c in self.components)

    @property
    def explanations(self) -> tuple[tuple[float, Explanation], ...]:
        """The joint (packed) explanations, products of the components'; for inspection."""
        kept = math.prod(len(c.explanations) for c in self.components)
        if kept > MAX_JOINT:
            raise LimitExceeded(f"{kept} joint explanations: more than MAX_JOINT = {MAX_JOINT}; "
                                "inspect State.components instead")
        joint = _merge(self.components)
        return joint.explanations if joint else ((0.0, Explanation()),)


def _merge(components: Iterable[Component]) -> Component | None:
    """The product of components. Pairs are ordered by the sum of their members' own log weights, then by
    position (the order ELEXIR's unpacked product has; a packed pair's best member is the pair of bests)."""
    out: Component | None = None
    for c in components:
        if out is None:
            out = c
            continue
        pairs = [((-(bx + by), i, j), ax + ay,
                  Explanation(x.active + y.active, x.done + y.done, x.log_choice + y.log_choice,
                              x.log_done + y.log_done, tuple(sorted(x.done_key + y.done_key)),
                              x.done_names + tuple(n for n in y.done_names if n not in x.done_names)),
                  bx + by, nx * ny)
                 for i, (ax, x, bx, nx) in enumerate(out.packed()) for j, (ay, y, by, ny) in enumerate(c.packed())]
        pairs.sort(key=lambda p: p[0])
        packed = bool(out.counts or c.counts)
        out = Component(out.objects | c.objects, tuple((p[1], p[2]) for p in pairs),
                        out.approximate or c.approximate,
                        tuple(p[3] for p in pairs) if packed else (), tuple(p[4] for p in pairs) if packed else ())
    return out


def _log_sum(logs: list[float]) -> float:
    top = max(logs)
    if len(logs) == 1 or top == -math.inf:
        return top
    return top + math.log(sum(math.exp(x - top) for x in logs))


@dataclass(frozen=True)
class Completed:
    task: str
    goal: bool
    probability: float

    def to_json(self) -> dict:
        return {"task": self.task, "goal": self.goal, "probability": round(self.probability, 6)}


@dataclass(frozen=True)
class Pending:
    goal: str
    missing: tuple[str, ...]
    next: tuple[str, ...]
    probability: float

    def to_json(self) -> dict:
        return {"goal": self.goal, "missing": list(self.missing), "next": list(self.next),
                "probability": round(self.probability, 6)}

    def __str__(self) -> str:
        """``pending: PickUp(block1) (100%) missing …; next …`` — the line `mgc recognize` and `mgc run` print."""
        text = f"pending: {self.goal} ({self.probability:.0%})"
        if self.missing:
            text += " missing " + ", ".join(self.missing)
        if self.next:
            text += "; next " + ", ".join(self.next)
        return text


@dataclass(frozen=True)
class Report:
    """What the recognizer says after one observation (the `--format json` object of `mgc recognize`)."""

    step: int
    observed: str
    rejected: bool
    completed: tuple[Completed, ...]
    pending: tuple[Pending, ...]
    explanations: int
    approximate: bool
    sentences: tuple[str, ...] = field(default=())

    def to_json(self) -> dict:
        return {"step": self.step, "observed": self.observed, "rejected": self.rejected,
                "completed": [c.to_json() for c in self.completed],
                "pending": [p.to_json() for p in self.pending],
                "explanations": self.explanations, "approximate": self.approximate,
                "sentences": list(self.sentences)}


class Recognizer:
    """Plan recognition over one domain's recognition lexicon: `recognition`, else the domain's `recognize`
    block, else the lexicon derived from the methods (whose warnings are then in `diagnostics`)."""

    def __init__(self, domain: Domain, recognition: Recognition | None = None,
                 priors: Mapping[str, float] | None = None, beam: int = BEAM, pack: bool = True):
        if recognition is None:
            recognition = domain.recognition
        self.diagnostics: tuple = ()
        if recognition is None:
            from dsl.recognize.derivation import derive
            derivation = derive(domain)
            recognition, self.diagnostics = derivation.recognition, derivation.diagnostics
        if beam < 1:
            raise MgError("the beam must keep at least one explanation", code="E856")
        self.domain = domain
        self.recognition = recognition
        self.lexicon: Lexicon = compile_lexicon(domain, recognition, dict(priors or {}))
        self.analysis = GoalAnalysis(self.lexicon)
        self.beam = beam
        self._by_action: dict[str, list] = {}
        for e in self.lexicon.entries:
            self._by_action.setdefault(e.action, []).append(e)
        self._prior = dict(self.lexicon.priors)
        self._weights: dict[tuple[Atomic, bool], float] = {}
        self._renderer = None
        self.factored = self._factorable()
        self.pack = pack
        self.grouping = grouping(self.lexicon, self.factored)
        self._eligible_layers: dict[int, tuple[frozenset[int], ...]] = {}
        self._info: dict = {}
        self._by_object: dict = {}
        self._summaries: dict[int, tuple[Component, tuple[dict, dict]]] = {}

    def _factorable(self) -> bool:
        """Every category of every entry has parameters, all of them the action's (or objects): then no entry
        links categories on different objects, and observations on disjoint objects are independent."""
        for e in self.lexicon.entries:
            if not e.params:
                return False
            names = set(e.params) | self.lexicon.constants
            for a in (e.result,) + tuple(m for layer in e.left + e.right for m in layer):
                if not a.params or not set(a.params) <= names:
                    return False
        return True

    def _touched(self, obs: Observation) -> frozenset[str] | None:
        """Objects the observation may involve (None: any component may be involved)."""
        if not self.factored:
            return None
        objs = {a for r in obs.readings() for a in r.args}
        for e in self._by_action.get(obs.action, ()):
            for a in (e.result,) + tuple(m for layer in e.left + e.right for m in layer):
                objs |= {p for p in a.params if p in self.lexicon.constants}
        return frozenset(objs)

    # ------------------------------------------------------------------------------------------- weights

    def goal_set(self, root: Root) -> tuple[Atomic, ...]:
        """G(r): the goals root `r` can be explained by (itself first when it is a goal)."""
        if isinstance(root, Node):
            own = (root.category,) if self.lexicon.is_goal(root.category.name) else ()
            return own + self.analysis.goals(root.category, True)
        own = (root.result,) if self.lexicon.is_goal(root.result.name) else ()
        return own + tuple(g for g in self.analysis.goals(root.result, False) if g != root.result)

    def root_weight(self, root: Root) -> float:
        """w(r) = Σ_{g ∈ G(r)} π(g); 0 for a root that can become no goal."""
        cat = root.category if isinstance(root, Node) else root.result
        key = (cat, isinstance(root, Node))
        if key not in self._weights:
            self._weights[key] = sum(self._prior.get(g.name, 0.0) for g in self.goal_set(root))
        return self._weights[key]

    def _log_weight(self, root: Root) -> float:
        node = type(root) is Node
        cat = root.category if node else root.result
        hit = self._by_object.get((id(cat), node))
        if hit is not None and hit[0] is cat:
            return hit[1]
        w = self.root_weight(root)
        lw = math.log(w) if w > 0 else -math.inf
        self._remember((id(cat), node), (cat, lw))
        return lw

    def _remember(self, key: tuple, value: tuple) -> None:
        """Cache by category object (roots keep theirs from step to step; hashing an `Atomic` costs more)."""
        if len(self._by_object) > _BY_OBJECT:
            self._by_object.clear()
        self._by_object[key] = value

    def _inert(self, node: Node) -> bool:
        return not self.analysis.consumable(node.category.name)

    # ------------------------------------------------------------------------------------------- stepping

    def initial(self) -> State:
        return State()

    def parse(self, text: str, index: int = 0, span: Span | None = None) -> Observation:
        """Read and check one observed action ``NAME(arg, …)``; a bare ``NAME`` stands for every fitting
        choice of objects (see `complete_arguments`). Raises a located `MgError`."""
        obs = parse_observation(text, index, span or Span("<observations>", 1, 1, 1, 1 + len(text)))
        obs = complete_arguments(self.domain, self.lexicon, obs)
        check_observation(self.domain, self.lexicon, obs)
        return obs

    def observe(self, state: State, obs: Observation) -> State:
        """The state after one more observation. An observation no explanation can absorb is *rejected*:
        it is recorded and left out, and the explanations stay as they were."""
        check_observation(self.domain, self.lexicon, obs)
        obs = Observation(obs.action, obs.args, len(state.observed), obs.span, obs.alternatives)
        observed = state.observed + (obs,)
        touched = self._touched(obs)
        involved = [c for c in state.components if touched is None or c.objects & touched]
        others = tuple(c for c in state.components if not (touched is None or c.objects & touched))
        base = _merge(involved) or Component(frozenset(), ((0.0, Explanation()),))
        entries = base.packed()
        approximate = base.approximate
        if len(entries) > self.beam:
            entries, approximate = self._cut(entries), True
        consts = self.lexicon.constants
        choices = [(reading, [(e, s) for e in self._by_action.get(obs.action, ())
                              if (s := bind(e, reading, consts)) is not None]) for reading in obs.readings()]
        count = sum(len(c) for _, c in choices)
        objects = base.objects | (touched or frozenset())
        if not count:
            return State(state.components, observed, state.rejected + (obs.index,))
        log_p = -math.log(count)
        runs = self.pack and self.grouping != EXACT and any(
            any(self._eligible(e)) for _, chosen in choices for e, _ in chosen)
        steps = ((lw, expl, best, n, new, delta, mult)
                 for lw, expl, best, n in entries
                 for tw in (twins(expl, self.grouping) if runs else None,) for reading, chosen in choices
                 for new, delta, mult in extend(expl, chosen, reading, consts, self._inert, self._log_weight, log_p,
                                                self.lexicon.is_goal, tw, self._eligible)
                 if delta > -math.inf)
        merged = self._packed(steps, objects, approximate) if self.pack else \
            self._unpacked(steps, objects, approximate)
        if merged is None:
            return State(state.components, observed, state.rejected + (obs.index,))
        return State(others + (merged,), observed, state.rejected)

    def _eligible(self, entry) -> tuple[frozenset[int], ...]:
        """Per leftward layer of `entry`, the members for which one twin stands for its run (`pack.twins`): a
        member whose name no other leftward member has, whose twin cannot become the placed root's `lo` —
        it is not in the innermost layer (whose nodes end before the others start), or the entry places a
        complete category nothing consumes leftward (it is finished, or it fills a waiting root, whose `lo`
        stays)."""
        key = id(entry)
        if key not in self._eligible_layers:
            names = [m.name for layer in entry.left for m in layer]
            finished = not entry.right and not self.analysis.consumable(entry.result.name)
            self._eligible_layers[key] = tuple(
                frozenset(mi for mi, m in enumerate(layer) if names.count(m.name) == 1
                          and (li < len(entry.left) - 1 or finished))
                for li, layer in enumerate(entry.left))
        return self._eligible_layers[key]

    def _cut(self, entries):
        """The `beam` heaviest (packed) explanations, in their order."""
        if not self.pack:
            return entries[: self.beam]
        keep = sorted(range(len(entries)), key=lambda i: (-entries[i][0], i))[: self.beam]
        return tuple(entries[i] for i in sorted(keep))

    def _unpacked(self, steps, objects: frozenset[str], approximate: bool) -> Component | None:
        """ELEXIR's explanations one by one, most probable first (the reference `pack=False` keeps)."""
        out = [(lw + delta, new) for lw, _, _, _, new, delta, _ in steps]
        if not out:
            return None
        out.sort(key=lambda p: -p[0])
        return Component(objects, tuple(out[: self.beam]), approximate or len(out) > self.beam)

    def _packed(self, steps, objects: frozenset[str], approximate: bool) -> Component | None:
        """The new explanations merged into classes (`pack.signature`), weights summed. Each class keeps the
        member ELEXIR's unpacked order would put first (its own log weight, then its parent's position, then
        the order of extension) as representative, and the classes are kept in that order, so reports that
        read "the first explanation where …" name the same one as unpacked recognition."""
        classes: dict = {}
        parent, pos, j = None, -1, 0
        for lw, expl, best, n, new, delta, mult in steps:
            if expl is not parent:
                parent, pos, j = expl, pos + 1, 0
            key = signature(new, self.grouping)
            w = best + delta
            rank = (-w, pos, j)
            j += 1
            c = classes.get(key)
            lw_new = lw + delta if mult == 1 else lw + delta + math.log(mult)
            if c is None:
                classes[key] = [rank, new, w, [lw_new], n * mult]
                continue
            c[3].append(lw_new)
            c[4] += n * mult
            if rank < c[0]:
                c[0], c[1], c[2] = rank, new, w
        if not classes:
            return None
        kept = sorted(classes.values(), key=lambda c: c[0])
        totals = [_log_sum(c[3]) for c in kept]
        cut = len(kept) > self.beam
        if cut:
            order = sorted(range(len(kept)), key=lambda i: (-totals[i], i))[: self.beam]
            kept, totals = [kept[i] for i in sorted(order)], [totals[i] for i in sorted(order)]
        return Component(objects, tuple(zip(totals, (c[1] for c in kept))), approximate or cut,
                         tuple(c[2] for c in kept), tuple(c[4] for c in kept))

    def run(self, actions: Iterable[str | Observation]) -> list[Report]:
        """Observe every action in turn; one `Report` after each."""
        state = self.initial()
        reports = []
        for i, a in enumerate(actions):
            obs = a if isinstance(a, Observation) else self.parse(a, i)
            state = self.observe(state, obs)
            reports.append(self.report(state))
        return reports

    # ------------------------------------------------------------------------------------------- results

    def complete_as(self, state: State) -> frozenset[str]:
        """Categories that explain *every* observation as one complete root (empty if any was rejected)."""
        if state.rejected or not state.observed:
            return frozenset()
        n = len(state.observed)
        out = set()
        if len(state.components) != 1:
            return frozenset()
        for _, e in state.components[0].explanations:
            roots = e.roots
            if len(roots) == 1 and isinstance(roots[0], Node) and roots[0].lo == 0 and roots[0].hi == n - 1 \
                    and len(roots[0].observations()) == n:
                out.add(str(roots[0].category))
        return frozenset(out)

    def report(self, state: State, render: bool = False) -> Report:
        """Completed tasks and goals, pending goals with what they lack and what comes next, probabilities;
        with `render`, also `sentences` in the operator's controlled language (see `render`).

        Components are independent, so across them P(x) = 1 − Π_c (1 − P_c(x)); what a pending goal lacks is
        read from the most probable explanation of the component most sure of it."""
        last = state.observed[-1] if state.observed else None
        completed: dict[str, list] = {}
        pending: dict[str, list] = {}
        cache = {}
        for c in state.components:
            hit = self._summaries.get(id(c))
            summary = hit[1] if hit is not None and hit[0] is c else self._summarize(c)
            cache[id(c)] = (c, summary)
            done, pend = summary
            for key, (p, goal) in done.items():
                entry = completed.setdefault(key, [1.0, goal])
                entry[0] *= 1.0 - p
            for key, (p, missing, nxt) in pend.items():
                entry = pending.setdefault(key, [1.0, missing, nxt, p])
                entry[0] *= 1.0 - p
                if p > entry[3]:
                    entry[1:] = [missing, nxt, p]
        self._summaries = cache
        comp = tuple(Completed(k, v[1], 1.0 - v[0]) for k, v in completed.items())
        pend = tuple(sorted((Pending(k, tuple(v[1]), tuple(v[2]), 1.0 - v[0]) for k, v in pending.items()),
                            key=lambda x: -x.probability))
        text: tuple[str, ...] = ()
        if render:
            if self._renderer is None:
                from dsl.recognize.render import Renderer
                self._renderer = Renderer(self.domain)
            from dsl.recognize.render import sentences
            text = sentences(self._renderer, [c.task for c in comp if c.probability >= 0.5],
                             [(p.goal, list(p.next)) for p in pend if p.probability >= 0.5])
        return Report(len(state.observed), str(last) if last else "",
                      bool(state.rejected and last and state.rejected[-1] == last.index),
                      comp, pend, state.count, state.approximate, text)

    def _summarize(self, component: Component) -> tuple[dict, dict]:
        """P_c(x complete) and P_c(g pending) with what g lacks, within one component."""
        weights = [lw for lw, _ in component.explanations]
        top = max(weights)
        z = sum(math.exp(w - top) for w in weights)
        completed: dict[str, list] = {}
        pending: dict[str, list] = {}
        for lw, e in component.explanations:
            p = math.exp(lw - top) / z
            seen: set[str] = set()
            survive: dict[Atomic, float] = {}
            for r in e.active:
                key, goal, factors = self._root_info(r)
                if goal is not None and key not in seen:
                    seen.add(key)
                    entry = completed.setdefault(key, [0.0, goal])
                    entry[0] += p
                for g, f in factors:
                    survive[g] = survive.get(g, 1.0) * f
            for key, goal in e.done_names:
                if key not in seen:
                    seen.add(key)
                    entry = completed.setdefault(key, [0.0, goal])
                    entry[0] += p
            for g, keep in survive.items():
                key = str(g)
                q = 1.0 - keep
                if q <= 0:
                    continue
                if key not in pending:
                    missing, nxt = self._remainder(e, g)
                    pending[key] = [0.0, missing, nxt]
                pending[key][0] += p * q
        return ({k: (v[0], v[1]) for k, v in completed.items()},
                {k: (v[0], v[1], v[2]) for k, v in pending.items()})

    def _root_info(self, r: Root) -> tuple[str, bool | None, tuple[tuple[Atomic, float], ...]]:
        """(category text, whether a goal — None for a waiting root —, (g, 1 − π(g)/w(r)) for g ∈ G'(r))."""
        node = type(r) is Node
        cat = r.category if node else r.result
        hit = self._by_object.get((id(cat), node, "info"))
        if hit is not None and hit[0] is cat:
            return hit[1]
        info = self._info.get((cat, node))
        if info is None:
            w = self.root_weight(r)
            goal = self.lexicon.is_goal(cat.name)
            targets = self.goal_set(r) if w > 0 else ()
            if node and goal:
                targets = targets[1:]
            info = (str(cat), goal if node else None,
                    tuple((g, 1.0 - self._prior.get(g.name, 0.0) / w) for g in targets))
            self._info[(cat, node)] = info
        self._remember((id(cat), node, "info"), (cat, info))
        return info

    def _remainder(self, e: Explanation, goal: Atomic) -> tuple[list[str], list[str]]:
        """What `goal` still lacks in `e`, from the root that is furthest along: fewest missing categories,
        then fewest missing items, then the most recent activity."""
        best: tuple | None = None
        complete = [r for r in e.active if isinstance(r, Node)]
        for r in e.active:
            if isinstance(r, Waiting):
                awaited = [str(m) for m in r.awaited()]
                first = [a for m in r.layers[0] for a in self.analysis.first(m)]
                if r.result == goal:
                    cand = (awaited, first, len(awaited))
                else:
                    path = next((p for p in self.analysis.paths(r.result, False) if p.goal == goal), None)
                    if path is None:
                        continue
                    more, _, cats = self.analysis.remainder(path, [c.category for c in complete])
                    cand = (awaited + more, first, len(awaited) + cats)
            else:
                path = next((p for p in self.analysis.paths(r.category, True) if p.goal == goal), None)
                if path is None:
                    continue
                cand = self.analysis.remainder(path, [c.category for c in complete if c is not r])
            key = (cand[2], len(cand[0]), -r.hi)
            if best is None or key < best[0]:
                best = (key, cand[0], cand[1])
        return (best[1], best[2]) if best else ([], [])


def recognize(domain: Domain, actions, **options) -> list[Report]:
    """One `Report` after each of `actions` (texts such as ``"GO_TO(block1)"``); options go to `Recognizer`."""
    return Recognizer(domain, **options).run(actions)
