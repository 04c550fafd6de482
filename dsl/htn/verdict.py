"""The plan checker's verdict: is a plan document valid? — every rule of `dsl.htn.checker`, no reporting.

`check_plan` asks this first and runs its diagnosing pass (which says what is wrong, and where) only when the
answer is no, so that checking the planner's own output — every `dsl.htn.plan` result is checked before it
is returned — costs one lean pass. The verdict is **sound**: `plan_is_valid` returns True only for documents
on which the diagnosing pass finds no problem. It may say False for a valid document it does not read the
usual way (a network listing one task id twice, which the diagnosing pass reads as its last entry); the
diagnosing pass then decides. A property test runs both on tampered documents.

Roots and children must be listed in an order consistent with the network's and their method's ordering
(closed transitively), as `dsl.htn.checker` says.

Plans are checked in one shape, the planner's: actions ``(name, args)``, tree nodes ``(label, (task, args),
method, binding pairs, at, step, children)``. `result_is_valid` takes the planner's values as they are (no
JSON round trip: the planner's code is not called, only the shape of its values relied on); a JSON document
is first read into that shape (`_read_document`), refusing anything not where and what the format says.

Like `dsl.htn.checker`, it reads the domain alone and shares no code with the planner. The walk of the tree
is iterative (an explicit stack), so a deep recursive decomposition is checked without Python recursion.
"""
from __future__ import annotations

from operator import itemgetter
from typing import Any, Callable, Mapping, NamedTuple, Sequence

from dsl.core import Atom, Constraint, Domain, Quantified

_NONE: list = []        # a missing "args" (never changed)


def picker(names: tuple[str, ...], variables: set[str]):
    """A getter of a literal's (or subtask's) arguments from a binding, constants as written (when all are
    variables: one C call, KeyError for an unbound one). Shared with the diagnosing pass."""
    if all(a in variables for a in names):
        if len(names) > 1:
            return itemgetter(*names)
        if names:
            name = names[0]
            return lambda binding: (binding[name],)
        return lambda binding: ()
    return lambda binding: tuple([binding.get(a, a) for a in names])


def closed_order(pairs) -> tuple[list, dict]:
    """The transitive closure of `pairs` (sorted) and, per task, its predecessors in it (in that order).
    Shared with the diagnosing pass."""
    succ: dict[str, set[str]] = {}
    for a, b in pairs:
        succ.setdefault(a, set()).add(b)
    closed = set()
    for start in succ:
        todo, seen = list(succ[start]), set()
        while todo:
            n = todo.pop()
            if n not in seen:
                seen.add(n)
                closed.add((start, n))
                todo.extend(succ.get(n, ()))
    preds: dict[str, list[str]] = {}
    for a, b in sorted(closed):
        preds.setdefault(b, []).append(a)
    return sorted(closed), preds


class OperatorRule(NamedTuple):
    """An operator as the replay reads it: parameter types, preconditions ``(getter, negated)``, delete and
    add getters (each builds a flat atom from ``args + constants``), the constants, parameter names, equality
    constraints ``(left, right, negated)``, forall effects ``(delete, predicate, variables, args, combos)`` and
    quantified preconditions (the IR's `Quantified`, read by `quantified_true`)."""

    types: tuple
    pre: tuple
    delete: tuple
    add: tuple
    constants: tuple
    names: list
    constraints: tuple
    forall: tuple
    quantified: tuple


class MethodRule(NamedTuple):
    """A method as the tree rules read it: its task and head variables, the variables' types, preconditions
    ``(predicate, picker, negated)`` and constraints, subtasks ``(label, task, picker)``, the subtask labels,
    and its order closed transitively with each label's predecessors (`closed_order`)."""

    task: str
    task_args: tuple
    types: tuple
    variables: frozenset
    pre: tuple
    constraints: tuple
    subtasks: tuple
    labels: frozenset
    order: list
    predecessors: dict
    declared_in_order: bool
    """Is the declaration order of the subtasks consistent with `order`? (Then children listed in it are.)"""
    quantified: tuple


class CheckedNode(NamedTuple):
    """A tree node read from a JSON plan document, in the shape of the planner's `TreeNode` (so both are read
    the same way, by position): label, (task, args), method (None for a leaf), binding pairs, at, step,
    children."""

    label: str
    task: tuple
    method: str | None
    binding: tuple
    at: int | None
    step: int | None
    children: tuple


