"""The incremental plan recognizer: a `Recognizer` (domain + compiled lexicon) steps `State` values.

Probability model (docs/recognition.md): an explanation E assigns every accepted observation to one goal
instance — its category tree and the instance it belongs to (`explain.Group`). Each observation a_i picks one
of its |C(a_i)| categories uniformly; each instance pays the prior of the goal it is, summed over the goal
instances its roots can still become *given the observed order* (`instances`):

    W(E) = Π_i 1/|C(a_i)| · Π_{groups G of E} w(G),      w(G) = Σ_{g ∈ goals(G)} π(g),

and an explanation with a group that can become no goal (w(G) = 0) is inconsistent. With Z = Σ_E W(E),
P(x complete | h) = Σ_E W(E)·[x is a complete root of E] / Z and
P(g pending | h) = Σ_E W(E)·(1 − Π_{G: g pending in G} (1 − π(g)/w(G))) / Z.

When the lexicon relates only roots of one object (every entry has one parameter, carried by all its
categories), the state is kept as independent components (one per object, each with its own beam) and
combined as 1 − Π_c (1 − P_c).

Explanations equivalent for every future and every report are packed into one, their weights summed
(`pack`, docs/recognition.md "Packing"); `Recognizer(..., pack=False)` keeps them one by one (the reference
the packed reports are tested against).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from typing import Iterable, Mapping, NamedTuple

from dsl.core import LimitExceeded, MgError, Span, cyclic_gc_paused
from dsl.core import Domain, Recognition
from dsl.recognize.classes import classes as told, move as told_move
from dsl.recognize.components import Component, product
from dsl.recognize.explain import bind, build, Explanation, extend, Node, Recipes, Root, StepMemo
from dsl.recognize.follow import by_action, continuing
from dsl.recognize.instances import InstanceAnalysis, InstanceInfo
from dsl.recognize.keys import group_key, key_with_leaf
from dsl.recognize.pack import log_sum
from dsl.recognize.report import Report, shortest as _shortest, values
from dsl.recognize.lexicon import (Lexicon, Observation, check_observation, compile_lexicon, complete_arguments,
                                   parse_observation, show as show_atom)

BEAM = 256
"""Most explanations kept after each observation (the most probable ones). Ambiguous lexicons multiply
explanations with every observation; past the beam the report's probabilities are marked approximate.
Raise it with ``mgc recognize --beam N`` or ``Recognizer(..., beam=N)``."""

MAX_JOINT = 100_000
"""Most joint explanations `State.explanations` builds from the independent components (inspection only)."""

MAX_REMEMBERED = 4096
"""Most observed action texts (and, apart, ground actions) a `Recognizer` remembers as read, checked and bound
to its lexicon's entries, so that a stream's repeated actions are read once (a memory bound, not a limit on
the input: past it the memory is emptied and refilled as the stream goes on)."""

MAX_RECIPES = 65_536
"""Most group changes (`explain.Recipes`: recipes and groups found unchanged) a `Recognizer` keeps from one
observation to the next, and apart most summaries of explanations' group keys it keeps for its reports. A
memory bound for long streams over many objects, not a limit on the input: past it they are forgotten and
found again (the reports are the same either way)."""


class _History(NamedTuple):
    """The observations so far, newest first, as a chain (one more costs O(1), however long the stream)."""

    last: Observation
    before: "_History | None"


@dataclass(frozen=True)
class State:
    """The recognizer's state after some observations: independent components of explanations."""

    components: tuple[Component, ...] = ()
    history: _History | None = None
    size: int = 0
    rejected: tuple[int, ...] = ()

    @property
    def last(self) -> Observation | None:
        """The latest observation (accepted or rejected)."""
        return self.history.last if self.history else None

    @property
    def observed(self) -> tuple[Observation, ...]:
        """Every observation so far, in order (for inspection: O(n))."""
        out = []
        h = self.history
        while h is not None:
            out.append(h.last)
            h = h.before
        return tuple(reversed(out))

    @property
    def approximate(self) -> bool:
        """True once some beam cut explanations: the probabilities are then approximate."""
        return any(c.approximate for c in self.components)

    @property
    def count(self) -> int:
        """How many joint explanations (unpacked) the components stand for."""
        return math.prod(c.count for c in self.components)

    @property
    def explanations(self) -> tuple[tuple[float, Explanation], ...]:
        """The joint (packed) explanations, products of the components'; for inspection."""
        kept = math.prod(len(c.explanations) for c in self.components)
        if kept > MAX_JOINT:
            raise LimitExceeded(f"{kept} joint explanations: more than MAX_JOINT = {MAX_JOINT}; "
                                "inspect State.components instead")
        joint = product(self.components)
        return joint.explanations if joint else ((0.0, Explanation()),)


