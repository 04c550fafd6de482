"""An independent checker of HTN plans: replays STRIPS from the initial state and checks the decomposition tree.

It shares no code with the planner (`dsl.htn`): a plan from anywhere — the planner, a file, another planner —
is checked against the domain alone, in the JSON shape of `mgc plan --format json`::

    {"plan": [{"action", "args"}], "network": {"tasks": [{"id", "task", "args"}], "order": [[a, b]]},
     "tree": [NODE…]}   NODE = {"label", "task", "args", "method", "binding", "at", "children"} | {"label", "task", "args", "step"}

`check_plan` returns every problem found, each located (``plan[3]``, ``tree g/take``), empty when the plan is
valid. Valid means:

* **execution** (Definitions 1, 7): each action is a declared operator with well-typed arguments that its
  object affords (Section V.D; the object is the first argument), its preconditions hold in the state reached
  so far (negative ones do not hold), and the state advances as ``(s − del) ∪ add``;
* **decomposition** (Definitions 4, 5): the roots are exactly the network's tasks; each compound node names an
  existing method of its task, its binding gives every method variable a declared object of the variable's type
  and agrees with the task's arguments, the method's preconditions hold in the state after `at` actions, and
  its children are exactly the method's subtasks under the binding; each leaf is an operator claiming one plan
  step with the same action, and every step is claimed once;
* **order**: for every ordering constraint of the network and of every method (transitively closed), all the
  leaves under the earlier task come before all the leaves under the later one in the plan — this is exactly
  the inherited ordering of Definition 5 (erratum included); the roots and every node's children are listed in
  an order consistent with those orderings (the IPC plan format prints them in that order); and a method is applied only when its task was
  available: `at` is no earlier than its parent's `at` and than the last step of any task ordered before it or
  before an ancestor, and no later than its own first step.

long module: the diagnosing pass is one walk (structure, then replay) whose rules each report with their
place; they share the checker's state (claimed steps, pending method checks), and every rule has its lean
twin in `dsl.htn.verdict`, which is why they stay together.
"""
from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter
from typing import Any, Iterable, Mapping

from dsl.core import Atom, Domain, Method, trampoline
from dsl.htn.verdict import closed_order, picker, plan_is_valid, quantified_true