class _Tables:
    """What the verdict needs of one domain, computed once and kept on the (frozen) domain value."""

    def __init__(self, domain: Domain):
        self.domain = domain
        self.types = {o.name: frozenset(domain.supertypes(o.type)) for o in domain.objects}
        self.object_type = {o.name: o.type for o in domain.objects}
        # the replayed state: a set of atoms as flat tuples ``(predicate, arg, …)``
        self.init = frozenset((a.predicate,) + tuple(a.args) for a in domain.init if not a.negated)
        self.compound = frozenset(domain.task_map)
        self.ops: dict[str, OperatorRule] = {}
        for op in domain.operators:
            self.ops[op.name] = self._operator(op)
        self.methods = {m.name: self._method(m) for m in domain.methods}
        self.closures: dict[tuple, tuple] = {}
        self.pools: dict[str, list[str]] = {}
        self.affords: dict[tuple[str, str], bool] = {}
        self.restricted = frozenset(a for aff in domain.affordances for a in aff.actions)   # (others: always)

    def _operator(self, op) -> OperatorRule:
        slots = {p.name: k for k, p in enumerate(op.params)}
        consts: list[str] = []

        def getter(atom: Atom):
            """The atom ``(predicate, arg, …)`` from ``args + consts`` in one C call (the predicate's name is
            one of the constants)."""
            if not atom.args:
                flat = (atom.predicate,)
                return lambda ext: flat
            positions = []
            for a in (atom.predicate,) + tuple(atom.args):
                if a not in slots:
                    slots[a] = len(op.params) + len(consts)
                    consts.append(a)
                positions.append(slots[a])
            return itemgetter(*positions)

        pre = tuple((getter(a), a.negated) for a in op.pre)
        dels = tuple(getter(a) for a in op.delete)
        adds = tuple(getter(a) for a in op.add)
        names = [p.name for p in op.params]
        constraints = tuple((c.left, c.right, c.negated) for c in op.constraints)
        forall = []
        for effect in op.forall:      # every object of the forall variables' types
            pools = [[o.name for o in self.domain.objects if p.type in self.types[o.name]] for p in effect.params]
            combos: list[tuple[str, ...]] = [()]
            for pool in pools:
                combos = [c + (v,) for c in combos for v in pool]
            forall.append((effect.delete, effect.atom.predicate, tuple(p.name for p in effect.params),
                           effect.atom.args, tuple(combos)))
        return OperatorRule(tuple(p.type for p in op.params), pre, dels, adds, tuple(consts), names, constraints,
                            tuple(forall), op.quantified)

    def _method(self, m) -> MethodRule:
        types: dict[str, str] = {}
        decl = self.domain.task_map.get(m.task)
        if decl is not None:
            types.update({v: p.type for v, p in zip(m.task_args, decl.params)})
        types.update({p.name: p.type for p in m.params})
        variables = set(types)
        pre = tuple((a.predicate, picker(a.args, variables), a.negated) for a in m.pre)
        subs = tuple((s.label, s.task, picker(s.args, variables)) for s in m.subtasks)
        closed, preds = closed_order(m.order)
        position = {s.label: k for k, s in enumerate(m.subtasks)}
        return MethodRule(m.task, m.task_args, tuple(types.items()), frozenset(types), pre,
                          tuple((c.left, c.right, c.negated) for c in m.constraints), subs,
                          frozenset(s.label for s in m.subtasks), closed, preds,
                          all(position[a] < position[b] for a, b in closed if a in position and b in position),
                          m.quantified)

    def pool(self, type_name: str) -> list[str]:
        """The objects of a type (with its subtypes), in declaration order."""
        found = self.pools.get(type_name)
        if found is None:
            found = self.pools[type_name] = [o.name for o in self.domain.objects if type_name in self.types[o.name]]
        return found

    def closure(self, order: tuple) -> tuple:
        entry = self.closures.get(order)
        if entry is None:
            entry = self.closures[order] = closed_order(order)
        return entry

    def afford(self, obj_type: str, action: str) -> bool:
        key = (obj_type, action)
        value = self.affords.get(key)
        if value is None:
            value = self.affords[key] = self.domain.affords(obj_type, action)
        return value


def _tables(domain: Domain) -> _Tables:
    return domain.memo("htn.verdict", _Tables)


def _strings(value: Any) -> tuple[str, ...] | None:
    """A JSON list of strings as a tuple; None for anything else."""
    if type(value) is not list:
        return None
    for v in value:
        if type(v) is not str:
            return None
    return tuple(value)


