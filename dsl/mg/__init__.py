"""The Motion Grammar runtime (seed 001, Section III.A, Figs. 2, 12, 13): grammars whose tokens are sensor
events and whose productions carry the semantic rules that compute the control input.

* `compile_grammar(grammar, registry)` — the LL(1) table at compile time (non-LL(1) grammars are rejected
  with located conflicts) and closures for every guard, argument and rule (`dsl.mg.expr`, never `eval`);
* `OnlineParser` — the controller: per tick, sensor readings → tokens → one predictive parse step or more →
  the rule in force → outputs for Eq. (2); faults stop it with the parse stack (`Fault`);
* `Supervisor` — a DFA that refuses tokens it forbids (MGK's supervised parser);
* `task_grammar(dfa, expansion, expand)` — a task automaton as a right-linear grammar on top of a Motion
  Grammar (the assembly DFA over the pick-and-place grammar of Fig. 13).
"""
from dsl.mg.compile import E_ARITY, E_NOT_LL1, E_UNBOUND, CompiledGrammar, compile_grammar, production_text
from dsl.mg.compose import task_grammar
from dsl.mg.expr import EvalError, Scope, compile_expr, evaluate
from dsl.mg.online import GUARD_TIMEOUT, MAX_STEPS_PER_TICK, Fault, OnlineParser, Refusal, TraceEntry, run_offline
from dsl.mg.supervisor import Supervisor

__all__ = [
    "E_ARITY", "E_NOT_LL1", "E_UNBOUND", "GUARD_TIMEOUT", "MAX_STEPS_PER_TICK", "CompiledGrammar", "EvalError",
    "Fault", "OnlineParser", "Refusal", "Scope", "Supervisor", "TraceEntry", "compile_expr", "compile_grammar",
    "evaluate", "production_text", "run_offline", "task_grammar",
]
