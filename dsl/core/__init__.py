"""The values every stage of `dsl` shares, importing nothing else of the project: diagnostics and their codes,
λ-terms (`dsl.core.lam`), CCG categories (`dsl.core.category`), task networks (`dsl.core.network`), the checked
Domain IR (`dsl.core.ir`), and small utilities (the atomic writer, the collector pause).

    >>> net = TaskNetwork.sequence([TaskInstance("pick_up", ("block1",))])
    >>> str(net)
    't1: pick_up(block1)'

Public names:

- `Affordance`: The actions an object type affords (seed 000, Section V.D)
- `App`: ``fn(args…)``
- `apply`: ``fn(args…)`` in canonical shape (flattened when the head is a name, curried otherwise)
- `Assign`: Assign(target
- `Atom`: A literal ``[not] p(a1, …)``
- `Atomic`: An atomic category
- `atomic_open`: A binary file that appears at `path` only when the ``with`` body finishes without an exception
- `atomic_write`: Write `data` (text is UTF-8) to `path` atomically
- `AutomatonDecl`: An automaton over opaque symbols, given as inline strings, a file of demonstrations, or a regex
- `beta_normal`: The β-normal form of `t` by normal-order (leftmost-outermost) reduction, in canonical application shape
- `BETA_STEP_LIMIT`: Most β-reductions `beta_normal` performs before giving up
- `BinOp`: Arithmetic ``+ - * / ^``, comparison ``< <= > >= == !=``, logic ``and or``
- `Call`: A call of a named function or predicate, resolved through a registry, never `eval`
- `Category`: TODO
- `Claim`: A verification claim ``check SUBJECT PROPERTY [ARGUMENT]``, evaluated by `verify`
- `Const`: A constant
- `Constraint`: An equality ``x == y`` or inequality ``x != y`` (`negated`) between two variables or objects (HDDL's ``(= ?x ?y)`` / ``(not (= ?x ?y))``), tested once both sides are bound
- `cyclic_gc_paused`: The block runs with the cyclic collector disabled (nested uses are fine)
- `Diagnostic`: What went wrong and where
- `Domain`: Everything one `.mg` file declares, checked
- `error`: TODO
- `Expr`: TODO
- `ForallEffect`: ``add forall (x
- `format_term`: The concrete syntax of `t` with minimal parentheses
- `fresh_name`: `base` itself if not in `avoid`, else `base` with the smallest numeric suffix that is
- `Functor`: ``result/argument`` (direction ``"/"``, looks right) or ``result\\argument`` (``"\\"``, looks left)
- `GrammarDecl`: A Motion Grammar
- `Guard`: ``[expr]``
- `Lam`: Lam(var
- `LexEntry`: A lexicon entry
- `LimitExceeded`: An exponential algorithm passed its documented limit (states, chart items, search nodes, steps)
- `MAX_DIAGNOSTICS`: At most this many diagnostics are reported for one file
- `Method`: A method (Definition 4)
- `MgError`: Raised by library entry points when input is bad
- `Name`: Name(name
- `names`: Every name written in `t`
- `NonterminalRef`: ``<P(x_i, x_ws)>`` on the right of a production (or its head on the left, with parameter names)
- `normalize_lf`: A logical form's normal form
- `Num`: Num(value
- `ObjectDecl`: ObjectDecl(name
- `Operator`: A STRIPS operator (seed 000, Definition 1) with typed parameters
- `Param`: A typed parameter of a predicate, operator, task or method variable
- `PredicateDecl`: PredicateDecl(name
- `Production`: Production(lhs
- `RecEntry`: A plan-recognition lexicon entry (seed 000, Section V.A)
- `Recognition`: The recognition lexicon and its goal categories
- `SemanticAction`: ``{close}``, ``{trapezoid(x0, xn)}`` (calls) or ``{x_r = …
- `SetFunctor`: ``result\\{A, B}``
- `Severity`: TODO
- `size_exceeds`: True when `t` has more than `limit` nodes
- `Span`: A region of a source file
- `Subtask`: A labelled subtask of a method
- `Symbol`: TODO
- `TaskDecl`: A compound task (seed 000, Definition 2)
- `TaskInstance`: α(t)
- `TaskNetwork`: T (the labels, in a stable order), α (label → `TaskInstance`) and ≺ (pairs of labels)
- `Term`: TODO
- `Terminal`: A token the sensors produce (a time event, an assembly symbol)
- `TypeDecl`: A type
- `UnOp`: ``-e``, ``not e`` and the norm ``|e|`` (op ``"norm"``)
- `Var`: Var(name
- `warning`: TODO
"""
from __future__ import annotations

from .category import Atomic, Category, Functor, SetFunctor
from .codes import MAX_DIAGNOSTICS
from .diagnostics import Diagnostic, error, LimitExceeded, MgError, Severity, Span, warning
from .files import atomic_open, atomic_write
from .gcpause import cyclic_gc_paused
from .ir import (Affordance, Assign, Atom, AutomatonDecl, BinOp, Call, Claim, Constraint, Domain, Expr,
    ForallEffect, GrammarDecl, Guard, LexEntry, Method, Name, NonterminalRef, Num, ObjectDecl, Operator, Param,
    PredicateDecl, Production, RecEntry, Recognition, SemanticAction, Subtask, Symbol, TaskDecl, Terminal,
    TypeDecl, UnOp)
from .lam import (App, apply, beta_normal, BETA_STEP_LIMIT, Const, format_term, fresh_name, Lam, names,
    normalize_lf, size_exceeds, Term, Var)
from .network import TaskInstance, TaskNetwork

__all__ = [
    "Affordance", "App", "apply", "Assign", "Atom", "Atomic", "atomic_open", "atomic_write",
    "AutomatonDecl", "beta_normal", "BETA_STEP_LIMIT", "BinOp", "Call", "Category", "Claim", "Const",
    "Constraint", "cyclic_gc_paused", "Diagnostic", "Domain", "error", "Expr", "ForallEffect", "format_term",
    "fresh_name", "Functor", "GrammarDecl", "Guard", "Lam", "LexEntry", "LimitExceeded", "MAX_DIAGNOSTICS",
    "Method", "MgError", "Name", "names", "NonterminalRef", "normalize_lf", "Num", "ObjectDecl", "Operator",
    "Param", "PredicateDecl", "Production", "RecEntry", "Recognition", "SemanticAction", "SetFunctor", "Severity",
    "size_exceeds", "Span", "Subtask", "Symbol", "TaskDecl", "TaskInstance", "TaskNetwork", "Term", "Terminal",
    "TypeDecl", "UnOp", "Var", "warning",
]