def plan_is_valid(domain: Domain, document: Mapping[str, Any]) -> bool:
    """True when the plan document is valid against `domain` (see the module docstring: sound, not complete)."""
    read = _read_document(document)
    return read is not None and _valid(_tables(domain), *read)


def result_is_valid(domain: Domain, actions: Sequence, tree: Sequence, network: Any) -> bool:
    """`plan_is_valid` on a plan already in the checked shape — the planner's values: actions as ``(name,
    args)`` tuples, tree nodes as ``(label, (task, args), method, binding pairs, at, step, children)`` tuples
    (`dsl.htn.result`'s named tuples are), `network` with ``alpha`` (label → ``(task, args)``) and ``order``.
    The planner's own code is not used: only the shape of its values."""
    return _valid(_tables(domain), actions, tree, dict(network.alpha), network.order)


def _read_document(document: Any) -> tuple | None:
    """A JSON plan document in the checked shape (see `result_is_valid`), or None when anything in it is not
    where and what the format says (the diagnosing pass then says what)."""
    if type(document) is not dict:
        return None
    plan, network, roots = document.get("plan"), document.get("network"), document.get("tree")
    if type(plan) is not list or type(network) is not dict or type(roots) is not list:
        return None
    actions = []
    for step in plan:
        if type(step) is not dict or type(step.get("action")) is not str:
            return None
        args = _strings(step.get("args", _NONE))
        if args is None:
            return None
        actions.append((step["action"], args))
    tasks_json = network.get("tasks")
    if type(tasks_json) is not list:
        return None
    tasks: dict[str, tuple] = {}
    for item in tasks_json:
        if type(item) is not dict or type(item.get("id")) is not str or item["id"] in tasks:
            return None
        args = _strings(item.get("args", _NONE))
        if args is None:
            return None
        tasks[item["id"]] = (item.get("task"), args)
    order_json = network.get("order", _NONE)
    if type(order_json) is not list:
        return None
    order = []
    for pair in order_json:
        if type(pair) is not list or len(pair) != 2 or type(pair[0]) is not str or type(pair[1]) is not str:
            return None
        order.append(tuple(pair))
    tree = _read_nodes(roots)
    return None if tree is None else (actions, tree, tasks, order)


def _read_nodes(roots: list) -> tuple | None:
    """JSON tree nodes as ``(label, (task, args), method, binding pairs, at, step, children)``, children first
    (an explicit stack: deep trees are read without recursion)."""
    order: list = []            # (node dict, its children's slots) in pre-order
    todo = [(node, None) for node in reversed(roots)]
    out: list = []
    while todo:
        node, parent = todo.pop()
        if type(node) is not dict or type(node.get("label")) is not str or type(node.get("task")) is not str:
            return None
        args = _strings(node.get("args", _NONE))
        if args is None:
            return None
        if "method" in node:
            binding, children, at = node.get("binding"), node.get("children"), node.get("at")
            if type(node["method"]) is not str or type(binding) is not dict or type(children) is not list \
                    or type(at) is not int:
                return None
            for value in binding.values():
                if type(value) is not str:
                    return None
            entry = [node["label"], (node["task"], args), node["method"], tuple(binding.items()), at, None, []]
            todo.extend((child, entry) for child in reversed(children))
        else:
            step = node.get("step")
            if type(step) is not int:
                return None
            entry = [node["label"], (node["task"], args), None, (), None, step, ()]
        (out if parent is None else parent[6]).append(entry)
        order.append(entry)
    frozen: dict[int, tuple] = {}
    for entry in reversed(order):           # children before parents: freeze each node
        if entry[2] is not None:
            entry[6] = tuple(frozen[id(child)] for child in entry[6])
        frozen[id(entry)] = CheckedNode(*entry)
    return tuple(frozen[id(entry)] for entry in out)


