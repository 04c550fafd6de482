"""The IPC 2020 HTN plan format (what the competition's verifier reads), written and read back.

::

    ==>
    0 drive truck-0 depot city-a          primitive actions, in plan order, each with an id
    …
    root 8 9                              the ids of the initial network's tasks
    8 deliver package-0 city-b -> m-deliver 10 11 12 13     one line per decomposition: id task args -> method child ids
    <==

`format_ipc(plan, hddl=…, hidden=…)` writes a `dsl.htn.Plan` (ids: actions 0…n−1 by plan step, compound tasks
n, n+1, … in preorder; the root line and each method line list their tasks in the plan tree's order, which
the plan checkers require to be consistent with every ``:ordering`` — the verifier reads them so; `hddl` maps `.mg` names to HDDL spellings; `hidden` actions, such as the goal action
of an imported problem, are left out). `parse_ipc(text, file)` reads the format into an `IpcPlan` (E957 with
file:line:col on malformed lines). `to_document(ipc, domain, …)` rebuilds the plan document of
`mgc plan --format json` (subtask labels, bindings, and the state at which each method was applied, chosen
as late as its preconditions allow) so that `dsl.htn.checker.check_plan` can check a plan from any HTN planner.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from dsl.core import MgError, Span, error, trampoline
from dsl.core import Domain
from dsl.core import TaskNetwork
from dsl.htn import linear_order


@dataclass(frozen=True)
class IpcStep:
    id: int
    name: str
    args: tuple[str, ...]
    line: int = field(default=0, compare=False)


@dataclass(frozen=True)
class IpcDecomposition:
    id: int
    task: str
    args: tuple[str, ...]
    method: str
    children: tuple[int, ...]
    line: int = field(default=0, compare=False)


@dataclass(frozen=True)
class IpcPlan:
    """The parsed format: actions in plan order, root ids, and decompositions by id."""

    actions: tuple[IpcStep, ...]
    roots: tuple[int, ...]
    decompositions: tuple[IpcDecomposition, ...]

    def tree(self) -> list:
        """The decomposition forest as nested ``(task, args, method | None, children)`` tuples."""
        steps = {s.id: s for s in self.actions}
        methods = {d.id: d for d in self.decompositions}

        def node(i: int):
            if i in methods:
                d = methods[i]
                children = []
                for c in d.children:
                    children.append((yield (c,)))
                return d.task, d.args, d.method, tuple(children)
            s = steps[i]
            return s.name, s.args, None, ()

        return [trampoline(node, (r,)) for r in self.roots]


def format_ipc(plan, hddl: Callable[[str], str] = lambda n: n, hidden: Iterable[str] = (),
               top: str | None = None) -> str:
    """A verified `dsl.htn.Plan` in the IPC format (see the module docstring); a root whose task is `top` (the
    task standing for a lifted initial network, `Domain.top_task`) is replaced by its children, as the
    problem file wrote them."""
    hidden = set(hidden)
    step_id: dict[int, int] = {}
    lines = ["==>"]
    for i, action in enumerate(plan.actions):
        if action.name in hidden:
            continue
        step_id[i] = len(step_id)
        lines.append(" ".join([str(step_id[i]), hddl(action.name), *map(hddl, action.args)]))
    next_id = len(step_id)
    ids: dict[int, int] = {}
    order: list = []

    def number(root) -> None:
        """Number the compound nodes below `root` in pre-order (with a stack: trees of recursive domains are
        thousands of levels deep)."""
        nonlocal next_id
        stack = [root]
        while stack:
            node = stack.pop()
            if node.primitive:
                continue
            ids[id(node)] = next_id
            next_id += 1
            order.append(node)
            stack.extend(reversed(node.children))

    def ident(node) -> int | None:
        if node.primitive:
            return step_id.get(node.step)
        return ids[id(node)]

    tree = [kid for r in plan.tree for kid in (r.children if top is not None and r.method is not None
                                              and r.task.name == top else (r,))]
    for root in tree:
        number(root)
    roots = [ident(r) for r in tree]
    lines.append(" ".join(["root", *(str(r) for r in roots if r is not None)]))
    for node in order:
        kids = [ident(c) for c in node.children]
        lines.append(" ".join([str(ids[id(node)]), hddl(node.task.name), *map(hddl, node.task.args), "->",
                               hddl(node.method), *(str(k) for k in kids if k is not None)]))
    lines.append("<==")
    return "\n".join(lines) + "\n"


def _fail(message: str, file: str, line: int, col: int = 1, width: int = 1) -> MgError:
    return MgError(error("E957", message, Span(file, line, col, line, col + width)))


def parse_ipc(text: str, file: str = "<plan>") -> IpcPlan:
    """Read the IPC format (text before ``==>`` and after ``<==`` is ignored, as the verifier does)."""
    lines = text.split("\n")
    try:
        start = next(i for i, l in enumerate(lines) if l.strip() == "==>")
    except StopIteration:
        raise _fail("no '==>' line: not an IPC plan", file, 1) from None
    actions: list[IpcStep] = []
    roots: tuple[int, ...] | None = None
    decompositions: list[IpcDecomposition] = []
    seen: set[int] = set()
    where: dict[int, int] = {}
    root_line = 1
    ended = False

    def number(word: str, line: int) -> int:
        if not word.isdigit():
            col = lines[line - 1].find(word) + 1
            raise _fail(f"expected an id (a non-negative integer), got {word!r}", file, line, col, len(word))
        return int(word)

    for index in range(start + 1, len(lines)):
        line_no = index + 1
        raw = lines[index].split(";", 1)[0]
        words = raw.split()
        if not words:
            continue
        if words == ["<=="]:
            ended = True
            break
        if words[0].lower() == "root":
            if roots is not None:
                raise _fail("a second 'root' line", file, line_no)
            roots = tuple(number(w, line_no) for w in words[1:])
            root_line = line_no
            continue
        ident = number(words[0], line_no)
        if ident in seen:
            raise _fail(f"id {ident} used twice", file, line_no)
        seen.add(ident)
        where[ident] = line_no
        if len(words) < 2:
            raise _fail("expected 'ID NAME ARGS…'", file, line_no)
        if "->" in words:
            arrow = words.index("->")
            if arrow < 2 or arrow + 1 >= len(words):
                raise _fail("expected 'ID TASK ARGS… -> METHOD CHILD-IDS…'", file, line_no)
            decompositions.append(IpcDecomposition(ident, words[1], tuple(words[2:arrow]), words[arrow + 1],
                                                   tuple(number(w, line_no) for w in words[arrow + 2:]), line_no))
        else:
            if roots is not None:
                raise _fail("a primitive action after the 'root' line", file, line_no)
            actions.append(IpcStep(ident, words[1], tuple(words[2:]), line_no))
    last = max(1, len(text.rstrip("\n").split("\n")))
    if not ended:
        raise _fail("no '<==' line: the plan is not closed", file, last)
    if roots is None:
        raise _fail("no 'root' line", file, last)
    for d in decompositions:
        for c in d.children:
            if c not in seen:
                raise _fail(f"decomposition {d.id} names child {c}, which no line defines", file, where[d.id])
    for r in roots:
        if r not in seen:
            raise _fail(f"root {r} is defined by no line", file, root_line)
    return IpcPlan(tuple(actions), roots, tuple(decompositions))


def to_document(ipc: IpcPlan, domain: Domain, network: TaskNetwork | None = None,
                rename: Callable[[str], str] = lambda n: n, hidden: Iterable[str] = (),
                file: str = "<ipc plan>") -> dict:
    """The plan document (`mgc plan --format json` shape) of a parsed IPC plan, for `dsl.htn.checker`.

    `rename` maps HDDL spellings to the domain's names; `hidden` actions of the network (an imported goal)
    are appended at the end of the plan. Raises MgError E958 when the plan does not fit the domain."""
    from dsl.hddl.replay import states_of, complete_binding

    network = network if network is not None else domain.network
    hidden = set(hidden)
    if domain.top_task is not None:
        ipc = _with_top(ipc, domain, rename, hidden)
    actions = [(rename(s.name), tuple(rename(a) for a in s.args)) for s in ipc.actions]
    position = {s.id: i for i, s in enumerate(ipc.actions)}
    hidden_labels = [l for l in (network.labels if network else ()) if network.alpha[l].name in hidden]
    for l in hidden_labels:
        position[("hidden", l)] = len(actions)
        actions.append((network.alpha[l].name, network.alpha[l].args))
    states = states_of(domain, actions)
    methods = {m.name: m for m in domain.methods}
    decomps = {d.id: d for d in ipc.decompositions}

    def bad(message: str, line: int = 1) -> MgError:
        return MgError(error("E958", message, Span(file, max(line, 1), 1, max(line, 1), 2)))

    firsts_of: dict[int, int | None] = {}

    def first_step(i: int) -> int | None:
        """The earliest plan step below `i` (None for an empty decomposition), on an explicit stack: a
        recursive domain's tree is as deep as its plan is long. A decomposition below itself is E958."""
        if i not in decomps:
            if i not in position:
                raise bad(f"id {i} is neither an action of the plan nor a decomposition")
            return position[i]
        stack, open_ = [(i, False)], set()
        while stack:
            j, done = stack.pop()
            if j in firsts_of or j not in decomps:
                continue
            if done:
                open_.discard(j)
                steps = [f for f in (position.get(c) if c not in decomps else firsts_of[c]
                                     for c in decomps[j].children) if f is not None]
                firsts_of[j] = min(steps) if steps else None
                continue
            if j in open_:
                raise bad(f"decomposition {j} is below itself", decomps[j].line)
            open_.add(j)
            stack.append((j, True))
            for c in decomps[j].children:
                if c in decomps and c not in firsts_of:
                    if c in open_:
                        raise bad(f"decomposition {c} is below itself", decomps[c].line)
                    stack.append((c, False))
                elif c not in decomps and c not in position:
                    raise bad(f"decomposition {j}: child {c} is neither an action of the plan nor a "
                              "decomposition", decomps[j].line)
        return firsts_of[i]

    def node(i: int, label: str, bound: int):
        """(node json, earliest step under it); `bound` is the first step of any task ordered after it. A
        generator that yields each child's ``(id, label, bound)`` and is sent its result (`trampoline`
        runs it without recursion)."""
        if i not in decomps:
            name, args = actions[position[i]]
            return {"label": label, "task": name, "args": list(args), "step": position[i]}, position[i]
        d = decomps[i]
        method = methods.get(rename(d.method))
        if method is None:
            raise bad(f"decomposition {d.id}: {d.method} is not a method of domain {domain.name}", d.line)
        args = tuple(rename(a) for a in d.args)
        binding = dict(zip(method.task_args, args))
        # the subtasks in an order consistent with the method's, matched to the children in their listed order, so
        # that repeated subtasks (two `nop`s) get labels in the listed order (which the checker then checks)
        by_label = {sub.label: sub for sub in method.subtasks}
        subs = [by_label[l] for l in linear_order([sub.label for sub in method.subtasks], method.order)]
        picks = _assign(subs, list(d.children), binding, {p.name for p in method.params}, decomps, actions,
                        position, rename)
        if picks is None:
            raise bad(f"decomposition {d.id}: its children {list(d.children)} are not the subtasks of "
                      f"{method.name} under one binding", d.line)
        listed = {c: k for k, c in enumerate(d.children)}
        kids = sorted([(sub.label, c) for sub, c in zip(subs, picks)], key=lambda kid: listed[kid[1]])
        children, firsts, ats = [], [], []
        after = _closure(method.order)
        starts = {sub_label: first_step(child) for sub_label, child in kids}
        for sub_label, child in kids:
            later = [starts[b] for a, b in after if a == sub_label and starts[b] is not None]
            js, first = yield child, sub_label, min([bound] + later)
            children.append(js)
            if first is not None:
                firsts.append(first)
            if "at" in js:
                ats.append(js["at"])
        latest = min(firsts + ats + [bound])
        found = complete_binding(domain, method, binding, states, latest)
        if found is None:
            raise bad(f"decomposition {d.id}: no binding of {method.name} satisfies its preconditions", d.line)
        at, full = found
        out = {"label": label, "task": rename(d.task), "args": list(args), "method": method.name,
               "binding": full, "at": at, "children": children}
        return out, min(firsts) if firsts else None

    roots = list(ipc.roots)
    root_after = _closure(network.order) if network is not None else set()
    tree: list[dict] = []
    labels: list[str] = []
    pending: list[tuple[int, str]] = []
    network_labels = linear_order(network.labels, network.order) if network is not None else ()
    for r in roots:
        task = (rename(decomps[r].task), tuple(rename(a) for a in decomps[r].args)) if r in decomps else actions[position[r]]
        label = None
        if network is not None:
            label = next((l for l in network_labels if l not in labels and network.alpha[l].name == task[0]
                          and tuple(network.alpha[l].args) == tuple(task[1])), None)
            if label is None:
                raise bad(f"root {r} ({task[0]} {' '.join(task[1])}) is not a task of the initial network")
        label = label or f"t{len(labels) + 1}"
        labels.append(label)
        pending.append((r, label))
    starts = {label: first_step(r) for r, label in pending}
    for l in hidden_labels:
        starts[l] = position[("hidden", l)]
    for r, label in pending:
        later = [starts[b] for a, b in root_after if a == label and starts.get(b) is not None]
        tree.append(trampoline(node, (r, label, min([len(actions)] + later)))[0])
    for l in hidden_labels:
        labels.append(l)
        tree.append({"label": l, "task": network.alpha[l].name, "args": list(network.alpha[l].args),
                     "step": position[("hidden", l)]})
    if network is None:
        network_json = {"tasks": [dict(id=l, task=t["task"], args=t["args"]) for l, t in zip(labels, tree)],
                        "order": []}
    else:
        network_json = network.to_json()
    return {"plan": [{"action": n, "args": list(a)} for n, a in actions], "network": network_json, "tree": tree}


