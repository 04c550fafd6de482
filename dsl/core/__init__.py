"""The values every stage of `dsl` shares, importing nothing else of the project: diagnostics and their codes,
λ-terms (`dsl.core.lam`), CCG categories (`dsl.core.category`), task networks (`dsl.core.network`), the checked
Domain IR (`dsl.core.ir`), and small utilities (the atomic writer, the collector pause).

    >>> net = TaskNetwork.build([("t1", TaskInstance("pick_up", ("block1",)))])
    >>> net.labels, str(net.alpha["t1"])
    (('t1',), 'pick_up(block1)')

Public names:

- `CODES`: the front end's diagnostic codes with a one-line meaning each (a code never changes meaning)
- `DECLARATION_KEYWORDS`: the reserved words that start a top-level declaration
- `Affordance`: The actions an object type affords (seed 000, Section V.D)
- `App`: λ-term application ``fn(args…)``
- `ASSOCIATIVE`: the connectives whose nesting is immaterial: ``seq(seq(a, b), c)`` is ``seq(a, b, c)``
- `apply`: ``fn(args…)`` in canonical shape (flattened when the head is a name, curried otherwise)
- `Assign`: a semantic rule's assignment ``target = expr``
- `Atom`: a literal ``[not] p(a1, …)``
- `Atomic`: an atomic CCG category, with optional features
- `automaton_drawing`: An automaton as a standalone SVG element, drawn in layers without Graphviz
- `automaton_layout`: Where `automaton_drawing` puts states and labels (no two labels overlap)
- `atomic_open`: A binary file that appears at `path` only when the ``with`` body finishes without an exception
- `atomic_write`: Write `data` (text is UTF-8) to `path` atomically (the one output policy: links followed, non-regular targets refused, OS errors as E011)
- `AutomatonDecl`: An automaton over opaque symbols, given as inline strings, a file of demonstrations, or a regex
- `beta_normal`: The β-normal form of `t` by normal-order (leftmost-outermost) reduction, in canonical application shape
- `BETA_STEP_LIMIT`: Most β-reductions `beta_normal` performs before giving up
- `BinOp`: a binary expression: arithmetic, comparison or logic
- `Call`: A call of a named function or predicate, resolved through a registry, never `eval`
- `Category`: a CCG category (any of the category values)
- `Claim`: A verification claim ``check SUBJECT PROPERTY [ARGUMENT]``, evaluated by `verify`
- `Const`: a λ-term constant
- `Condition`: One conjunct of a precondition (an `Atom`, a `Constraint` or a `Quantified`)
- `Constraint`: An equality ``x == y`` or inequality ``x != y`` (`negated`) between two variables or objects (HDDL's ``(= ?x ?y)`` / ``(not (= ?x ?y))``), tested once both sides are bound
- `cyclic_gc_paused`: The block runs with the cyclic collector disabled (nested uses are fine)
- `Diagnostic`: What went wrong and where
- `did_you_mean`: A note ``did you mean 'X'?`` for a misspelled name, or None when nothing is near
- `Domain`: Everything one `.mg` file declares, checked
- `ensure_folder`: Create an output folder (and its parents); E011 when it cannot be or is not a folder
- `error`: an error `Diagnostic` with its code, message, span and notes
- `Expr`: an expression of a Motion Grammar guard or rule (any of the expression values)
- `ForallEffect`: an effect on every object of a type: ``add forall (x: t) p(x)``
- `format_term`: The concrete syntax of `t` with minimal parentheses
- `fresh_name`: `base` itself if not in `avoid`, else `base` with the smallest numeric suffix that is
- `Functor`: ``result/argument`` (direction ``"/"``, looks right) or ``result\\argument`` (``"\\"``, looks left)
- `GrammarDecl`: a Motion Grammar declaration: its productions, guards and semantic actions
- `Guard`: a guard ``[expr]`` of a production
- `Lam`: a λ-abstraction ``\\x. body``
- `LexEntry`: a lexicon entry: phrase, category and λ-term
- `LimitExceeded`: An exponential algorithm passed its documented limit (states, chart items, search nodes, steps)
- `MAX_DIAGNOSTICS`: At most this many diagnostics are reported for one file
- `MAX_NESTING_DEPTH`: the deepest nesting accepted in one declaration, λ-term or regular expression (E005)
- `Method`: A method (Definition 4)
- `MgError`: Raised by library entry points when input is bad
- `Name`: a name in an expression (a sensor or a variable)
- `names`: Every name written in `t`
- `nearest`: The candidates nearest to a misspelled name (difflib, without case), best first
- `NonterminalRef`: ``<P(x_i, x_ws)>`` on the right of a production (or its head on the left, with parameter names)
- `output_error`: The `MgError` (E011) for an output path that cannot be written
- `output_target`: The file an output at a path replaces (links followed), with its permission bits; E011 when refused
- `normalize_lf`: A logical form's normal form
- `Num`: a number in an expression
- `ObjectDecl`: an object and its type
- `os_error_text`: What an operating-system error means for the user (its advice, or its own text)
- `Operator`: A STRIPS operator (seed 000, Definition 1) with typed parameters
- `Param`: A typed parameter of a predicate, operator, task or method variable
- `PredicateDecl`: a predicate and its parameters
- `Production`: a production of a Motion Grammar
- `Quantified`: ``forall (x: t, …) (c1, …)`` / ``exists …`` in a precondition
- `RecEntry`: A plan-recognition lexicon entry (seed 000, Section V.A)
- `Recognition`: The recognition lexicon and its goal categories
- `SemanticAction`: ``{close}``, ``{trapezoid(x0, xn)}`` (calls) or ``{x_r = …
- `SetFunctor`: a CCG category with set arguments ``result\\{A, B}``
- `Severity`: error, warning or note
- `size_exceeds`: True when `t` has more than `limit` nodes
- `Span`: A region of a source file
- `Subtask`: A labelled subtask of a method
- `suggestions`: The names a did-you-mean note suggests (for editors' quick fixes)
- `Symbol`: a terminal or nonterminal of a production
- `TaskDecl`: A compound task (seed 000, Definition 2)
- `TaskInstance`: α(t): a task name and its arguments
- `TaskNetwork`: T (the labels, in a stable order), α (label → `TaskInstance`) and ≺ (pairs of labels)
- `trampoline`: Run a generator-written recursive walk on an explicit stack (trees as deep as their input is long)
- `Term`: a λ-term (any of the term values)
- `Terminal`: A token the sensors produce (a time event, an assembly symbol)
- `TypeDecl`: a type and its supertype
- `UnOp`: ``-e``, ``not e`` and the norm ``|e|`` (op ``"norm"``)
- `Var`: a λ-term variable
- `warning`: a warning `Diagnostic`
"""
from __future__ import annotations

