"""Task terms from text (``pick_up(block1)``) and the check of a network against a domain.

`mgc plan --task` uses these; the translator (`dsl.ccg.translate`) builds networks itself and they are checked
the same way before planning.
"""
from __future__ import annotations

import re
from dataclasses import replace
from typing import Iterable, NamedTuple, Sequence

from dsl.core import Diagnostic, Domain, MgError, Span, TaskInstance, TaskNetwork, did_you_mean, error

_TASK = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\(\s*(.*?)\s*\))?\s*$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_ARG = re.compile(r"[^,]+|(?<=,)(?=,|$)|^(?=,)")     # each comma-separated part, empty ones included


class TaskTerm(NamedTuple):
    """A task term read from text, with the 1-based columns (in that text) where its name and each argument
    start, so that a problem with a name can point at it."""

    task: TaskInstance
    name_column: int
    arg_columns: tuple[int, ...]


def read_task(text: str, where: str = "--task", label: str | None = None) -> TaskTerm:
    """``name(arg, …)`` or a bare ``name`` → `TaskTerm`; MgError (E301) in file `where`, at the column of the
    first argument that is not a name, otherwise (its message starts with `label`, by default `where`).

    >>> read_task(" pick_up(block1, ground)")
    TaskTerm(task=TaskInstance(name='pick_up', args=('block1', 'ground')), name_column=2, arg_columns=(10, 18))
    """
    match = _TASK.match(text)
    column, width = 1, len(text)
    if match:
        args, columns = [], []
        if match.group(2) is not None and match.group(2) != "":
            offset = match.start(2)
            for part in _ARG.finditer(match.group(2)):
                name = part.group().strip()
                at = offset + part.start() + (len(part.group()) - len(part.group().lstrip()))
                if not _NAME.match(name):
                    column, width = at + 1, max(1, len(name))
                    break
                args.append(name)
                columns.append(at + 1)
            else:
                return TaskTerm(TaskInstance(match.group(1), tuple(args)), match.start(1) + 1, tuple(columns))
        else:
            return TaskTerm(TaskInstance(match.group(1), ()), match.start(1) + 1, ())
    raise MgError(replace(error("E301", f"{label or where}: expected a task like pick_up(block1), got {text!r}",
                                Span(where, 1, column, 1, column + max(1, width))), text=text))


def parse_task(text: str, where: str = "--task") -> TaskInstance:
    """``name(arg, …)`` or a bare ``name`` → `TaskInstance`; MgError (E301) naming `where` otherwise."""
    return read_task(text, where).task


def task_network(domain: Domain, tasks: Iterable[TaskInstance], ordered: bool = True) -> TaskNetwork:
    """A network of the tasks with symbols ``t1, t2, …``, in sequence (``ordered``) or unordered; checked."""
    network = _network(tasks, ordered)
    check_network(domain, network)
    return network


def _network(tasks: Iterable[TaskInstance], ordered: bool) -> TaskNetwork:
    items = [(f"t{i}", t) for i, t in enumerate(tasks, start=1)]
    order = [(items[i][0], items[i + 1][0]) for i in range(len(items) - 1)] if ordered else []
    return TaskNetwork.build(items, order)


def typed_task_network(domain: Domain, texts: Sequence[str], where: str, option: str = "--task") -> TaskNetwork:
    """The network of task terms a user typed (``--task 'pick_up(block1)'``, repeatable), in sequence, checked
    against `domain`. MgError (E301) with every problem located in file `where` (``<command line>``) at the
    column, in its term, of the name that is wrong, with a did-you-mean note when a name is near.

    >>> import dsl
    >>> d = dsl.loads("domain d\\ntypes block\\nobjects block1: block\\noperator GO_TO(o: block)\\n")
    >>> try:
    ...     typed_task_network(d, ["GO_TO(blok1)"], "<command line>")
    ... except MgError as exc:
    ...     [(str(x.span), x.notes) for x in exc.diagnostics]
    [('<command line>:1:7', ("did you mean 'block1'?",))]
    """
    terms = []
    problems: list[Diagnostic] = []
    for text in texts:
        try:
            terms.append(read_task(text, where, option))
        except MgError as exc:
            problems.extend(exc.diagnostics)
    for text, term in zip(texts, terms) if not problems else ():
        name_span = Span(where, 1, term.name_column, 1, term.name_column + len(term.task.name))
        arg_spans = [Span(where, 1, c, 1, c + len(a)) for c, a in zip(term.arg_columns, term.task.args)]
        problems.extend(replace(d, text=text)
                        for d in _task_problems(domain, term.task, f"{option} {text!r}", name_span, arg_spans))
    if problems:
        raise MgError(problems)
    return _network((t.task for t in terms), ordered=True)


def check_network(domain: Domain, network: TaskNetwork) -> None:
    """MgError (E301) listing every task that names nothing, has the wrong arity or ill-typed arguments."""
    problems = []
    where = Span.unknown(domain.source)
    for label in network.labels:
        task = network.alpha[label]
        problems.extend(_task_problems(domain, task, f"task {task}", where, [where] * len(task.args)))
    if problems:
        raise MgError(problems)


def _task_problems(domain: Domain, task: TaskInstance, shown: str, name_span: Span,
                   arg_spans: Sequence[Span]) -> list[Diagnostic]:
    """What is wrong with one task against `domain` (a name that names nothing, the arity, argument types),
    each problem at the span of the name it is about, with a did-you-mean note when a name is near."""
    if task.name in domain.operator_map:
        params = domain.operator_map[task.name].params
    elif task.name in domain.task_map:
        params = domain.task_map[task.name].params
    else:
        known = ", ".join(sorted(domain.task_map)) or "none"
        hint = did_you_mean(task.name, [*domain.task_map, *domain.operator_map])
        return [error("E301", f"{shown}: {task.name} is neither a task nor an operator of domain {domain.name} "
                              f"(tasks: {known})", name_span, *([hint] if hint else []))]
    signature = f"{task.name}({', '.join(f'{p.name}: {p.type}' for p in params)})"
    if len(params) != len(task.args):
        return [error("E301", f"{shown}: {task.name} takes {len(params)} argument(s)", name_span,
                      f"the signature is {signature}")]
    problems = []
    for p, a, span in zip(params, task.args, arg_spans):
        fitting = [o.name for o in domain.objects if domain.is_subtype(o.type, p.type)]
        decl = domain.object_map.get(a)
        if decl is None:
            hint = did_you_mean(a, fitting) or did_you_mean(a, domain.object_map)
            problems.append(error("E301", f"{shown}: {a} is not an object of domain {domain.name}", span,
                                  *([hint] if hint else [])))
        elif not domain.is_subtype(decl.type, p.type):
            hint = did_you_mean(a, fitting)
            problems.append(error("E301", f"{shown}: {a} is a {decl.type}, but {p.name} must be a {p.type}", span,
                                  *([hint] if hint else [f"the signature is {signature}"])))
    return problems
