"""Reports in the operator's controlled language, through the domain's own CCG lexicon (seed 000, Fig. 2).

A task term ``grasp(block1)`` is rendered as a command phrase of the lexicon ("grasp the block"): a verb whose
λ-term is ``\\x. grasp(x)`` (category S/NP, or S/PP with a PP/NP preposition such as "to"; for two arguments
``\\x. \\l. put_on(x, l)`` of category (S/PP)/NP, "put the block on the table"), and noun phrases
"the [adjective] noun" that describe the objects uniquely. Every candidate is parsed back with `dsl.ccg` and
translated, and only a phrase whose task network is exactly that one task is used — so what the operator reads
is a command the robot would understand as the same task. Categories with no task of the same name (the
seed's ``PreGrasp``) are not rendered, except a category that one action completes on its own (``GO_TO(o) :
MoveTo(o)``), which is rendered as that action. Results are cached on the instance.

The sentences (`sentences`) say what was done — a complete root's phrase, or, for an intermediate category,
those of its parts — and what remains: the next steps and the rest of what is missing. An action the lexicon
has no phrase for is given as it would be observed (``CLOSE_FINGERS(block1)``), so every shipped domain's
report says both, whatever its lexicon covers. What was done is described once per component of the state
(`Told`), a phrase found once per text.
"""
from __future__ import annotations

from itertools import product
from typing import Callable

from dsl.core import Atomic, Functor
from dsl.core import MgError
from dsl.core import Domain
from dsl.core import App, Const, Lam, Var
from dsl.core import TaskInstance
from dsl.recognize.explain import Node


MAX_TEXTS = 4096
"""Most report texts (``pick_up(block1)``) a `Renderer` remembers the phrase of (a memory bound: past it the
memory is emptied and refilled)."""


def _key(name: str) -> str:
    return name.replace("_", "").lower()