def _valid(t: "_Tables", actions: Sequence, roots: Sequence, tasks: Mapping[str, tuple], order) -> bool:
    """The rules, on a plan in the checked shape."""
    n_actions = len(actions)
    if len(roots) != len(tasks):
        return False
    # ---- the tree, pre-order with an explicit stack
    ops, methods, compound_tasks = t.ops, t.methods, t.compound
    obj_types = t.types
    claimed = bytearray(n_actions)
    n_claimed = 0
    pending: dict[int, list] = {}
    # per compound node: [method entry, at, kid spans {label: (first, last)}, compound kids [(label, index)]]
    nodes: list[list] = []
    parent_of: list[int] = []
    label_of: list[str] = []
    top_spans: dict[str, tuple[int, int]] = {}
    top_kids: list[tuple[str, int]] = []
    stack: list[tuple] = []
    seen_roots = set()
    top_closed, top_preds = t.closure(frozenset(order))
    listed: dict[str, int] = {}
    for node in roots:
        label = node[0]
        if label not in tasks or label in seen_roots or node[1] != tasks[label]:
            return False
        seen_roots.add(label)
        listed[label] = len(listed)
        stack.append((node, -1))
    if not _listed_in_order(listed, top_closed):
        return False
    stack.reverse()
    while stack:
        (label, (task, args), method_name, pairs, at, step, children), parent = stack.pop()
        if method_name is None:             # a leaf (only a root can be one: children are done below)
            if task not in ops or not 0 <= step < n_actions or claimed[step] or actions[step] != (task, args):
                return False
            claimed[step] = 1
            n_claimed += 1
            top_spans[label] = (step, step)
            continue
        method = methods.get(method_name)
        if method is None or task not in compound_tasks:
            return False
        m_task, m_args, m_types, m_vars, m_pre, m_constraints, m_subs, m_labels, m_order, _, m_listed, m_q = method
        binding = dict(pairs)
        if m_task != task or not 0 <= at <= n_actions or len(children) != len(m_subs) or binding.keys() != m_vars:
            return False
        for var, type_name in m_types:
            if type_name not in obj_types.get(binding[var], ()):
                return False
        if len(m_args) != len(args):
            return False
        for var, value in zip(m_args, args):
            if binding.get(var, var) != value:
                return False
        if m_pre or m_constraints or m_q:
            pending.setdefault(at, []).append((method, binding))
        index = len(nodes)
        my_spans: dict[str, tuple[int, int]] = {}
        nodes.append([method, at, my_spans, []])
        parent_of.append(parent)
        label_of.append(label)
        (top_kids if parent < 0 else nodes[parent][3]).append((label, index))
        # the children, in the method's order (as the planner writes them: no look-up needed), else by label
        for child, (sub_label, _, _) in zip(children, m_subs):
            if child[0] != sub_label:
                break
        else:
            m_labels = None
        if m_labels is not None:
            kids = {}
            for child in children:
                if child[0] not in m_labels or child[0] in kids:
                    return False
                kids[child[0]] = child
            if m_order and not _listed_in_order({c[0]: k for k, c in enumerate(children)}, m_order):
                return False        # the children are listed against the method's order
            children = [kids[sub_label] for sub_label, _, _ in m_subs]
        elif not m_listed:
            return False            # listed in declaration order, which is against the method's order
        pushed = []
        for child, (sub_label, sub_task, pick) in zip(children, m_subs):
            child_task = child[1]
            if child_task[0] != sub_task or child_task[1] != pick(binding):
                return False
            if child[2] is not None:
                pushed.append((child, index))
                continue
            step = child[5]                 # a leaf: one plan step, the same action
            if sub_task not in ops or not 0 <= step < n_actions or claimed[step] \
                    or actions[step] != child_task:
                return False
            claimed[step] = 1
            n_claimed += 1
            my_spans[sub_label] = (step, step)
        pushed.reverse()
        stack.extend(pushed)
    if n_claimed != n_actions:
        return False
    # ---- spans bottom-up, and the order of every method on them
    node_span: list[tuple[int, int] | None] = [None] * len(nodes)
    for i in range(len(nodes) - 1, -1, -1):
        method, _, spans, _ = nodes[i]
        first = last = None
        for lo, hi in spans.values():
            if first is None or lo < first:
                first = lo
            if last is None or hi > last:
                last = hi
        for a, b in method.order:
            sa, sb = spans.get(a), spans.get(b)
            if sa is not None and sb is not None and sa[1] >= sb[0]:
                return False
        if first is not None:
            node_span[i] = (first, last)
            parent = parent_of[i]
            (top_spans if parent < 0 else nodes[parent][2])[label_of[i]] = (first, last)
    for a, b in top_closed:
        sa, sb = top_spans.get(a), top_spans.get(b)
        if sa is not None and sb is not None and sa[1] >= sb[0]:
            return False
    # ---- timing, top-down: a method is applied when its task is available, before its first action
    todo = [(index, _earliest(label, top_preds, top_spans), 0) for label, index in top_kids]
    while todo:
        index, ready, parent_at = todo.pop()
        method, at, spans, kids = nodes[index]
        span = node_span[index]
        if at < parent_at or at < ready or (span is not None and at > span[0]):
            return False
        preds = method.predecessors
        for label, child in kids:
            todo.append((child, max(ready, _earliest(label, preds, spans)) if label in preds else ready, at))
    # ---- replay from the initial state, method preconditions at their states
    state = set(t.init)

    def holds(predicate: str, args: tuple) -> bool:
        return (predicate,) + args in state

    if 0 in pending and not _methods_hold(pending[0], state, holds, t.pool):
        return False
    object_type, afford, restricted = t.object_type, t.afford, t.restricted
    for i, (name, args) in enumerate(actions):
        entry = ops[name]          # every action is a leaf's, and leaves are operators
        types, pre, dels, adds, consts, names, constraints, forall, quantified = entry
        if len(args) != len(types):
            return False
        for a, type_name in zip(args, types):
            if type_name not in obj_types.get(a, ()):
                return False
        if args and name in restricted and not afford(object_type[args[0]], name):
            return False
        ext = args + consts
        for get, negated in pre:
            if (get(ext) in state) == negated:
                return False
        if not (constraints or forall or quantified):         # (s − del) ∪ add, one atom at a time
            for get in dels:
                state.discard(get(ext))
            for get in adds:
                state.add(get(ext))
            if i + 1 in pending and not _methods_hold(pending[i + 1], state, holds, t.pool):
                return False
            continue
        deleted = [get(ext) for get in dels]
        added = [get(ext) for get in adds]
        binding = dict(zip(names, args))
        for left, right, negated in constraints:
            if (binding.get(left, left) == binding.get(right, right)) == negated:
                return False
        for q in quantified:
            if not quantified_true(q, holds, t.pool, binding):
                return False
        for is_delete, predicate, variables, atom_args, combos in forall:
            for values in combos:
                local = dict(binding, **dict(zip(variables, values)))
                (deleted if is_delete else added).append((predicate,) + tuple(local.get(a, a) for a in atom_args))
        state.difference_update(deleted)
        state.update(added)
        if i + 1 in pending and not _methods_hold(pending[i + 1], state, holds, t.pool):
            return False
    return True