def _with_top(ipc: IpcPlan, domain: Domain, rename: Callable[[str], str], hidden: set[str]) -> IpcPlan:
    """The plan with the task standing for a lifted initial network (`Domain.top_task`) put back as its one
    root, decomposed by its method into the file's roots (and the hidden actions of that method, such as an
    imported goal, appended to the plan); unchanged when the file already has it as its root."""
    top = domain.top_task
    decomps = {d.id: d for d in ipc.decompositions}
    if len(ipc.roots) == 1 and ipc.roots[0] in decomps and rename(decomps[ipc.roots[0]].task) == top:
        return ipc
    method = next((m for m in domain.methods if m.task == top), None)
    if method is None:
        return ipc
    used = [s.id for s in ipc.actions] + [d.id for d in ipc.decompositions]
    fresh = max(used, default=-1) + 1
    extra = []
    for sub in method.subtasks:
        if sub.task in hidden:
            extra.append(IpcStep(fresh, sub.task, tuple(sub.args)))
            fresh += 1
    root = IpcDecomposition(fresh, top, (), method.name, tuple(ipc.roots) + tuple(s.id for s in extra))
    return IpcPlan(ipc.actions + tuple(extra), (fresh,), ipc.decompositions + (root,))


def _closure(pairs) -> set[tuple[str, str]]:
    succ: dict[str, set[str]] = {}
    for a, b in pairs:
        succ.setdefault(a, set()).add(b)
    out: set[tuple[str, str]] = set()
    for start in list(succ):
        todo = list(succ[start])
        while todo:
            n = todo.pop()
            if (start, n) not in out:
                out.add((start, n))
                todo.extend(succ.get(n, ()))
    return out


