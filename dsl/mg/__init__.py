"""The Motion Grammar runtime (seed 001, Section III.A, Figs. 2, 12, 13): grammars whose tokens are sensor
events and whose productions carry the semantic rules that compute the control input.

* `compile_grammar(grammar, registry)` — the LL(1) table at compile time (non-LL(1) grammars are rejected
  with located conflicts) and closures for every guard, argument and rule (`dsl.mg.expr`, never `eval`);
* `OnlineParser` — the controller: per tick, sensor readings → tokens → one predictive parse step or more →
  the rule in force → outputs for Eq. (2); faults stop it with the parse stack (`Fault`);
* `Supervisor` — a DFA that refuses tokens it forbids (MGK's supervised parser);
* `task_grammar(dfa, expansion, expand)` — a task automaton as a right-linear grammar on top of a Motion
  Grammar (the assembly DFA over the pick-and-place grammar of Fig. 13).

Public names:

- `E_ARITY`: A nonterminal used with a different number of arguments than its head declares, or never defined
- `E_NOT_LL1`: A Motion Grammar whose LL(1) table has a conflict
- `E_UNBOUND`: A function or action the grammar names is not in the application's registry
- `GUARD_TIMEOUT`: Seconds the parser waits for an expected guard before it reports a fault
- `MAX_STEPS_PER_TICK`: Parse steps (expansions, actions, tokens) within one tick before a fault
- `CompiledGrammar`: A Motion Grammar ready to run
- `EvalError`: An expression could not be evaluated (unbound name, a vector compared with <, a failing call)
- `Fault`: Why the parser stopped
- `OnlineParser`: The controller of one Motion Grammar run (see the module docstring)
- `Refusal`: Raised by a registry action that will not do what it is asked (a colliding placement or path)
- `Scope`: Name look-up through a chain of mappings, innermost first (production parameters, the controller's variables, the sensor readings, the constants)
- `Supervisor`: a DFA that refuses the tokens it forbids (MGK's supervised parser)
- `TraceEntry`: one parse event of the online parser (tick, token, production, rule)
- `compile_expr`: A closure ``f(scope) -> value`` computing `expr`
- `compile_grammar`: Check and compile `grammar` against `registry`
- `evaluate`: Evaluate once (compiles on the fly
- `production_text`: a production as `.mg` text
- `run_offline`: Feed a sequence of sensor readings (each may carry ``"events"``) and collect the outputs
- `task_grammar`: The combined grammar (see the module docstring)
"""
from __future__ import annotations

from .compile import compile_grammar, CompiledGrammar, E_ARITY, E_NOT_LL1, E_UNBOUND, production_text
from .compose import task_grammar
from .expr import compile_expr, EvalError, evaluate, Scope
from .online import Fault, GUARD_TIMEOUT, MAX_STEPS_PER_TICK, OnlineParser, Refusal, run_offline, TraceEntry
from .supervisor import Supervisor

__all__ = [
    "compile_expr", "compile_grammar", "CompiledGrammar", "E_ARITY", "E_NOT_LL1", "E_UNBOUND",
    "EvalError", "evaluate", "Fault", "GUARD_TIMEOUT", "MAX_STEPS_PER_TICK", "OnlineParser", "production_text",
    "Refusal", "run_offline", "Scope", "Supervisor", "task_grammar", "TraceEntry",
]