Fact = tuple[str, tuple[str, ...]]


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a plan: `where` locates it in the plan document (``plan[2]``, ``tree g/take``)."""

    where: str
    message: str

    def __str__(self) -> str:
        return f"{self.where}: {self.message}"

    def to_json(self) -> dict:
        return {"where": self.where, "message": self.message}


def _domain_tables(domain: Domain) -> dict[str, dict]:
    """The checker's look-up tables for `domain`, kept on the domain value (`Domain.memo`) so that checking
    many plans against one domain computes them once. Every entry is a pure function of the domain."""
    return domain.memo("htn.checker", lambda d: {
        "domain": d, "methods": {m.name: m for m in d.methods}, "types": {}, "method_types": {}, "closures": {},
        "affords": {}, "init": {}, "subs": {}, "ops": {}, "mpre": {}, "picks": {}})


class _Checker:
    def __init__(self, domain: Domain, document: Mapping[str, Any]):
        self.domain = domain
        self.doc = document
        self.problems: list[Problem] = []
        self.pending: dict[int, list] = {}   # method preconditions to test after `at` actions
        self.n_states = 1
        self.actions: list[tuple[str, tuple[str, ...]]] = []
        self.claimed: dict[int, str] = {}
        self._info: dict[int, tuple] = {}
        # Facts of the domain alone (methods by name, type closures, method variable types, closed orders,
        # affordances), filled on demand and kept with the domain for the next check (see `_domain_tables`).
        tables = _domain_tables(domain)
        self.methods: dict[str, Method] = tables["methods"]
        self._types: dict[str, frozenset[str]] = tables["types"]
        self._method_types: dict[str, dict[str, str]] = tables["method_types"]
        self._closures: dict[tuple, tuple] = tables["closures"]
        self._affords: dict[tuple[str, str], bool] = tables["affords"]
        self._init: dict[str, frozenset] = tables["init"]
        self._subs: dict[str, dict] = tables["subs"]
        self._ops: dict[str, tuple] = tables["ops"]
        self._mpre: dict[str, list] = tables["mpre"]
        self._picks: dict[str, dict] = tables["picks"]

    def report(self, where: str, message: str) -> None:
        self.problems.append(Problem(where, message))

    # ------------------------------------------------------------------ typing

    def well_typed(self, obj: Any, type_name: str) -> bool:
        types = self._types.get(obj) if isinstance(obj, str) else None
        if types is None:
            decl = self.domain.object_map.get(obj) if isinstance(obj, str) else None
            if decl is None:
                return False
            types = self._types[obj] = frozenset(self.domain.supertypes(decl.type))
        return type_name in types

    def pool(self, type_name: str) -> list[str]:
        """The objects of a type (with its subtypes)."""
        return [o.name for o in self.domain.objects if self.well_typed(o.name, type_name)]

    def affords(self, obj_type: str, action: str) -> bool:
        key = (obj_type, action)
        if key not in self._affords:
            self._affords[key] = self.domain.affords(obj_type, action)
        return self._affords[key]

    def truth(self, state: set[Fact], atom: Atom, binding: Mapping[str, str]) -> bool:
        get = binding.get
        return ((atom.predicate, tuple([get(a, a) for a in atom.args])) in state) != atom.negated

    # ------------------------------------------------------------------ execution

    def read_actions(self) -> None:
        """The plan's actions as (name, args); malformed steps become ("?", ()) and a problem."""
        plan = self.doc.get("plan")
        if not isinstance(plan, list):
            self.report("plan", "missing or not a list of actions")
            return
        for i, step in enumerate(plan):
            if not isinstance(step, dict) or not isinstance(step.get("action"), str) \
                    or not isinstance(step.get("args", []), list):
                self.report(f"plan[{i}]", 'expected {"action": NAME, "args": [OBJECT, …]}')
                self.actions.append(("?", ()))
            else:
                self.actions.append((step["action"], tuple(map(str, step.get("args", [])))))
        self.n_states = len(self.actions) + 1

    def replay(self) -> None:
        """STRIPS from init; the method preconditions the tree asks for are tested at their states on the way."""
        init = self._init.get("facts")
        if init is None:
            init = self._init["facts"] = frozenset((a.predicate, tuple(a.args)) for a in self.domain.init
                                                   if not a.negated)
        state: set[Fact] = set(init)
        pending = self.pending
        if 0 in pending:
            self.method_checks(0, state)
        for i, (name, args) in enumerate(self.actions):
            self.execute(i, name, args, state)
            if i + 1 in pending:
                self.method_checks(i + 1, state)

    def method_checks(self, at: int, state: set[Fact]) -> None:
        for say, method, binding in self.pending.get(at, ()):
            get = binding.get
            for atom, pick in self._method_pre(method):
                try:        # a getter reads the method variables out of the binding in one C call
                    fact = (atom.predicate, pick(binding)) if pick is not None else None
                except KeyError:        # a variable without a value (reported with the binding): as below
                    fact = None
                if fact is None:
                    fact = (atom.predicate, tuple([get(a, a) for a in atom.args]))
                if (fact in state) == atom.negated:
                    shown = f"{atom.predicate}({', '.join(binding.get(a, a) for a in atom.args)})"
                    say(self, f"precondition {'not ' if atom.negated else ''}{shown} of "
                                       f"method {method.name} does not hold after {at} action(s)")
            for c in method.constraints:
                left, right = binding.get(c.left, c.left), binding.get(c.right, c.right)
                if (left == right) == c.negated:
                    say(self, f"constraint {left} {'!=' if c.negated else '=='} {right} of "
                                       f"method {method.name} does not hold")
            for q in method.quantified:
                if not quantified_true(q, lambda p, a: (p, a) in state, self.pool, binding):
                    say(self, f"precondition {q} of method {method.name} does not hold after {at} action(s)")

    def _say_action(self, i: int, name: str, args: tuple[str, ...], message: str) -> None:
        self.report(f"plan[{i}]", f"{name}({', '.join(args)}): {message}")

    def _operator(self, name: str) -> tuple | None:
        """The operator's replay table (kept with the domain's tables): its atoms as (predicate, getter,
        negated), where the getter picks the atom's arguments out of ``args + constants`` in one C call."""
        entry = self._ops.get(name)
        if entry is None:
            op = self.domain.operator_map.get(name)
            if op is None:
                return None
            slots = {p.name: k for k, p in enumerate(op.params)}
            consts: list[str] = []

            def getter(atom: Atom):
                idx = []
                for a in atom.args:
                    if a not in slots:
                        slots[a] = len(op.params) + len(consts)
                        consts.append(a)
                    idx.append(slots[a])
                if len(idx) > 1:
                    return itemgetter(*idx)
                if idx:
                    k = idx[0]
                    return lambda ext: (ext[k],)
                return lambda ext: ()

            pre = [(a.predicate, getter(a), a.negated) for a in op.pre]
            dels = [(a.predicate, getter(a)) for a in op.delete]
            adds = [(a.predicate, getter(a)) for a in op.add]
            entry = self._ops[name] = (op, tuple(p.type for p in op.params), pre, dels, adds, tuple(consts))
        return entry

    def _method_pre(self, method: Method) -> list[tuple[Atom, Any]]:
        """The method's preconditions with, for those whose arguments are all variables of the method, a getter
        of their values from the binding (kept with the domain's tables); None for the others."""
        entry = self._mpre.get(method.name)
        if entry is None:
            variables = set(method.task_args) | {p.name for p in method.params}
            entry = []
            for atom in method.pre:
                entry.append((atom, picker(atom.args, variables) if all(a in variables for a in atom.args) else None))
            self._mpre[method.name] = entry
        return entry

    def execute(self, i: int, name: str, args: tuple[str, ...], state: set[Fact]) -> None:
        if name == "?":
            return
        entry = self._ops.get(name) or self._operator(name)
        if entry is None:
            self._say_action(i, name, args, f"{name} is not an operator of the domain")
            return
        op, types, pre, dels, adds, consts = entry
        if len(args) != len(types):
            self._say_action(i, name, args, f"{name} takes {len(op.params)} argument(s)")
            return
        well_typed, known = self.well_typed, self._types
        for a, t in zip(args, types):
            if t not in known.get(a, ()) and not well_typed(a, t):
                for p, a in zip(op.params, args):
                    if not well_typed(a, p.type):
                        self._say_action(i, name, args, f"argument {p.name} must be an object of type {p.type}, "
                                                        f"got {a!r}")
                break
        if args:
            decl = self.domain.object_map.get(args[0])
            if decl is not None and not (self._affords.get((decl.type, name)) or self.affords(decl.type, name)):
                self._say_action(i, name, args, f"{decl.type} {args[0]} does not afford {name}")
        ext = args + consts
        for predicate, get_args, negated in pre:
            if ((predicate, get_args(ext)) in state) == negated:
                shown = f"{predicate}({', '.join(get_args(ext))})"
                self._say_action(i, name, args, f"precondition {'not ' if negated else ''}{shown} does not hold "
                                                f"after {i} action(s)")
        if op.constraints or op.forall or op.quantified:
            binding = {p.name: a for p, a in zip(op.params, args)}
            for c in op.constraints:
                left, right = binding.get(c.left, c.left), binding.get(c.right, c.right)
                if (left == right) == c.negated:
                    self._say_action(i, name, args, f"constraint {left} {'!=' if c.negated else '=='} {right} "
                                                    f"does not hold")
            for q in op.quantified:
                if not quantified_true(q, lambda p, a: (p, a) in state, self.pool, binding):
                    self._say_action(i, name, args, f"precondition {q} does not hold after {i} action(s)")
        deleted = [(predicate, get_args(ext)) for predicate, get_args in dels]
        added = [(predicate, get_args(ext)) for predicate, get_args in adds]
        for effect in op.forall:      # every object of the forall variables' types, independently of the planner
            names = [p.name for p in effect.params]
            pools = [[o.name for o in self.domain.objects if self.well_typed(o.name, p.type)] for p in effect.params]
            for values in _product(pools):
                local = dict(binding, **dict(zip(names, values)))
                fact = (effect.atom.predicate, tuple(local.get(a, a) for a in effect.atom.args))
                (deleted if effect.delete else added).append(fact)
        state.difference_update(deleted)
        state.update(added)

    # ------------------------------------------------------------------ decomposition

    def tree(self) -> None:
        network = self.doc.get("network")
        roots = self.doc.get("tree")
        if not isinstance(network, dict) or not isinstance(network.get("tasks"), list):
            self.report("network", "missing: the task network the plan solves")
            return
        if not isinstance(roots, list):
            self.report("tree", "missing or not a list of root nodes")
            return
        tasks = {}
        for t in network["tasks"]:
            if isinstance(t, dict) and isinstance(t.get("id"), str):
                args = _arg_list(t.get("args", []))
                if args is None:
                    self.report(f"network task {t['id']}", "args must be a list of objects")
                tasks[t["id"]] = (t.get("task"), args or ())
        by_label: dict[str, Mapping] = {}
        for node in roots:
            label = _label(node)
            if label not in tasks:
                self.report(f"tree {label}", "root is not a task of the network")
            elif label in by_label:
                self.report(f"tree {label}", "task decomposed twice")
            else:
                by_label[label] = node
                if (node.get("task"), _arg_list(node.get("args", []))) != tasks[label]:
                    task, args = tasks[label]
                    self.report(f"tree {label}", f"root does not match network task {task}({', '.join(args)})")
        for label in tasks:
            if label not in by_label:
                self.report(f"tree {label}", "network task missing from the tree")
        order_json = network.get("order", [])
        if not isinstance(order_json, list):
            self.report("network", "order must be a list of [before, after] pairs of task ids")
            order_json = []
        order = []
        for p in order_json:
            if isinstance(p, list) and len(p) == 2 and all(isinstance(x, str) for x in p):
                order.append(tuple(p))
            else:
                self.report("network", f"order: expected a pair of task ids, got {p!r}")
        leaves = {l: self.visit(n, l) for l, n in by_label.items()}
        for label, ready in self.ordered(leaves, order, "network", ready=0).items():
            self.timing(by_label[label], ready, parent_at=0)
        for step in range(len(self.actions)):
            if step not in self.claimed:
                self.report(f"plan[{step}]", "action belongs to no leaf of the tree")

    def visit(self, node: Any, path: str, known_args: tuple[str, ...] | None = None) -> list[int]:
        """Check the subtree's structure; return ``[first, last]`` plan step of its leaves (``[]`` for none).

        Runs `_visit` on an explicit stack (a trampoline: each node's generator yields its children and is
        sent their results), so a deep recursive decomposition is checked without Python recursion."""
        return trampoline(self._visit, (node, path, known_args))

    def _visit(self, node: Any, path: str, known_args: tuple[str, ...] | None):
        """`visit` of one node: yields ``(child, path, args)`` for each child and receives its steps."""
        if not isinstance(node, dict) or not isinstance(node.get("task"), str):
            self.report(f"tree {path}", "expected a node with label, task and args")
            return []
        task = node["task"]
        args = known_args if known_args is not None else _arg_list(node.get("args", []))
        if args is None:
            self.report(f"tree {path}", "args must be a list of objects")
            args = ()
        if "method" not in node:
            return self.leaf(node, path, task, args)
        say = _Say(path, task, args)        # the location and the task's text are formatted only for a report
        children = node.get("children") if isinstance(node.get("children"), list) else []
        if not isinstance(node.get("children"), list):
            self.report(say.where, f"{say.text}: children missing")
        method = self.methods.get(node["method"]) if isinstance(node["method"], str) else None
        if task not in self.domain.task_map:
            self.report(say.where, f"{say.text}: {task} is not a compound task of the domain")
        if method is None:
            self.report(say.where, f"{say.text}: no method named {node['method']!r}")
        elif method.task != task:
            self.report(say.where, f"{say.text}: method {method.name} decomposes {method.task}, not {task}")
        binding = node.get("binding")
        if not isinstance(binding, dict):
            self.report(say.where, f"{say.text}: binding missing")
            binding = {}
        binding = {str(k): str(v) for k, v in binding.items()}
        get = binding.get
        at = node.get("at")
        if not isinstance(at, int) or isinstance(at, bool) or not 0 <= at < self.n_states:
            self.report(say.where, f"{say.text}: 'at' must be a step number between 0 and {self.n_states - 1}")
            at = None
        subs = self._subtasks(method) if method is not None else {}
        kids: dict[str, Mapping] = {}
        kid_args: dict[str, tuple[str, ...]] = {}      # each child's arguments, read once for both checks
        for child in children:
            label = _label(child)
            if method is not None and label not in subs:
                self.report(say.where, f"{say.text}: child {label!r} is not a subtask of method {method.name}")
            elif label in kids:
                self.report(say.where, f"{say.text}: subtask {label} appears twice")
            else:
                kids[label] = child
        if method is not None:
            self.check_binding(say, method, binding, args)
            if at is not None and (method.pre or method.constraints or method.quantified):
                self.pending.setdefault(at, []).append((say, method, binding))
            picks = self._sub_picks(method)
            for label, sub in subs.items():
                if label not in kids:
                    say(self, f"subtask {label} of method {method.name} missing")
                    continue
                child = kids[label]
                pick = picks[label]
                try:        # the subtask's arguments under the binding, in one C call when all are variables
                    expect = (sub.task, pick(binding)) if pick is not None else None
                except KeyError:        # a variable without a value (reported with the binding)
                    expect = None
                if expect is None:
                    expect = (sub.task, tuple([get(a, a) for a in sub.args]))
                got = (child.get("task"), _arg_list(child.get("args", [])))
                if got[1] is None:
                    self.report(f"{say.where}/{label}", "args must be a list of objects")
                    got = (got[0], ())
                kid_args[label] = got[1]
                if got != expect:
                    self.report(f"{say.where}/{label}", f"is {got[0]}({', '.join(got[1])}) but method "
                                                    f"{method.name} gives {expect[0]}({', '.join(expect[1])})")
        leaves = {}
        for l, c in kids.items():
            leaves[l] = yield (c, f"{path}/{l}", kid_args.get(l))
        steps: list[int] = []
        for v in leaves.values():
            if v:
                if not steps:
                    steps = [v[0], v[-1]]
                else:
                    if v[0] < steps[0]:
                        steps[0] = v[0]
                    if v[-1] > steps[1]:
                        steps[1] = v[-1]
        order = method.order if method is not None else ()
        self._info[id(node)] = (say, at, kids, self.ordered(leaves, order, say, ready=None), steps)
        return steps

    def _sub_picks(self, method: Method) -> dict:
        """Per subtask label, a getter of its arguments from the binding when all are method variables (else
        None); kept with the domain's tables."""
        picks = self._picks.get(method.name)
        if picks is None:
            variables = set(method.task_args) | {p.name for p in method.params}
            picks = self._picks[method.name] = {
                s.label: picker(s.args, variables) if all(a in variables for a in s.args) else None
                for s in method.subtasks}
        return picks

    def _subtasks(self, method: Method) -> dict:
        """The method's subtasks by label (kept with the domain's tables)."""
        subs = self._subs.get(method.name)
        if subs is None:
            subs = self._subs[method.name] = {s.label: s for s in method.subtasks}
        return subs

    def timing(self, node: Mapping, ready: int, parent_at: int) -> None:
        """A method is applied only when its task is available, and before the task's first action (the
        subtree in pre-order, on an explicit stack)."""
        infos = self._info
        todo = [(node, ready, parent_at)]
        while todo:
            node, ready, parent_at = todo.pop()
            info = infos.get(id(node))
            if info is None:
                continue
            say, at, kids, child_ready, steps = info
            if at is not None:
                if at < parent_at:
                    self.report(say.where, f"{say.text}: method applied after {at} action(s), before its parent's "
                                           f"decomposition (after {parent_at})")
                if at < ready:
                    self.report(say.where, f"{say.text}: method applied after {at} action(s), but a task ordered "
                                           f"before it ends at step {ready - 1}")
                if steps and at > steps[0]:
                    self.report(say.where, f"{say.text}: method applied after {at} action(s), but its first action "
                                           f"is step {steps[0]}")
            mine = at if at is not None else parent_at
            todo.extend([(child, max(ready, child_ready.get(label, 0)), mine)      # (leaves have no info)
                         for label, child in reversed(list(kids.items())) if id(child) in infos])

    def leaf(self, node: Mapping, path: str, task: str, args: tuple[str, ...]) -> list[int]:
        step = node.get("step")
        if task in self.domain.operator_map and step.__class__ is int and 0 <= step < len(self.actions) \
                and step not in self.claimed and self.actions[step] == (task, args):
            self.claimed[step] = path       # the valid leaf, without building a reporter
            return [step]
        say = _Say(path, task, args)        # the location and the task's text are formatted only for a report
        if task not in self.domain.operator_map:
            say(self, f"a leaf must be an operator, and {task} is not (no method given)")
            return []
        step = node.get("step")
        if not isinstance(step, int) or isinstance(step, bool) or not 0 <= step < len(self.actions):
            say(self, f"'step' must index the plan (0..{len(self.actions) - 1})")
            return []
        if step in self.claimed:
            say(self, f"plan step {step} already belongs to tree {self.claimed[step]}")
            return []
        self.claimed[step] = path
        if self.actions[step] != (task, args):
            name, got = self.actions[step]
            say(self, f"plan step {step} is {name}({', '.join(got)})")
        return [step]

    def check_binding(self, say: "_Say", method: Method, binding: Mapping[str, str],
                      args: tuple[str, ...]) -> None:
        types = self._method_types.get(method.name)
        if types is None:
            types = {}
            decl = self.domain.task_map.get(method.task)
            if decl is not None:
                types.update({v: p.type for v, p in zip(method.task_args, decl.params)})
            types.update({p.name: p.type for p in method.params})
            self._method_types[method.name] = types
        well_typed = self.well_typed
        for var, type_name in types.items():
            if var not in binding:
                self.report(say.where, f"{say.text}: binding gives no value to {var} of method {method.name}")
            elif not well_typed(binding[var], type_name):
                self.report(say.where, f"{say.text}: binding {var} = {binding[var]!r} is not an object of type {type_name}")
        if not types.keys() >= binding.keys():      # one C-level comparison when the binding is clean
            for var in binding:
                if var not in types:
                    self.report(say.where, f"{say.text}: {var} is not a variable of method {method.name}")
        if len(method.task_args) != len(args):
            self.report(say.where, f"{say.text}: method {method.name} takes {len(method.task_args)} argument(s)")
        for var, value in zip(method.task_args, args):
            if binding.get(var, var) != value:
                self.report(say.where, f"{say.text}: method head {method.task}({', '.join(method.task_args)}) "
                                   f"does not match under the binding ({var} = {binding.get(var, var)})")

    # ------------------------------------------------------------------ order

    def ordered(self, leaves: Mapping[str, list[int]], order: list, where: "str | _Say",
                ready: int | None) -> dict[str, int]:
        """Check the (closed) order on the leaves; return, per task, the first step it may be decomposed at."""
        key = tuple(order)
        entry = self._closures.get(key)
        if entry is None:
            entry = self._closures[key] = closed_order(order)
        closed, preds = entry
        # a subtree's leaves are [first, last] (or [step], or [] when it has none); `leaves` is in listed order
        listed = {label: k for k, label in enumerate(leaves)} if closed else {}
        for a, b in closed:
            la, lb = leaves.get(a), leaves.get(b)
            if la and lb and la[-1] >= lb[0]:
                self.report(where if isinstance(where, str) else where.where, f"ordering {a} < {b} violated: step {la[-1]} of {a} is not before "
                                   f"step {lb[0]} of {b}")
            elif a in listed and b in listed and listed[a] > listed[b]:
                self.report(where if isinstance(where, str) else where.where,
                            f"ordering {a} < {b} violated: {a} is listed after {b}")
        out: dict[str, int] = {}
        for label in leaves:
            first = ready or 0
            for a in preds.get(label, ()):
                la = leaves.get(a)
                if la and la[-1] + 1 > first:
                    first = la[-1] + 1
            out[label] = first
        return out


