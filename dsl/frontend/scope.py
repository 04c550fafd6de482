"""The symbol tables of one file while it is checked (`Scope`) and the argument check every declaration
kind shares (`check_args`); used by `dsl.frontend.checker` and `dsl.frontend.check_language`."""
from __future__ import annotations

from dataclasses import dataclass, field

from dsl.frontend import ast
from dsl.core import Param
from dsl.core import Diagnostic, Severity, Span, did_you_mean, error

ROOT_TYPE = "object"
"""The root type, always declared (a file may still list it in `types`); a type declared without a
supertype is a subtype of it, as in PDDL."""


@dataclass
class Scope:
    """The symbol tables of one file while it is being checked (local to one `check_module` call)."""

    path: str
    diagnostics: list[Diagnostic] = field(default_factory=list)
    types: dict[str, ast.TypeItem] = field(default_factory=dict)
    objects: dict[str, ast.Ident] = field(default_factory=dict)       # object name → its type ident
    predicates: dict[str, tuple[Param, ...]] = field(default_factory=dict)
    operators: dict[str, tuple[Param, ...]] = field(default_factory=dict)
    tasks: dict[str, tuple[Param, ...]] = field(default_factory=dict)
    categories: dict[str, ast.Ident] = field(default_factory=dict)
    automata: dict[str, ast.Ident] = field(default_factory=dict)
    grammars: dict[str, ast.Ident] = field(default_factory=dict)

    def report(self, code: str, message: str, span: Span, *notes: str) -> None:
        self.diagnostics.append(error(code, message, span, *notes))

    def warn(self, code: str, message: str, span: Span, *notes: str) -> None:
        self.diagnostics.append(Diagnostic(Severity.WARNING, code, message, span, tuple(notes)))

    def hint(self, name: str, *pools) -> tuple[str, ...]:
        """The did-you-mean note for a misspelled `name` among the names of `pools` (as a notes tuple)."""
        note = did_you_mean(name, [n for pool in pools for n in pool])
        return (note,) if note else ()

    def undefined(self, code: str, what: str, name: str, span: Span, *pools, suffix: str = "") -> None:
        """E1xx ``undefined WHAT 'NAME'`` with the nearest declared names of `pools` as a did-you-mean note."""
        self.report(code, f"undefined {what} '{name}'{suffix}", span, *self.hint(name, *pools))

    def type_names(self) -> list[str]:
        return [ROOT_TYPE, *self.types]

    def known_type(self, name: str) -> bool:
        return name == ROOT_TYPE or name in self.types

    def is_subtype(self, sub: str, sup: str) -> bool:
        """`sup` is `sub` or one of its ancestors (over every supertype of a type with several)."""
        seen: set[str] = set()
        todo = [sub]
        while todo:
            current = todo.pop()
            if current == sup:
                return True
            if current in seen:
                continue
            seen.add(current)
            item = self.types.get(current)
            if item is not None and item.parent is not None:
                todo.append(item.parent.name)
                todo.extend(t.name for t in getattr(item, "more", ()))
            elif current != ROOT_TYPE:
                todo.append(ROOT_TYPE)
        return False

    def schema(self, name: str) -> tuple[Param, ...] | None:
        """Parameters of a task or operator, None when neither is declared."""
        if name in self.tasks:
            return self.tasks[name]
        return self.operators.get(name)


def check_args(scope: Scope, what: str, params: tuple[Param, ...], args: tuple[ast.Ident, ...],
               env: dict[str, str], span: Span) -> None:
    """Arity (E106), each argument a variable of `env` or an object (E104), types (E107, with subtyping)."""
    if len(args) != len(params):
        scope.report("E106", f"{what} takes {len(params)} argument{'s' * (len(params) != 1)}, "
                             f"got {len(args)}", span)
        return
    for arg, param in zip(args, params):
        if arg.name in env:
            arg_type = env[arg.name]
        elif arg.name in scope.objects:
            arg_type = scope.objects[arg.name].name
        else:
            scope.undefined("E104", "object or variable", arg.name, arg.span, env, scope.objects)
            continue
        if (scope.known_type(arg_type) and scope.known_type(param.type)
                and not scope.is_subtype(arg_type, param.type)):
            scope.report("E107", f"'{arg.name}' has type {arg_type}, but parameter {param.name} of {what} "
                                 f"has type {param.type}", arg.span)