class Renderer:
    """Command phrases for task terms of one domain (None when the lexicon has no phrase for the term)."""

    def __init__(self, domain: Domain):
        self.domain = domain
        self._tasks = {_key(n): n for n in list(domain.operator_map) + list(domain.task_map)}
        # A recognition category that one action alone completes (``GO_TO(o) : MoveTo(o)``) stands for it.
        for entry in (domain.recognition.entries if domain.recognition else ()):
            if isinstance(entry.category, Atomic) and entry.action in domain.operator_map:
                self._tasks.setdefault(_key(entry.category.name), entry.action)
        self._cache: dict[tuple[str, tuple[str, ...]], str | None] = {}
        self._by_text: dict[str, str | None] = {}

    def task_of(self, category: str) -> str | None:
        """The operator or task a recognition category stands for (``PickUp`` → ``pick_up``), if any."""
        return self._tasks.get(_key(category))

    def phrase(self, name: str, args: tuple[str, ...]) -> str | None:
        task = self.task_of(name)
        if task is None or any(a.startswith("?") for a in args):
            return None
        key = (task, args)
        if key not in self._cache:
            self._cache[key] = self._find(task, args)
        return self._cache[key]

    def phrase_of(self, text: str) -> str | None:
        """Render ``Name(a, b)`` as given in reports (cached per text: reports repeat them)."""
        try:
            return self._by_text[text]
        except KeyError:
            pass
        name, _, rest = text.partition("(")
        args = tuple(a.strip() for a in rest.rstrip(")").split(",") if a.strip())
        phrase = self.phrase(name, args)
        if len(self._by_text) >= MAX_TEXTS:
            self._by_text.clear()
        self._by_text[text] = phrase
        return phrase

    # -------------------------------------------------------------------------------------------------

    def _find(self, task: str, args: tuple[str, ...]) -> str | None:
        verbs = self._verbs(task, len(args))
        if not verbs:
            return None
        if not args:
            candidates = [v for v, _ in verbs]
        elif len(args) == 1:
            nps = self._noun_phrases(args[0])
            candidates = [f"{v} {prep}{np}" for (v, prep), np in product(verbs, nps)]
        elif len(args) == 2:
            first, second = self._noun_phrases(args[0]), self._noun_phrases(args[1])
            candidates = [f"{v} {a} {prep}{b}" for (v, prep), a, b in product(verbs, first, second)]
        else:
            return None
        for text in candidates:
            if self._parses_to(text, TaskInstance(task, args)):
                return text
        return None

    def _verbs(self, task: str, arity: int) -> list[tuple[str, str]]:
        """(verb phrase, preposition + space or "") pairs whose λ-term is the task applied to its argument."""
        preps = [e.text for e in self.domain.lexicon if isinstance(e.category, Functor)
                 and str(e.category) == "PP/NP"]
        out = []
        for e in self.domain.lexicon:
            sem, cat = e.semantics, e.category
            if arity == 0 and isinstance(sem, Const) and sem.name == task and str(cat) == "S":
                out.append((e.text, ""))
            if arity == 1 and isinstance(sem, Lam) and isinstance(sem.body, App) \
                    and sem.body.fn == Const(task) and sem.body.args == (Var(sem.var),):
                if str(cat) == "S/NP":
                    out.append((e.text, ""))
                elif str(cat) == "S/PP":
                    out.extend((e.text, p + " ") for p in preps)
            if arity == 2 and isinstance(sem, Lam) and isinstance(sem.body, Lam) \
                    and isinstance(sem.body.body, App) and sem.body.body.fn == Const(task) \
                    and sem.body.body.args == (Var(sem.var), Var(sem.body.var)) and str(cat) == "(S/PP)/NP":
                out.extend((e.text, p + " ") for p in preps)      # "put" the block "on" the table
        return out

    def _noun_phrases(self, obj: str) -> list[str]:
        decl = self.domain.object_map.get(obj)
        if decl is None:
            return []
        chain = self.domain.supertypes(decl.type)
        nouns = [e.text for e in self.domain.lexicon if str(e.category) == "N" and isinstance(e.semantics, Const)
                 and e.semantics.name in chain]
        facts = {a.predicate for a in self.domain.init if not a.negated and a.args == (obj,)}
        adjectives = []
        for e in self.domain.lexicon:
            s = e.semantics
            if str(e.category) == "N/N" and isinstance(s, Lam) and isinstance(s.body, App) \
                    and s.body.fn == Const("and") and any(isinstance(a, Const) and a.name in facts
                                                         for a in s.body.args):
                adjectives.append(e.text)
        dets = [e.text for e in self.domain.lexicon if str(e.category) == "NP/N"]
        out = [f"{d} {n}" for d in dets for n in nouns]
        out += [f"{d} {a} {n}" for d in dets for a in adjectives for n in nouns]
        return out

    def _parses_to(self, text: str, task: TaskInstance) -> bool:
        from dsl.ccg import parse_command
        try:
            result = parse_command(self.domain, text)
        except MgError:
            return False
        net = result.network if result.ok else None
        return net is not None and list(net.alpha.values()) == [task]


def _observed(text: str) -> bool:
    """True for an observed action's text ``NAME(args)`` with no unbound parameter."""
    return "(" in text and "?" not in text


def describe(renderer: Renderer, node) -> list[tuple[int, str]]:
    """What a complete root did, as (observation index, phrase) in the order observed: its category's phrase
    if it has one, else those of its parts and of its own action (an action with no phrase as observed,
    ``GO_TO(block1)``); intermediate categories such as the seed's ``PreGrasp`` are told by their parts."""
    phrase = renderer.phrase_of(str(node.category))
    if phrase:
        return [(node.lo, phrase)]
    out = [p for c in node.children for p in describe(renderer, c)]
    out.append((node.anchor, renderer.phrase_of(node.action) or node.action))
    return sorted(out)