class Recognizer:
    """Plan recognition over one domain's recognition lexicon: `recognition`, else the domain's `recognize`
    block, else the lexicon derived from the methods (whose warnings are then in `diagnostics`)."""

    step_memo = StepMemo
    """What one observation's step shares between the explanations it extends (`explain.StepMemo`, made with
    the recognizer's `explain.Recipes`, kept from one observation to the next; the tests put one in that
    replays nothing, to compare)."""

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
        self.instances = InstanceAnalysis(self.lexicon)
        self.beam = beam
        self._by_action: dict[str, list] = {}
        for e in self.lexicon.entries:
            self._by_action.setdefault(e.action, []).append(e)
        self._renderer = None
        self._told = None
        """What the sentences say was done, per component while it lives (`render.Told`), made with the renderer."""
        self.factored = self._factorable()
        self.pack = pack
        self._weights: dict[tuple, tuple[float, int]] = {}
        self._joins: dict[tuple, tuple[tuple, float, int]] = {}
        self._kinds: list[tuple] = []
        self._group_facts: dict[int, tuple] = {}
        self._infos: dict[int, InstanceInfo] = {}
        """The analysis of a key with a weight, by number, until `_facts` reads it (so it is renamed back once)."""
        self._summaries: dict[int, tuple[Component, tuple[tuple, tuple]]] = {}
        self._show_cache: dict = {}
        self._read: dict[str, tuple[str, tuple[str, ...], tuple]] = {}
        """Per observed text that read and checked, its action, arguments and alternatives (`parse`)."""
        self._checked: set[tuple] = set()
        """The (action, arguments, alternatives) `check_observation` passed (`observe` checks each once)."""
        self._bound: dict[tuple[str, tuple[str, ...]], list] = {}
        """Per ground action, the lexicon's entries for it with their parameters bound (`bind`)."""
        self._recipes = Recipes()
        """How groups change, per group key and ground action (`explain.Recipes`): found once per recognizer."""
        self._kinds_facts: dict[tuple[int, ...], tuple] = {}
        """Per multiset of group keys (`Explanation.kinds`), what `_summarize` reads of it (`_kinds_summary`)."""
        self._said: tuple[dict, dict] = ({}, {})
        """The last report's `Completed` and `Pending` values by their fields, reused when they recur."""
        self._shown_done: dict[int, tuple[tuple, tuple]] = {}
        """Per `Explanation.done_names` (by id, the tuple kept with it), its categories as shown (`_done_shown`)."""

    def _factorable(self) -> bool:
        """Every entry has one parameter, not a declared object, carried by each of its categories: then
        every category of a goal instance's tree is on one object, and instances on different objects are
        independent (an instance never holds roots of two objects, and no entry relates them)."""
        for e in self.lexicon.entries:
            if len(e.params) != 1 or e.params[0] in self.lexicon.constants:
                return False
            for a in (e.result,) + tuple(m for layer in e.left + e.right for m in layer):
                if a.params != e.params:
                    return False
        return True

    def _touched(self, obs: Observation) -> frozenset[str] | None:
        """Objects the observation may involve (None: any component may be involved)."""
        if not self.factored:
            return None
        return frozenset(a for r in obs.readings() for a in r.args)

    # ------------------------------------------------------------------------------------------- weights

    def group_info(self, roots: tuple[Root, ...]) -> InstanceInfo:
        """What the goal instance holding `roots` can still become (see `instances`)."""
        return self.instances.analyze(group_key(roots))

    def _weigh(self, roots: tuple[Root, ...], joined: int | None = None) -> tuple[tuple, float, int]:
        """A group's key, log weight log w(G) (−inf when no goal instance can hold it) and the key's number
        (keys are numbered as they first appear, so explanations compare and look them up by a small int).

        With `joined` (the key number of the group `roots[:-1]`, and `roots[-1]` a leaf of the latest
        observation) the key is that group's with the leaf after its roots, at the next rank — what
        `group_key` gives, since the latest observation's index is above every index of the group — found
        once per (group key, leaf category)."""
        if joined is not None:
            leaf = roots[-1].category
            memo = (joined, leaf)
            hit = self._joins.get(memo)
            if hit is not None:
                return hit
            key = key_with_leaf(self._kinds[joined], leaf)
            if key is not None:
                hit = self._joins[memo] = (key,) + self._number(key)
                return hit
        key = group_key(roots)
        return (key,) + self._number(key)

    def _number(self, key: tuple) -> tuple[float, int]:
        """The log weight and number of a group key (numbered and analysed the first time it is seen)."""
        hit = self._weights.get(key)
        if hit is None:
            info = self.instances.analyze(key)
            w = info.weight
            hit = (math.log(w) if w > 0 else -math.inf, len(self._kinds))
            if w > 0:                       # a key some group may have: `_facts` reads its analysis once more
                self._infos[hit[1]] = info
            self._weights[key] = hit
            self._kinds.append(key)
        return hit

    def _admits(self, obs: Observation) -> "_Admits":
        """The names of the categories `obs` can make as the next observation of the group with key number `kid`
        (`InstanceInfo.follow`; None among them: any; empty: it cannot be its next observation), asked once
        per key and observation: ``admits(kid)``."""
        return _Admits(self, obs)

    def _shown(self, atom) -> str:
        """A finished root's category as reports print it (cached: finished roots repeat)."""
        text = self._show_cache.get(atom)
        if text is None:
            text = self._show_cache[atom] = self.lexicon.show(atom)
        return text

    def _inert(self, node: Node) -> bool:
        return not self.instances.consumable(node.category.name)

    # ------------------------------------------------------------------------------------------- stepping

    def initial(self) -> State:
        return State()

    def parse(self, text: str, index: int = 0, span: Span | None = None) -> Observation:
        """Read and check one observed action ``NAME(arg, …)``; a bare ``NAME`` stands for every fitting
        choice of objects (see `complete_arguments`). Raises a located `MgError`."""
        span = span or Span("<observations>", 1, 1, 1, 1 + len(text))
        hit = self._read.get(text)
        if hit is not None:                 # read and checked before: the same action, arguments, alternatives
            return Observation(hit[0], hit[1], index, span, hit[2])
        obs = parse_observation(text, index, span)
        obs = complete_arguments(self.domain, self.lexicon, obs)
        self._check(obs)
        if len(self._read) >= MAX_REMEMBERED:
            self._read.clear()
        self._read[text] = (obs.action, obs.args, obs.alternatives)
        return obs

    def _check(self, obs: Observation) -> None:
        """`check_observation`, once per action, arguments and alternatives (all it reads but the span)."""
        key = (obs.action, obs.args, obs.alternatives)
        if key not in self._checked:
            check_observation(self.domain, self.lexicon, obs)
            if len(self._checked) >= MAX_REMEMBERED:
                self._checked.clear()
            self._checked.add(key)

    def _choices(self, reading: Observation, constants: frozenset[str]) -> list:
        """The lexicon's entries for a ground reading with their parameters bound (`bind`), as (entry, binding);
        found once per action and arguments (the bindings are never changed: `unify` copies)."""
        key = (reading.action, reading.args)
        hit = self._bound.get(key)
        if hit is None:
            hit = [(e, s) for e in self._by_action.get(reading.action, ())
                   if (s := bind(e, reading, constants)) is not None]
            if len(self._bound) >= MAX_REMEMBERED:
                self._bound.clear()
            self._bound[key] = hit
        return hit

    @cyclic_gc_paused()     # a step and a report allocate many objects and no cycles (dsl.core.gcpause)
    def observe(self, state: State, obs: Observation) -> State:
        """The state after one more observation. An observation no explanation can absorb is *rejected*:
        it is recorded and left out, and the explanations stay as they were."""
        self._check(obs)
        obs = Observation(obs.action, obs.args, state.size, obs.span, obs.alternatives)
        history = _History(obs, state.history)
        touched = self._touched(obs)
        involved = [c for c in state.components if touched is None or c.objects & touched]
        others = tuple(c for c in state.components if not (touched is None or c.objects & touched))
        base = product(involved) or Component(frozenset(), ((0.0, Explanation()),))
        entries = base.packed()
        approximate = base.approximate
        if len(entries) > self.beam:
            entries, approximate = self._cut(entries), True
        consts = self.lexicon.constants
        choices = [(reading, self._choices(reading, consts)) for reading in obs.readings()]
        count = sum(len(c) for _, c in choices)
        objects = base.objects | (touched or frozenset())
        if not count:
            return State(state.components, history, state.size + 1, state.rejected + (obs.index,))
        log_p = -math.log(count)
        limited = [False]
        merged = self._packed(entries, choices, consts, limited, objects, approximate, log_p) if self.pack else \
            self._unpacked(self._steps(entries, choices, consts, limited), objects, approximate, log_p)
        if merged is None:                  # rejected; approximate if the limit dropped an extension
            components = state.components if not limited[0] else others + tuple(
                Component(c.objects, c.explanations, True, c.counts) for c in involved)
            return State(components, history, state.size + 1, state.rejected + (obs.index,))
        if limited[0]:
            merged = Component(merged.objects, merged.explanations, True, merged.counts)
        return State(others + (merged,), history, state.size + 1, state.rejected)

    def _steps(self, entries, choices, consts, limited: list[bool]):
        """(parent's class weight, parent's count, parent, its `explain.Move`s) for every kept explanation
        and reading of the observation; an extension past `instances.MAX_INSTANCE_ROOTS` is dropped alone
        (`memo.within`: the others are still found) and `limited` set. What `_unpacked` reads (and the
        tests' reference for `classes.classes`, which `_packed` uses)."""
        admitted, memo = self._sharing(choices)
        weigh, inert, pack = self._weigh, self._inert, self.pack
        for lw, expl, n in entries:
            for (reading, chosen), admits in zip(choices, admitted):
                moves: list = []
                try:
                    moves.extend(extend(expl, chosen, reading, consts, weigh, inert, pack, admits, memo))
                except LimitExceeded:   # the moves found before it are kept
                    limited[0] = True
                yield lw, n, expl, moves
        limited[0] = limited[0] or memo.limited > 0

    def _sharing(self, choices) -> tuple[list, StepMemo]:
        """Each reading's `admits` and the step's memo of each group's changes, for every explanation that
        holds the group (made with the recognizer's recipes, emptied past `MAX_RECIPES`)."""
        admitted = [self._admits(reading) for reading, _ in choices]
        if len(self._recipes.recipes) + len(self._recipes.dead) > MAX_RECIPES:
            self._recipes = Recipes()
        return admitted, self.step_memo(self._recipes)

    def _cut(self, entries):
        """The `beam` heaviest (packed) explanations, in their order."""
        keep = sorted(range(len(entries)), key=lambda i: (-entries[i][0], i))[: self.beam]
        return tuple(entries[i] for i in sorted(keep))

    def _unpacked(self, steps, objects: frozenset[str], approximate: bool, log_p: float) -> Component | None:
        """The explanations one by one, most probable first (the reference `pack=False` keeps)."""
        is_goal = self.lexicon.is_goal
        out = [(lw + move.delta(parent, log_p), build(parent, move, log_p, is_goal))
               for lw, _, parent, moves in steps for move in moves]
        if not out:
            return None
        out.sort(key=lambda p: -p[0])
        return Component(objects, tuple(out[: self.beam]), approximate or len(out) > self.beam)

    def _packed(self, entries, choices, consts, limited: list[bool], objects: frozenset[str], approximate: bool,
                log_p: float) -> Component | None:
        """The new explanations merged into classes (`classes.classes`: told as the moves are found, weights
        and counts summed); the classes most probable first (ties in the order they arose). Only the first
        explanation of each class is built, after the cut and for the classes kept: it stands for the class
        (`build(parent, move)`)."""
        admitted, memo = self._sharing(choices)
        classes = told(entries, choices, admitted, memo, consts, self._weigh, self._inert, True, log_p, limited)
        limited[0] = limited[0] or memo.limited > 0
        if not classes:
            return None
        kept = list(classes.values())
        totals = [log_sum(c[4]) if type(c[4]) is list else c[4] for c in kept]
        order = sorted(range(len(kept)), key=totals.__getitem__, reverse=True)  # ties by arrival: sort is stable
        cut = len(order) > self.beam
        order = order[: self.beam]
        is_goal = self.lexicon.is_goal
        return Component(objects, tuple((totals[i], build(c[0], told_move(c), log_p, is_goal, c[6], c[7]))
                                        for i in order for c in (kept[i],)),
                         approximate or cut, tuple(kept[i][5] for i in order))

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
        if state.rejected or not state.size:
            return frozenset()
        n = state.size
        out = set()
        if len(state.components) != 1:
            return frozenset()
        for _, e in state.components[0].explanations:
            roots = e.roots
            if len(roots) == 1 and isinstance(roots[0], Node) and roots[0].lo == 0 and roots[0].hi == n - 1 \
                    and len(roots[0].observations()) == n:
                out.add(self.lexicon.show(roots[0].category))
        return frozenset(out)

    @cyclic_gc_paused()     # a step and a report allocate many objects and no cycles (dsl.core.gcpause)
    def report(self, state: State, render: bool = False) -> Report:
        """Completed tasks and goals, pending goals with what they lack and what comes next, probabilities;
        with `render`, also `sentences` in the operator's controlled language (see `render`).

        Components are independent, so across them P(x) = 1 − Π_c (1 − P_c(x)). A pending goal's `missing` is
        the shortest remainder any explanation gives it, and `next` every action that some explanation allows
        as its instance's next step. The sentences speak of the most parsimonious explanations only (those
        with the fewest goal instances): what they say comes next and remains is read from those."""
        last = state.last
        completed: dict[str, list] = {}
        pending: dict[str, list] = {}
        cache = {}
        for c in state.components:
            hit = self._summaries.get(id(c))
            summary = hit[1] if hit is not None and hit[0] is c else self._summarize(c)
            cache[id(c)] = (c, summary)
            done, pend = summary
            for key, p, goal in done:
                entry = completed.get(key)
                if entry is None:
                    completed[key] = [1.0 - p, goal]
                else:
                    entry[0] *= 1.0 - p
            for key, p, missing, nxt, said in pend:
                entry = pending.get(key)
                if entry is None:
                    pending[key] = [1.0 - p, missing, nxt, said]
                    continue
                entry[0] *= 1.0 - p
                entry[1] = min(entry[1], missing, key=_shortest)
                entry[2] = tuple(sorted(set(entry[2]) | set(nxt)))
                if said[0] < entry[3][0]:
                    entry[3] = said
                elif said[0] == entry[3][0]:
                    entry[3] = (said[0], min(said[1], entry[3][1], key=_shortest), entry[3][2] | said[2])
        self._summaries = cache
        comp, pend, self._said = values(completed, pending, self._said)
        text: tuple[str, ...] = ()
        if render:
            if self._renderer is None:
                from dsl.recognize.render import Renderer, Told
                self._renderer = Renderer(self.domain)
                self._told = Told(self._renderer, partial(show_atom, constants=self.lexicon.constants,
                                                          names=dict(self.lexicon.param_names)), self._shown)
            from dsl.recognize.render import sentences
            shown = [c.task for c in comp if c.probability >= 0.5]
            told = self._told(state.components, shown)
            text = sentences(self._renderer, [told[t] for t in shown],
                             [(p.goal, sorted(pending[p.goal][3][2]), list(pending[p.goal][3][1]))
                              for p in pend if p.probability >= 0.5])
        return Report(state.size, str(last) if last else "",
                      bool(state.rejected and last and state.rejected[-1] == last.index),
                      comp, pend, state.count, state.approximate, text)

    def _facts(self, kid: int) -> tuple[tuple[tuple[str, bool], ...], tuple, float, dict, tuple]:
        """Per group key (by number): its complete roots' (category, whether a goal), its pending labels, its
        weight, its next steps (`InstanceInfo.follow`, by action: `follow.by_action`), and per pending label
        (goal, 1 − π(goal)/w): the chance that the group is not that instance."""
        hit = self._group_facts.get(kid)
        if hit is None:
            key = self._kinds[kid]
            info = self._infos.pop(kid, None) or self.instances.analyze(key)
            show = self.lexicon.show
            complete = tuple(dict.fromkeys((show(d[1]), self.lexicon.is_goal(d[1].name)) for d in key if d[0] == 0))
            hit = (complete, info.pending, info.weight, by_action(info.follow),
                   tuple((label.goal, 1.0 - label.prior / info.weight) for label in info.pending))
            self._group_facts[kid] = hit
        return hit

    def _kinds_summary(self, kinds: tuple[int, ...]) -> tuple[dict[str, bool], dict[str, float], tuple[int, ...]]:
        """What an explanation's groups say in `_summarize`, a function of their sorted key numbers alone: the
        complete roots shown (whether a goal), per pending goal the chance that no group is that instance
        (Π (1 − π(g)/w(G)), in the order of the groups), and the distinct key numbers."""
        seen: dict[str, bool] = {}
        survive: dict[str, float] = {}
        distinct = []
        known, n, i = self._group_facts, len(kinds), 0
        while i < n:                              # equal groups side by side: each distinct one once
            kid, j = kinds[i], i + 1
            while j < n and kinds[j] == kid:
                j += 1
            complete, _, _, _, apart = known.get(kid) or self._facts(kid)
            for key, goal in complete:
                seen[key] = goal
            for goal, keep in apart:
                survive[goal] = survive.get(goal, 1.0) * (keep if j - i == 1 else keep ** (j - i))
            distinct.append(kid)
            i = j
        return seen, survive, tuple(distinct)

    def _done_shown(self, names: tuple) -> tuple[tuple[str, bool], ...]:
        """`Explanation.done_names` as reports show them, each shown once (kept per tuple while it lives)."""
        hit = self._shown_done.get(id(names))
        if hit is None or hit[0] is not names:
            if len(self._shown_done) >= MAX_RECIPES:
                self._shown_done.clear()
            hit = self._shown_done[id(names)] = (names, tuple(dict((self._shown(a), g) for a, g in names).items()))
        return hit[1]

    def _summarize(self, component: Component) -> tuple[tuple, tuple]:
        """P_c(x complete) and P_c(g pending) with what g lacks and may do next, within one component."""
        weights = [lw for lw, _ in component.explanations]
        top = max(weights)
        z = sum(math.exp(w - top) for w in weights)
        completed: dict[str, list] = {}
        pending: dict[str, float] = {}
        by_size: dict[int, list] = {}            # instances of an explanation → its groups' distinct key numbers
        summaries, finished = self._kinds_facts, {}
        for lw, e in component.explanations:
            p = math.exp(lw - top) / z
            kinds = e.kinds
            facts = summaries.get(kinds)
            if facts is None:
                if len(summaries) >= MAX_RECIPES:
                    summaries.clear()
                facts = summaries[kinds] = self._kinds_summary(kinds)
            complete, survive, distinct = facts
            done = finished.get(id(e.done_key))    # per finished roots (shared by many explanations)
            if done is None or done[0] is not e.done_key:
                done = finished[id(e.done_key)] = (e.done_key, sum(n for _, n in e.done_key))
            size = len(kinds) + done[1]
            held = by_size.get(size)
            if held is None:
                by_size[size] = [distinct]
            else:
                held.append(distinct)
            for key, goal in complete.items():
                entry = completed.get(key)
                if entry is None:
                    completed[key] = [p, goal]
                else:
                    entry[0] += p
            if e.done_names:                      # the finished roots' categories the groups do not show
                for key, goal in self._done_shown(e.done_names):
                    if key in complete:
                        continue
                    entry = completed.get(key)
                    if entry is None:
                        completed[key] = [p, goal]
                    else:
                        entry[0] += p
            for goal, keep in survive.items():
                pending[goal] = pending.get(goal, 0.0) + p * (1.0 - keep)
        smallest: dict[int, int] = {}            # group key → fewest instances of an explanation holding it
        for size in sorted(by_size):
            for kid in set().union(*by_size[size]).difference(smallest):
                smallest[kid] = size
        facts: dict[str, list] = {}
        for key, size in smallest.items():
            for label in self._facts(key)[1]:
                entry = facts.get(label.goal)
                if entry is None:
                    facts[label.goal] = [label.missing, set(label.next), size, label.missing, set(label.next)]
                    continue
                entry[0] = min(entry[0], label.missing, key=_shortest)
                entry[1].update(label.next)
                if size < entry[2]:
                    entry[2:] = [size, label.missing, set(label.next)]
                elif size == entry[2]:
                    entry[3] = min(entry[3], label.missing, key=_shortest)
                    entry[4].update(label.next)
        return (tuple((k, v[0], v[1]) for k, v in completed.items()),
                tuple((k, p, facts[k][0], tuple(sorted(facts[k][1])), (facts[k][2], facts[k][3], frozenset(facts[k][4])))
                      for k, p in pending.items() if p > 0))


def recognize(domain: Domain, actions, **options) -> list[Report]:
    """One `Report` after each of `actions` (texts such as ``"GO_TO(block1)"``); options go to `Recognizer`."""
    return Recognizer(domain, **options).run(actions)


class _Admits(dict):
    """`Recognizer._admits`: per key number, the names of the categories an observation can make as the group's
    next observation, found the first time it is asked for (a call on a known key is a dict lookup)."""

    __slots__ = ("recognizer", "obs")
    __call__ = dict.__getitem__

    def __init__(self, recognizer: Recognizer, obs: Observation) -> None:
        super().__init__()
        self.recognizer, self.obs = recognizer, obs

    def __missing__(self, kid: int) -> frozenset[str | None]:
        obs = self.obs
        hit = self[kid] = continuing(self.recognizer._facts(kid)[3].get(obs.action, ()), obs.args)
        return hit
