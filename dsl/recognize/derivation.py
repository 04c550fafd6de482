"""The recognition lexicon derived from the methods — the unified formalism (seed 000, Sections V.A–B).

A method ``T(x) → (subtasks, ≺)`` is recognised when its *last* observed action arrives, and the last action
belongs to a maximal subtask. So each maximal subtask m anchors one entry (several maximal subtasks give
several entries: the lexical ambiguity ELEXIR uses). If m is an action A, the entry is
``A : T(x) \\ L1 \\ … \\ Lk`` where the layers encode the rest of the partial order, innermost (earliest)
first: a series-parallel order is a series of layers, a layer is a set of unordered parts, and a part that is
itself a series gets an intermediate category (the seed's ``PreGrasp``) with entries of its own. If m is a
compound task, it is replaced by each of its methods (Definition 5: what preceded m precedes all of its
subtasks) and the maximal subtasks of that method anchor instead — unless that would recurse, in which case
a recursive m that comes after all the other subtasks becomes a rightward argument of the entries anchored
on the rest. Primitive subtasks that are not anchors get
their own category ``A(x) : A(x)``; compound subtasks are the categories of their tasks.

Not expressible, and reported as warnings naming the method (never approximated silently): orders that are
not series-parallel (W861), recursion through a maximal subtask that is not after all the method's other
subtasks (W862; recursion after all of them, ``loop → step loop``, becomes a rightward argument:
``STEP : loop / loop``), and methods with more than `MAX_OPTIONAL` subtasks that may decompose into nothing
(W863). Where the recursive task is the method's own, reached through the unfolding of another task
(``T → T T1, T1 → T``), it is also unfolded once more and read from the left (``T\\T``).

Tasks are derived a component of the task graph at a time (an edge from a task to those its methods may end
with), those a task may end with first. Once a task is *finished* its lexicon is complete, and a method that
ends with it (after all its other subtasks) takes its *root entries* (those whose result is the task) with the
rest before them, instead of unfolding its methods again in a context whose cuts would lose readings: ``T3 →
A2 T1`` with T1's ``A1 : T1\\T0`` gives ``A1 : (T3\\A2)\\T0``. A unit ``T1 → T2`` (one subtask, a task) is
T2's root entries under T1's name, also within a component (until nothing changes), so a task that reaches a
left recursion through units of others (``T1 → T2 → T0``, ``T0 → T0 T1``) reads all of T0's language. Each
task is derived once and shared, so the lexicon does not grow with the paths to it; entries are kept once up
to the names of their variables.

A task with a method without subtasks (the IPC's "already achieved" methods) may leave no observation: where
it is a subtask, each method is derived once per choice of such subtasks left out, the order kept through
them. A unit recursion met while unfolding (the recursive task is all that is left, ``s(x, y) → s(y, x)``)
unfolds until its pattern of arguments repeats.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from itertools import combinations
from typing import Iterable

import networkx as nx

from dsl.core import Atomic, Category, Functor, SetFunctor
from dsl.core import Diagnostic, warning
from dsl.core import Domain, Method, Param, RecEntry, Recognition
from dsl.core import names
from dsl.recognize.entry_terms import build, innermost, leftward, rename, replace_innermost, shape, unify, variables_of

MAX_PARTS = 256
"""Most intermediate categories one derivation creates. Parts are shared up to relabelling, which ends the
unfolding of recursive tasks; the bound stops methods whose extra variables make every unfolding new."""

MAX_OPTIONAL = 8
"""Most subtasks of one method that may decompose into nothing (a task with a method without subtasks, the
IPC's "already achieved" methods). Each such subtask may be left out, so a method gives one variant per
subset of them: 2^8 = 256 at most; past the bound the method is reported (W863) and only its variant with
every subtask present is derived."""

Element = tuple[str, tuple[str, ...]]          # (task or action name, argument names)
Tree = tuple                                     # ("leaf", label) | ("series"|"parallel", [Tree, …])


@dataclass(frozen=True)
class Derivation:
    """The derived lexicon and the warnings for the methods it cannot express."""

    recognition: Recognition
    diagnostics: tuple[Diagnostic, ...] = ()


def derive_recognition(domain: Domain, goals: Iterable[str] | None = None) -> Recognition:
    """The recognition lexicon derived from `domain`'s methods (see `derive` for the warnings and `goals`)."""
    return derive(domain, goals).recognition


def derive(domain: Domain, goals: Iterable[str] | None = None) -> Derivation:
    """Derive the recognition lexicon; methods it cannot express are reported, with their names and spans.

    Its goals are `goals` (task names; "every task with a method" is ``domain.methods_by_task``) or by default
    the tasks an operator can ask for and those at the top of the hierarchy (`goal_tasks`)."""
    d = _Deriver(domain)
    d.nullable = nullable_tasks(domain)
    objects = frozenset(domain.object_map)
    methods = tuple(variables_apart(m, objects) for m in domain.methods)
    for m in methods:
        d.methods_by_task.setdefault(m.task, []).append(m)
    d.derive_all()
    chosen = goal_tasks(domain) if goals is None else tuple(goals)
    return Derivation(Recognition(tuple(d.entries), chosen, derived=True, span=domain.span), tuple(d.diags))


def goal_tasks(domain: Domain) -> tuple[str, ...]:
    """The goals of a derived lexicon: the tasks (with methods) an operator can ask for — those the command
    lexicon's λ-terms name (``"grasp" := \\x. grasp(x)``) — and the tasks a problem asks for: those of the domain's
    initial task network (``init tasks``, HDDL's ``:htn``), or without one, those at the top of the hierarchy, which
    no method of another task leads to (the source components of the task graph, an edge from each task to the
    compound subtasks of its methods, so a recursive top task such as ``do_put_on → … do_put_on`` is one). These are
    the intentions a plan may be for. The initial network's tasks come first because a source component may hold
    several tasks that lead to each other: Logistics' ``ACHIEVE_AT`` ↔ ``ACHIEVE_IN0`` made the sub-tasks goals
    whose instances outranked the plan's own, and Freecell's asked-for ``ACHIEVE_HOME`` is below its top. A task
    that is no goal is only ever a part of one: it is reported completed (``"goal": false``) where it is, never an
    instance of its own paying a goal's prior — counting every sub-task as a goal let a plan split into many small
    instances whose summed weight outweighed the plan's own goal. In declaration order.

    >>> from dsl.core import Subtask, TaskDecl
    >>> d = Domain("d", tasks=(TaskDecl("top"), TaskDecl("sub")), methods=(
    ...     Method("m", "top", (), (), (), (Subtask("s", "sub", ()),)), Method("n", "sub", (), (), (), ())))
    >>> goal_tasks(d)
    ('top',)
    """
    graph = nx.DiGraph()
    graph.add_nodes_from(domain.methods_by_task)
    for m in domain.methods:
        graph.add_edges_from((m.task, s.task) for s in m.subtasks if s.task in domain.methods_by_task)
    chosen = set(asked_tasks(domain)) & graph.nodes
    if not chosen:
        components = nx.condensation(graph)
        chosen = {t for c in components if components.in_degree(c) == 0 for t in components.nodes[c]["members"]}
    for entry in domain.lexicon:
        chosen |= names(entry.semantics) & graph.nodes
    return tuple(t.name for t in domain.tasks if t.name in chosen)


def asked_tasks(domain: Domain) -> frozenset[str]:
    """The names of the tasks the domain's initial task network asks for (none without one; a lifted network
    is the one task standing for it, whose instance is the whole plan).

    >>> from dsl.core import TaskDecl, TaskInstance, TaskNetwork
    >>> d = Domain("d", tasks=(TaskDecl("top"),), methods=(Method("m", "top", (), (), (), ()),),
    ...            network=TaskNetwork.build([("t1", TaskInstance("top"))]))
    >>> sorted(asked_tasks(d))
    ['top']
    """
    if domain.network is None:
        return frozenset()
    return frozenset(t.name for t in domain.network.alpha.values())


def nullable_tasks(domain: Domain) -> frozenset[str]:
    """Tasks that can decompose into no action at all: a method without subtasks, or one whose subtasks all
    can (a fixpoint). Such a task leaves no observation; where it is a subtask, it may be left out."""
    out: set[str] = set()
    changed = True
    while changed:
        changed = False
        for m in domain.methods:
            if m.task not in out and all(s.task in out for s in m.subtasks):
                out.add(m.task)
                changed = True
    return frozenset(out)


def free_name(name: str, taken: frozenset[str] | set[str]) -> str:
    """`name`, or `name` with ``_`` appended until it is none of `taken`.

    >>> free_name("car1", {"car1", "car1_"}), free_name("x", {"car1"})
    ('car1__', 'x')
    """
    while name in taken:
        name += "_"
    return name


def variables_apart(method: Method, objects: frozenset[str]) -> Method:
    """The method with every variable (its task's arguments and its parameters) that has a declared object's
    name renamed apart. A method's variables are variables whatever their names (the planner binds them so);
    in a recognition lexicon a declared object's name is a constant, so ``car1`` kept would only match the
    object car1 (the HDDL domains name variables ``?car1`` beside objects ``car1``).

    >>> from dsl.core import Param, Subtask
    >>> m = Method("m", "t", ("car1",), (Param("car1", "car"),), (), (Subtask("s", "drive", ("car1", "p")),))
    >>> variables_apart(m, frozenset({"car1", "p"})).subtasks[0].args
    ('car1_', 'p')
    """
    own = set(method.task_args) | {p.name for p in method.params}
    clash = own & objects
    if not clash:
        return method
    taken = set(objects) | own | {a for s in method.subtasks for a in s.args}
    rename: dict[str, str] = {}
    for v in sorted(clash):
        rename[v] = free_name(v, taken)
        taken.add(rename[v])
    return replace(method, task_args=tuple(rename.get(a, a) for a in method.task_args),
                   params=tuple(replace(p, name=rename.get(p.name, p.name)) for p in method.params),
                   subtasks=tuple(replace(s, args=tuple(rename.get(a, a) for a in s.args))
                                  for s in method.subtasks))


def series_parallel(labels: list[str], order: set[tuple[str, str]]) -> Tree | None:
    """The series-parallel decomposition of a strict partial order (transitively closed `order`), or None.

    Parallel parts are the weakly connected components of the order graph; series parts are the connected
    components of its incomparability graph, in order. An order that is neither (an "N") is not series-parallel.

    >>> chain = ["a", "b", "c", "d", "e", "g"]
    >>> before = {(x, y) for i, x in enumerate(chain) for y in chain[i + 1:] if {x, y} != {"d", "e"}}
    >>> [t[1] if t[0] == "leaf" else "{d, e}" for t in series_parallel(chain, before)[1]]
    ['a', 'b', 'c', '{d, e}', 'g']
    """
    if len(labels) == 1:
        return ("leaf", labels[0])
    g = nx.DiGraph()
    g.add_nodes_from(labels)
    g.add_edges_from((a, b) for a, b in order if a in g and b in g)
    position = {l: i for i, l in enumerate(labels)}
    comps = [sorted(c, key=position.get) for c in nx.weakly_connected_components(g)]
    if len(comps) > 1:
        parts = [series_parallel(c, order) for c in sorted(comps, key=lambda c: position[c[0]])]
        return None if any(p is None for p in parts) else ("parallel", parts)
    incomparable = nx.complement(g.to_undirected())
    blocks = [sorted(c, key=position.get) for c in nx.connected_components(incomparable)]
    if len(blocks) == 1:
        return None
    # a block's earliest element has every element of the blocks before it as its predecessors and no other
    # (the sum over a block's elements would put a block of two after a later block of one)
    blocks.sort(key=lambda c: min(sum(1 for x in labels if (x, y) in order) for y in c))
    parts = [series_parallel(c, order) for c in blocks]
    return None if any(p is None for p in parts) else ("series", parts)


@dataclass
class _Deriver:
    domain: Domain
    entries: list[RecEntry] = field(default_factory=list)
    diags: list[Diagnostic] = field(default_factory=list)
    _seen: set = field(default_factory=set)
    _parts: dict = field(default_factory=dict)
    _reported: set = field(default_factory=set)
    _units: set = field(default_factory=set)
    roots: dict[str, list[RecEntry]] = field(default_factory=dict)
    """Each task's root entries (the innermost result is the task, derived from its own methods or units)."""
    finished: set[str] = field(default_factory=set)
    """Tasks whose lexicon is complete: a greatest subtask of one of them is composed from its root entries."""
    _order: dict[int, int] = field(default_factory=dict)
    nullable: frozenset[str] = frozenset()
    methods_by_task: dict[str, list[Method]] = field(default_factory=dict)
    """The domain's methods by task, each with its variables renamed apart from the objects
    (`variables_apart`)."""

    # ------------------------------------------------------------------------------------------ helpers

    def _add(self, entry: RecEntry, root: str | None = None) -> bool:
        """Add `entry` unless an entry equal up to the names of its variables is there; `root` is the task
        whose root entry it is. True if it was added."""
        key = shape(entry, self.domain.object_map)
        if key in self._seen:
            return False
        self._seen.add(key)
        self.entries.append(entry)
        if root is not None and innermost(entry.category).name == root:
            self.roots.setdefault(root, []).append(entry)
        return True

    def _warn(self, method: Method, code: str, message: str) -> None:
        if (method.name, code) not in self._reported:
            self._reported.add((method.name, code))
            self.diags.append(warning(code, f"method {method.name}: {message}", method.span))

    def _variables(self, method: Method) -> set[str]:
        """The method's variables: its task's arguments, its parameters, and any other name that is no
        declared object."""
        objects = self.domain.object_map
        names = {p.name for p in method.params} | set(method.task_args)
        for s in method.subtasks:
            names |= {a for a in s.args if a not in objects}
        return names

    def _atom(self, element: Element) -> Atomic:
        name, args = element
        op = self.domain.operator_map.get(name)
        if op is not None:
            # the operator's own parameters are variables: renamed apart from the objects, as a method's are
            objects = frozenset(self.domain.object_map)
            taken = set(objects)
            params = []
            for p in op.params:
                params.append(replace(p, name=free_name(p.name, taken)))
                taken.add(params[-1].name)
            self._add(RecEntry(name, Atomic(name, params=tuple(p.name for p in params)), tuple(params)))
        return Atomic(name, params=args)

    # ------------------------------------------------------------------------------------------ methods

    def variants(self, method: Method) -> list[Method]:
        """The method with every choice of its nullable subtasks left out (the order restricted to what
        remains, through what was left out: a < t < b keeps a < b); none without subtasks."""
        optional = [s.label for s in method.subtasks if s.task in self.nullable]
        if not optional:
            return [method] if method.subtasks else []
        if len(optional) > MAX_OPTIONAL:
            self._warn(method, "W863", f"has {len(optional)} subtasks that may decompose into nothing, more "
                                       f"than MAX_OPTIONAL = {MAX_OPTIONAL}: only the variant with all of them "
                                       "is derived")
            return [method]
        elements = {s.label: (s.task, tuple(s.args)) for s in method.subtasks}
        closed = _closure(elements, set(method.order))
        if closed is None:
            return [method]
        out = []
        for k in range(len(optional) + 1):
            for left_out in combinations(optional, k):
                kept = tuple(s for s in method.subtasks if s.label not in left_out)
                if kept:
                    out.append(replace(method, subtasks=kept, order=tuple(sorted(
                        (a, b) for a, b in closed if a not in left_out and b not in left_out))))
        return out

    def derive_all(self) -> None:
        """Derive every method, a component of the task graph at a time, those a task composes first: a
        method of a task is derived once the tasks it may end with are finished, unless they lead back to it.
        Within a component, methods with more than a compound subtask are derived first; then the units
        (``T → S``: the method is S under another name) take S's root entries, until nothing changes."""
        graph = nx.DiGraph()
        graph.add_nodes_from(self.methods_by_task)
        variants = {t: [v for m in ms for v in self.variants(m)] for t, ms in self.methods_by_task.items()}
        for task, vs in variants.items():
            graph.add_edges_from((task, s) for v in vs for s in self._last_tasks(v))
        components = nx.condensation(graph)
        position = {t.name: i for i, t in enumerate(self.domain.tasks)}
        for c in reversed(list(nx.topological_sort(components))):
            members = sorted(components.nodes[c]["members"], key=lambda t: (position.get(t, len(position)), t))
            units = []
            for task in members:
                for v in variants[task]:
                    if self._unit(v):
                        units.append(v)
                    else:
                        self._method(v)
            changed = bool(units)
            while changed:
                changed = False
                for v in units:
                    (s,) = v.subtasks
                    changed |= self._compose(Atomic(v.task, params=tuple(v.task_args)), [],
                                             (s.task, tuple(s.args)), v)
            self.finished.update(members)

    def _unit(self, method: Method) -> bool:
        """A method whose one subtask is a task (``T(x) → S(y)``): its language is S's."""
        return len(method.subtasks) == 1 and method.subtasks[0].task in self.methods_by_task

    def _last_tasks(self, method: Method) -> set[str]:
        """The tasks the method's derivation may end with: those of the subtasks last in its order or in a
        series part of it (an edge of the task graph the components follow)."""
        elements = {s.label: (s.task, tuple(s.args)) for s in method.subtasks}
        order = _closure(elements, set(method.order))
        tree = None if order is None else series_parallel(list(elements), order)
        if tree is None:
            return {t for t, _ in elements.values() if t in self.methods_by_task}
        return {elements[l][0] for l in _last_leaves(tree) if elements[l][0] in self.methods_by_task}

    def _compose(self, result: Category, layers: list[tuple[Atomic, ...]], element: Element,
                 origin: Method) -> bool:
        """The entries of `result` for a sequence that is `layers` (innermost = earliest) and then the task
        `element`, from that task's root entries (`roots`): each with its result replaced by `result`,
        the layers inside its leftward arguments, its variables renamed apart and unified with the element's
        arguments. True if an entry was added. A finished task's lexicon is complete, so this reads every one
        of its decompositions, whatever recursion it went through, without deriving its methods again."""
        name, args = element
        objects = self.domain.object_map
        taken = set(objects) | variables_of(build(result, layers), objects) | {a for a in args if a not in objects}
        added = False
        for entry in list(self.roots.get(name, ())):
            own = variables_of(entry.category, objects) | {p.name for p in entry.params if p.name not in objects}
            apart: dict[str, str] = {}
            for v in sorted(own):
                apart[v] = free_name(v, taken | set(apart.values()))
            unified = unify([apart.get(p, p) for p in innermost(entry.category).params], list(args), objects)
            if unified is None:
                continue
            sub = {v: unified.get(w, w) for v, w in apart.items()}
            outer = {v: w for v, w in unified.items() if v not in apart.values() and v != w}
            # the entry's rightward arguments stay next to the result, the layers come inside its leftward ones
            core, own_layers = leftward(rename(entry.category, sub))
            category = build(replace_innermost(core, rename(result, outer)),
                             [tuple(rename(a, outer) for a in layer) for layer in layers] + own_layers)
            params = tuple(Param(sub.get(p.name, p.name), p.type) for p in entry.params)
            added |= self._add(RecEntry(entry.action, category, params, origin.span), origin.task)
        return added

    def _method(self, method: Method) -> None:
        elements = {s.label: (s.task, tuple(s.args)) for s in method.subtasks}
        order = _closure(elements, set(method.order))
        if order is None:
            self._warn(method, "W861", "its order has a cycle")
            return
        self._generate(Atomic(method.task, params=tuple(method.task_args)), elements, order, method, (), None)

    def _generate(self, result: Category, elements: dict[str, Element], order: set[tuple[str, str]],
                  origin: Method, chain: tuple[str, ...], anchors: set[str] | None) -> None:
        labels = list(elements)
        if series_parallel(labels, order) is None:
            self._warn(origin, "W861", "its subtasks' order is not series-parallel (it contains an N: "
                                       "a<b, c<b, c<d without a<d), so no nesting of set arguments expresses it")
            return
        maxima = [l for l in labels if not any((l, x) in order for x in labels)]
        for m in maxima:
            if anchors is not None and m not in anchors:
                continue
            name, args = elements[m]
            rest = {l: e for l, e in elements.items() if l != m}
            rest_order = {(a, b) for a, b in order if a != m and b != m}
            op = self.domain.operator_map.get(name)
            if op is not None:
                layers = self._encode(rest, rest_order, origin)
                if layers is None:
                    return
                params = tuple(Param(a, p.type) for a, p in zip(args, op.params))
                self._add(RecEntry(name, build(result, layers), params, origin.span), origin.task)
                continue
            if name in self.finished and all((l, m) in order for l in rest):
                # a finished task after everything else: its root entries, the rest before them
                layers = self._encode(rest, rest_order, origin)
                if layers is None:
                    return
                self._compose(result, layers, elements[m], origin)
                continue
            if name in chain or name == origin.task:
                if rest and all((l, m) in order for l in rest):
                    # recursion in last position, after everything else: the last of the rest anchors an
                    # entry that waits for the recursive task on its right (``STEP : loop / loop``)
                    self._generate(Functor(result, "/", Atomic(name, params=args)), rest, rest_order, origin,
                                   chain, None)
                    if not chain or name in chain:
                        continue
                    # the method's own task, reached again through the unfolding of another (T → T T1,
                    # T1 → T): it also ends the method from the left, so it is unfolded once more (T1's T read
                    # as T\T). The right-branching reading alone would need one more rightward argument for
                    # every T1 before it: A0 A1 A1 A0 = T(T(T(A0) T1(A1)) T1(A1)) T1(T(A0))
                elif rest or not self._unfold(result, m, elements):
                    if rest:
                        self._warn(origin, "W862", f"its maximal subtask {name}({', '.join(args)}) leads back "
                                                   f"to {name} and is not after all its other subtasks; no "
                                                   "lexicon of this shape expresses that recursion")
                    continue
                # a unit recursion (the recursive task is all that is left: T → T' with other arguments)
                # unfolds until its pattern of arguments repeats
            for nu in (v for method in self.methods_by_task.get(name, ()) for v in self.variants(method)):
                rename = dict(zip(nu.task_args, args))
                objects = self.domain.object_map
                for v in self._variables(nu):
                    if v not in rename:
                        rename[v] = free_name(f"{v}_{m.replace('.', '_')}", objects)
                sub = {f"{m}.{s.label}": (s.task, tuple(rename.get(a, a) for a in s.args)) for s in nu.subtasks}
                inner = _closure(sub, {(f"{m}.{a}", f"{m}.{b}") for a, b in nu.order})
                if inner is None:
                    self._warn(nu, "W861", "its order has a cycle")
                    continue
                merged = dict(rest)
                merged.update(sub)
                merged_order = set(rest_order) | inner
                merged_order |= {(x, s) for x, y in order if y == m for s in sub}
                self._generate(result, merged, merged_order, origin, chain + (name,), set(sub))

    def _unfold(self, result: Category, label: str, elements: dict[str, Element]) -> bool:
        """True the first time a category of `result`'s task is derived through the lone subtask `label` with
        this pattern of arguments (variables renamed in order of appearance): unit recursions unfold until
        the pattern repeats. The rightward arguments `result` already waits for are left out of the pattern,
        or a tail recursion met while unfolding would make every round new."""
        objects = self.domain.object_map
        names: dict[str, int] = {}
        atom = result
        while isinstance(atom, (Functor, SetFunctor)):
            atom = atom.result
        pattern = tuple(a if a in objects else names.setdefault(a, len(names))
                        for a in tuple(atom.params) + elements[label][1])
        key = (atom.name, elements[label][0], pattern)
        if key in self._units:
            return False
        self._units.add(key)
        return True

    def _encode(self, elements: dict[str, Element], order: set[tuple[str, str]], origin: Method
                ) -> list[tuple[Atomic, ...]] | None:
        """Leftward layers (innermost = earliest first) for everything before the anchor."""
        if not elements:
            return []
        tree = series_parallel(list(elements), order)
        if tree is None:  # pragma: no cover - removing a maximal leaf keeps an order series-parallel
            return None
        tops = tree[1] if tree[0] == "series" else [tree]
        return [tuple(self._members(t, elements, order, origin)) for t in tops]

    def _members(self, tree: Tree, elements: dict[str, Element], order: set[tuple[str, str]],
                 origin: Method) -> list[Atomic]:
        if tree[0] == "leaf":
            return [self._atom(elements[tree[1]])]
        if tree[0] == "parallel":
            return [m for t in tree[1] for m in self._members(t, elements, order, origin)]
        return [self._intermediate(tree, elements, order, origin)]

    def _intermediate(self, tree: Tree, elements: dict[str, Element], order: set[tuple[str, str]],
                      origin: Method) -> Atomic:
        """The category of a series part; parts with the same subtasks and order (up to labels) share one,
        which also ends the unfolding of recursive tasks through parts."""
        labels = _leaves(tree)
        sub = {l: elements[l] for l in labels}
        sub_order = {(a, b) for a, b in order if a in sub and b in sub}
        graph = nx.DiGraph()
        for l, (name, args) in sub.items():
            graph.add_node(l, content=f"{name}({','.join(args)})")
        graph.add_edges_from(sub_order)
        key = (origin.name, tuple(sorted(nx.get_node_attributes(graph, "content").values())), len(sub_order))
        for other, atom in self._parts.get(key, ()):
            if nx.is_isomorphic(graph, other, node_match=lambda a, b: a["content"] == b["content"]):
                return atom
        if sum(len(v) for v in self._parts.values()) >= MAX_PARTS:
            self._warn(origin, "W862", f"its derivation needs more than {MAX_PARTS} intermediate categories "
                                       "(recursion through its parts)")
            return Atomic(f"{origin.name}_unexpressed")
        objects = self.domain.object_map
        params = tuple(dict.fromkeys(a for _, args in sub.values() for a in args if a not in objects))
        count = sum(len(v) for k, v in self._parts.items() if k[0] == origin.name)
        atom = Atomic(f"{origin.name}_part{count + 1}", params=params)
        self._parts.setdefault(key, []).append((graph, atom))
        self._generate(atom, sub, sub_order, origin, (), None)
        return atom


def _last_leaves(tree: Tree, whole: bool = True) -> set[str]:
    """The leaves an anchor may be: those last in `tree` (unless not `whole`) and those last in any series
    part of it that is parallel to something (it gets an intermediate category of its own).

    >>> sorted(_last_leaves(("series", [("parallel", [("series", [("leaf", "a"), ("leaf", "b")]),
    ...                                              ("leaf", "c")]), ("leaf", "d")])))
    ['b', 'd']
    """
    kind, children = tree
    if kind == "leaf":
        return {children} if whole else set()
    if kind == "parallel":
        return set().union(*(_last_leaves(c, whole or c[0] == "series") for c in children))
    out = set().union(*(_last_leaves(c, False) for c in children[:-1]))
    return out | _last_leaves(children[-1], whole)


def _leaves(tree: Tree) -> list[str]:
    if tree[0] == "leaf":
        return [tree[1]]
    return [l for t in tree[1] for l in _leaves(t)]


def _closure(elements: dict[str, Element], order: set[tuple[str, str]]) -> set[tuple[str, str]] | None:
    g = nx.DiGraph()
    g.add_nodes_from(elements)
    g.add_edges_from(order)
    if not nx.is_directed_acyclic_graph(g):
        return None
    return set(nx.transitive_closure_dag(g).edges())


def format_recognition(recognition: Recognition) -> str:
    """The lexicon as a `recognize` block, one entry per line (what `mgc compile` shows)."""
    lines = ["recognize"]
    for e in recognition.entries:
        lines.append(f"  {e.action}({', '.join(p.name for p in e.params)}) : {e.category}")
    if recognition.goals:
        lines.append(f"  goals {', '.join(recognition.goals)}")
    return "\n".join(lines)