def _listed_in_order(position: Mapping[str, int], closed: Sequence[tuple[str, str]]) -> bool:
    """Are the tasks listed (``position``: label → index in the list) in an order consistent with the closed
    order? A task listed after one it must precede is refused, whatever the plan's steps (the IPC format
    prints subtasks in their listed order, and an empty subtree has no steps to order)."""
    for a, b in closed:
        pa, pb = position.get(a), position.get(b)
        if pa is not None and pb is not None and pa > pb:
            return False
    return True


def _earliest(label: str, preds: Mapping[str, list[str]], spans: Mapping[str, tuple[int, int]]) -> int:
    """The first step after every task ordered before `label` (0 when none has actions)."""
    first = 0
    for a in preds.get(label, ()):
        span = spans.get(a)
        if span is not None and span[1] + 1 > first:
            first = span[1] + 1
    return first


def _methods_hold(checks: list, state: set, holds, pool) -> bool:
    for method, binding in checks:
        for predicate, pick, negated in method.pre:
            if (((predicate,) + pick(binding)) in state) == negated:
                return False
        for left, right, negated in method.constraints:
            if (binding.get(left, left) == binding.get(right, right)) == negated:
                return False
        for q in method.quantified:
            if not quantified_true(q, holds, pool, binding):
                return False
    return True


def quantified_true(q: Quantified, holds: Callable[[str, tuple], bool], pool: Callable[[str], Sequence[str]],
                    binding: Mapping[str, str]) -> bool:
    """Truth of a quantified precondition: ``holds(predicate, args)`` reads the state, ``pool(type)`` lists a
    type's objects, `binding` gives the enclosing schema's variables. Shared with the diagnosing pass."""
    names = [p.name for p in q.params]
    forall = q.quantifier == "forall"
    pools = [pool(p.type) for p in q.params]
    local = dict(binding)
    combos: list[tuple[str, ...]] = [()]
    for objects in pools:
        combos = [c + (o,) for c in combos for o in objects]
    for values in combos:
        local.update(zip(names, values))
        ok = True
        for c in q.conditions:
            if isinstance(c, Atom):
                truth = holds(c.predicate, tuple([local.get(a, a) for a in c.args])) != c.negated
            elif isinstance(c, Constraint):
                truth = (local.get(c.left, c.left) == local.get(c.right, c.right)) != c.negated
            else:
                truth = quantified_true(c, holds, pool, local)
            if not truth:
                ok = False
                break
        if ok != forall:
            return not forall
    return forall