MAX_MATCH_STEPS = 100_000
"""Attempts to match a decomposition's children to its method's subtasks (a backtracking search: subtasks
with the same task differ only by the bindings they force). Methods have a handful of subtasks; the limit
keeps a hostile plan file from taking exponential time."""


def _assign(subs: list, free: list[int], binding: dict, variables: set[str], decomps: Mapping, actions: list,
            position: Mapping, rename: Callable[[str], str]) -> list[int] | None:
    """Children for the subtasks, in order, consistent with one extension of `binding` (updated in place)."""
    budget = [MAX_MATCH_STEPS]

    def task_of(c: int) -> tuple[str, tuple[str, ...]]:
        if c in decomps:
            return rename(decomps[c].task), tuple(rename(a) for a in decomps[c].args)
        return actions[position[c]]

    def go(i: int, left: list[int], current: dict) -> list[int] | None:
        if i == len(subs):
            return [] if not left else None
        sub = subs[i]
        for c in left:
            budget[0] -= 1
            if budget[0] < 0:
                raise MgError(error("E958", f"matching children to subtasks took over {MAX_MATCH_STEPS} steps",
                                    Span.unknown("<ipc plan>")))
            name, args = task_of(c)
            if name != sub.task or len(args) != len(sub.args):
                continue
            trial = dict(current)
            if all((trial.setdefault(var, value) if var in variables else var) == value
                   for var, value in zip(sub.args, args)):
                rest = go(i + 1, [x for x in left if x != c], trial)
                if rest is not None:
                    current.clear()
                    current.update(trial)
                    return [c] + rest
        return None

    scratch = dict(binding)
    found = go(0, list(free), scratch)
    if found is not None:
        binding.update(scratch)
    return found