def earliest(renderer: Renderer, nodes: list) -> list[tuple[int, str]]:
    """The earliest of the descriptions (`describe`) of `nodes` — complete roots of one category — as the
    sentences tell what was done ([] for none)."""
    return min((describe(renderer, n) for n in nodes), default=[])


class Told:
    """What the sentences say was done, per category: the earliest description (`earliest`) of its complete
    roots in the explanations kept. The earliest of all the components' roots is the earliest of each
    component's earliest, so each component's are found once, while it lives (one observation changes one
    component). `show` prints a root's category as reports do, `shown` a finished root's."""

    def __init__(self, renderer: Renderer, show: Callable[[Atomic], str], shown: Callable[[Atomic], str]):
        self.renderer = renderer
        self._show, self._shown = show, shown
        self._cache: dict[int, tuple] = {}
        """Per component of the last call (by id, kept with it): its complete roots by category, and the
        earliest descriptions found of them."""

    def __call__(self, components, keys: list[str]) -> dict[str, list[tuple[int, str]]]:
        out: dict[str, list[tuple[int, str]]] = {}
        cache = {}
        for c in components:
            hit = self._cache.get(id(c))
            if hit is None or hit[0] is not c:
                hit = (c, self._examples(c), {})
            cache[id(c)] = hit
            _, examples, told = hit
            for k in keys:
                nodes = examples.get(k)
                if nodes is None:
                    continue
                d = told.get(k)
                if d is None:
                    d = told[k] = earliest(self.renderer, nodes)
                if k not in out or d < out[k]:
                    out[k] = d
        self._cache = cache
        return {k: out.get(k, []) for k in keys}

    def _examples(self, component) -> dict[str, list[Node]]:
        """The complete roots of the explanations of `component`, by category as reports show it, in order."""
        out: dict[str, list[Node]] = {}
        for _, e in component.explanations:
            for g in e.groups:
                for r in g.roots:
                    if type(r) is Node:
                        out.setdefault(self._show(r.category), []).append(r)
            for (atom, _), node in zip(e.done_names, e.done_examples):
                out.setdefault(self._shown(atom), []).append(node)
        return out


def _step(renderer: Renderer, text: str) -> str | None:
    """A step of what remains: its phrase, else the action as it would be observed; None for a category
    that is no task (an intermediate one) or an action with an unknown parameter."""
    phrase = renderer.phrase_of(text)
    if phrase:
        return phrase
    name = text.partition("(")[0]
    return text if _observed(text) and name in renderer.domain.operator_map else None


def sentences(renderer: Renderer, completed: list[list[tuple[int, str]]],
              pending: list[tuple[str, list[str], list[str]]]) -> tuple[str, ...]:
    """``I have done: grasp the block.``, ``To pick up the block, next I will: lift up the block.`` and, when
    more remains, ``After that I still have to: …`` — from the completed categories (`completed`: for each,
    the earliest description of its complete roots in the explanations kept, `earliest`; what was done is told
    in the order observed) and the pending goals (goal, next, missing) given. A goal with no phrase (or an
    unknown parameter) is left out."""
    out = []
    done: list[str] = []
    timed = [p for told in completed for p in told]
    for _, phrase in sorted(timed):
        if phrase not in done:
            done.append(phrase)
    if done:
        out.append("I have done: " + "; ".join(done) + ".")
    for goal, nxt, missing in pending:
        g = renderer.phrase_of(goal)
        if not g:
            continue
        steps = list(dict.fromkeys(p for p in (_step(renderer, a) for a in nxt) if p))
        later = list(dict.fromkeys(p for p in (_step(renderer, m) for m in missing) if p and p not in steps))
        if steps:
            out.append(f"To {g}, next I will: " + " or ".join(steps) + ".")
        else:
            out.append(f"I am still to: {g}.")
        if later:
            out.append("After that I still have to: " + "; ".join(later) + ".")
    return tuple(out)