def _label(node: Any) -> str | None:
    """A tree node's label when it is a string (anything else is reported as a missing label)."""
    label = node.get("label") if isinstance(node, dict) else None
    return label if isinstance(label, str) else None


def _arg_list(value: Any) -> tuple[str, ...] | None:
    """A JSON list of arguments as a tuple of strings; None when it is not a list."""
    return tuple(map(str, value)) if isinstance(value, list) else None


class _Say:
    """A tree node's location (``tree g/take``) and text (``take(b1)``), formatted only when a problem is reported."""

    __slots__ = ("path", "task", "args")

    def __init__(self, path: str, task: str, args: tuple[str, ...]):
        self.path, self.task, self.args = path, task, args

    @property
    def where(self) -> str:
        return f"tree {self.path}"

    @property
    def text(self) -> str:
        return f"{self.task}({', '.join(self.args)})"

    def __call__(self, checker: "_Checker", message: str) -> None:
        checker.report(self.where, f"{self.text}: {message}")


def _product(pools: list[list[str]]) -> Iterable[tuple[str, ...]]:
    out: list[tuple[str, ...]] = [()]
    for pool in pools:
        out = [t + (v,) for t in out for v in pool]
    return out


def check_plan(domain: Domain, document: Mapping[str, Any]) -> list[Problem]:
    """Every problem of the plan document against `domain`; empty when the plan is valid.

    `document` is the parsed JSON of `mgc plan --format json` (or any plan in that shape). A valid plan is
    recognised by one lean pass (`dsl.htn.verdict`, which applies the same rules and reports nothing);
    only a plan it does not accept goes through `diagnose_plan`, which says what is wrong and where.
    """
    if plan_is_valid(domain, document):
        return []
    return diagnose_plan(domain, document)


def diagnose_plan(domain: Domain, document: Mapping[str, Any]) -> list[Problem]:
    """`check_plan` without the verdict first: every problem, by the diagnosing pass alone."""
    checker = _Checker(domain, document)
    checker.read_actions()
    checker.tree()
    structure = checker.problems
    checker.problems = []
    checker.replay()
    return checker.problems + structure