from .category import Atomic, Category, Functor, SetFunctor
from .codes import CODES, MAX_DIAGNOSTICS, MAX_NESTING_DEPTH
from .drawing import automaton_drawing, automaton_layout
from .diagnostics import Diagnostic, error, LimitExceeded, MgError, Severity, Span, warning
from .files import atomic_open, atomic_write, ensure_folder, os_error_text, output_error, output_target
from .gcpause import cyclic_gc_paused
from .suggest import did_you_mean, nearest, suggestions
from .ir import (Affordance, Assign, Atom, AutomatonDecl, BinOp, Call, Claim, Condition, Constraint, Domain, Expr,
    ForallEffect, GrammarDecl, Guard, LexEntry, Method, Name, NonterminalRef, Num, ObjectDecl, Operator, Param,
    PredicateDecl, Production, Quantified, RecEntry, Recognition, SemanticAction, Subtask, Symbol, TaskDecl, Terminal,
    TypeDecl, UnOp)
from .lam import (App, apply, ASSOCIATIVE, beta_normal, BETA_STEP_LIMIT, Const, format_term, fresh_name, Lam, names,
    normalize_lf, size_exceeds, Term, Var)
from .network import TaskInstance, TaskNetwork
from .recursion import trampoline
from .keywords import DECLARATION_KEYWORDS

__all__ = [
    "CODES", "DECLARATION_KEYWORDS",
    "Affordance", "App", "apply", "ASSOCIATIVE", "Assign", "Atom", "Atomic", "atomic_open", "atomic_write",
    "automaton_drawing", "automaton_layout", "AutomatonDecl", "beta_normal", "BETA_STEP_LIMIT", "BinOp", "Call",
    "Category", "Claim", "Condition", "Const", "Constraint", "cyclic_gc_paused", "Diagnostic", "did_you_mean",
    "Domain", "ensure_folder", "error", "Expr", "ForallEffect", "format_term", "fresh_name", "Functor",
    "GrammarDecl", "Guard", "Lam", "LexEntry", "LimitExceeded", "MAX_DIAGNOSTICS", "MAX_NESTING_DEPTH", "Method", "MgError", "Name",
    "names", "nearest", "NonterminalRef", "normalize_lf", "Num", "ObjectDecl", "Operator", "os_error_text",
    "output_error", "output_target", "Param", "PredicateDecl", "Production", "Quantified", "RecEntry", "Recognition",
    "SemanticAction", "SetFunctor", "Severity", "size_exceeds", "Span", "Subtask", "suggestions", "Symbol",
    "TaskDecl", "TaskInstance", "TaskNetwork", "Term", "Terminal", "trampoline",
    "TypeDecl", "UnOp", "Var", "warning",
]
