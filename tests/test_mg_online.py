"""The Motion Grammar runtime (seed 001, Sections III.A and VI, Figs. 2 and 12): compile-time LL(1), the online
parser's stages, tokens, rules and faults, the supervisor, and a task automaton over a grammar."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import dsl
from dsl.automata import from_strings, parse_regex, thompson, minimize
from dsl.core.diagnostics import MgError
from dsl.core.ir import NonterminalRef
from dsl.mg import (E_ARITY, E_NOT_LL1, E_UNBOUND, OnlineParser, Refusal, Supervisor, compile_grammar,
                    run_offline, task_grammar)
from kinematics.profiles import Trapezoid

RATE = 200.0


def trapezoid_grammar():
    return dsl.load("grammars/assembly.mg").grammar_map["trapezoid"]


def constants(profile: Trapezoid, x_0=0.0, x_n=None):
    x_n = profile.distance if x_n is None else x_n
    return {"x_0": x_0, "x_n": x_n, "a_m": profile.a_max, "v_m": profile.peak, "t0": 0.0, "t1": profile.t1,
            "t2": profile.t2, "t3": profile.tn, "t_n": profile.tn}


def run_profile(profile: Trapezoid, seconds: float):
    parser = OnlineParser(compile_grammar(trapezoid_grammar(), {}), constants=constants(profile))
    times = np.arange(0.0, seconds, 1.0 / RATE)
    outputs = run_offline(parser, [{"time": float(t)} for t in times])
    return parser, times, outputs


def test_section_VI_A_fig12_stage_boundaries_and_velocities():
    profile = Trapezoid.plan(0.4, 0.2, 0.5)             # t1 = 0.4 s, t2 = 2 s, tn = 2.4 s
    parser, times, outputs = run_profile(profile, 3.0)
    assert parser.status == "accepted"
    consumed = [(e.time, e.token) for e in parser.trace if e.event == "token"]
    assert [tok for _, tok in consumed] == ["[t >= t0]", "[t >= t1]", "[t >= t2]", "[t >= t3]"]
    # each time token arrives at the first tick at or after its stage boundary
    for (when, _), boundary in zip(consumed, (0.0, profile.t1, profile.t2, profile.tn)):
        assert boundary <= when + 1e-9 < boundary + 1.0 / RATE + 1e-9
    # the stage rules reproduce the profile: positions and velocities of Fig. 12 (corrected) at every tick
    want_x, want_v = profile.sample(times)
    got_x = np.array([o["x_r"] for o in outputs])
    got_v = np.array([o["v_r"] for o in outputs], dtype=float)
    assert np.allclose(got_x, want_x, atol=1e-9)
    assert np.allclose(got_v, want_v, atol=1e-9)
    assert got_v.max() == pytest.approx(0.2) and got_x[-1] == pytest.approx(0.4)


def test_section_VI_A_fig12_triangular_profile_skips_the_cruise():
    profile = Trapezoid.plan(0.02, 0.2, 0.5)            # too short to reach 0.2 m/s
    assert profile.triangular
    parser, times, outputs = run_profile(profile, 0.6)
    t1_token = next(e for e in parser.trace if e.token == "[t >= t1]")
    t2_token = next(e for e in parser.trace if e.token == "[t >= t2]")
    assert t1_token.tick == t2_token.tick                # T2 lasts no time: both tokens in one tick
    got_v = np.array([o["v_r"] for o in outputs], dtype=float)
    assert got_v.max() == pytest.approx(profile.peak, rel=0.05) and got_v.max() < 0.2


def test_rules_in_force_are_the_productions_predicted():
    profile = Trapezoid.plan(0.4, 0.2, 0.5)
    parser, _, _ = run_profile(profile, 3.0)
    expanded = [e.production.split(" →")[0] for e in parser.trace if e.event == "expand"]
    assert expanded == ["<T1>", "<T2>", "<T3>", "<T4>"]
    rules = [e.rule for e in parser.trace if e.event == "action"]
    assert rules[0] == "x_r = x_0 + 0.5 * a_m * t ^ 2; v_r = a_m * t" and rules[-1] == "x_r = x_n; v_r = 0"


def test_fault_on_unexpected_token_reports_the_stack_and_stops():
    profile = Trapezoid.plan(0.4, 0.2, 0.5)
    parser = OnlineParser(compile_grammar(trapezoid_grammar(), {}), constants=constants(profile))
    assert parser.tick({"time": 0.0}) is not None
    assert parser.tick({"time": 0.1}, ["estop"]) is None          # not a token of the grammar
    assert parser.status == "fault"
    f = parser.fault
    assert f.kind == "unexpected_token" and f.token == "estop" and f.tick == 2
    assert f.expected == ("[t >= t1]",) and f.stack[0] == "[t >= t1]" and "<T3>" in f.stack
    assert "parse stack" in str(f)
    assert parser.tick({"time": 0.2}) is None                      # stays stopped: no reference any more


GRASP = """
grammar g
  <job> -> <move> <grasp> ;
  <move> -> {go(1)} [done(1)] ;
  <grasp> -> {close} [closed] ;
"""


def test_actions_call_the_registry_once_and_guards_wait():
    calls = []
    state = {"closed": False}
    reg = {"go": lambda n: calls.append(("go", n)) or {"x_r": n}, "done": lambda n: True,
           "close": lambda: calls.append(("close",)), "closed": lambda: state["closed"]}
    parser = OnlineParser(compile_grammar(dsl.loads(GRASP).grammars[0], reg))
    for k in range(5):
        parser.tick({"time": k * 0.01})
    assert calls == [("go", 1.0), ("close",)] and parser.status == "running"
    assert parser.variables["x_r"] == 1.0
    state["closed"] = True
    parser.tick({"time": 0.05})
    assert parser.status == "accepted"


def test_a_refusing_action_is_a_fault_naming_objects():
    def go(n):
        raise Refusal("path collides: bar0 and palm", ("bar0", "palm"))

    reg = {"go": go, "done": lambda n: True, "close": lambda: None, "closed": lambda: True}
    parser = OnlineParser(compile_grammar(dsl.loads(GRASP).grammars[0], reg))
    assert parser.tick({"time": 0.0}) is None
    assert parser.fault.kind == "refused" and parser.fault.objects == ("bar0", "palm")


def test_guard_timeout_is_a_fault():
    reg = {"go": lambda n: None, "done": lambda n: False, "close": lambda: None, "closed": lambda: True}
    parser = OnlineParser(compile_grammar(dsl.loads(GRASP).grammars[0], reg), guard_timeout=0.5)
    for k in range(100):
        if parser.tick({"time": k * 0.01}) is None:
            break
    assert parser.fault.kind == "timeout" and "[done(1)]" in parser.fault.message


def test_not_ll1_grammar_is_rejected_with_located_conflicts():
    text = "grammar bad\n  <A> -> [p] <B> | [p] <C> ;\n  <B> -> x ;\n  <C> -> y ;\n"
    with pytest.raises(MgError) as err:
        compile_grammar(dsl.loads(text, "bad.mg").grammars[0], {})
    d = err.value.diagnostics[0]
    assert d.code == E_NOT_LL1 and d.span.file == "bad.mg" and d.span.line == 2
    assert "[p]" in d.message and "<A>" in d.message


def test_unbound_action_and_arity_are_located():
    text = "grammar g\n  <A> -> {spin(1)} <B(1)> ;\n  <B(x)> -> [near(x)] ;\n"
    grammar = dsl.loads(text, "g.mg").grammars[0]
    with pytest.raises(MgError) as err:
        compile_grammar(grammar, {})
    codes = sorted((d.code, d.span.line) for d in err.value.diagnostics)
    assert codes == [(E_UNBOUND, 2), (E_UNBOUND, 3)]
    compile_grammar(grammar, {"near": lambda x: True, "spin": lambda n: None})
    # the front end already rejects a wrong arity (E106); a grammar built in Python is checked again
    a, b = grammar.productions
    wrong = replace(grammar, productions=(replace(a, rhs=(NonterminalRef("B", ()),)), b))
    with pytest.raises(MgError) as err:
        compile_grammar(wrong, {"near": lambda x: True})
    assert [d.code for d in err.value.diagnostics] == [E_ARITY]


def test_supervisor_refuses_a_forbidden_symbol():
    # the task language lets any symbol come in any order; the supervisor only allows a b
    task = minimize(thompson(parse_regex("(a | b)*")))
    expansion = dsl.loads("grammar g\n  <work(n)> -> {count(n)} ;\n").grammars[0]
    seen = []
    reg = {"count": lambda n: seen.append(n)}
    top = task_grammar(task, expansion, lambda s: NonterminalRef("work", (dsl.loads(
        f"grammar h\n  <Z> -> [{1 if s == 'a' else 2}] ;\n").grammars[0].productions[0].rhs[0].expr,)))
    sup = Supervisor(from_strings([["a", "b"]]), "spec")
    parser = OnlineParser(compile_grammar(top, reg), supervisor=sup)
    assert parser.tick({"time": 0.0}, ["a"]) is not None
    assert parser.tick({"time": 0.01}, ["a"]) is None            # spec forbids a second a
    f = parser.fault
    assert f.kind == "supervisor" and f.token == "a" and "allows b" in f.message
    assert seen == [1.0]                                          # the refused symbol did nothing


def test_task_grammar_parses_exactly_the_automaton_language():
    dfa = from_strings([["a", "b"], ["a", "c", "a"]])
    expansion = dsl.loads("grammar g\n  <work> -> {step} ;\n").grammars[0]
    top = task_grammar(dfa, expansion, lambda s: NonterminalRef("work"))
    compiled = compile_grammar(top, {"step": lambda: None})

    def run(word):
        p = OnlineParser(compiled, trace=False)
        for k, s in enumerate(word):
            if p.tick({"time": k}, [s]) is None:
                return p.status
        p.finish()
        p.tick({"time": len(word)})
        return p.status

    assert run(["a", "b"]) == "accepted" and run(["a", "c", "a"]) == "accepted"
    assert run(["a", "a"]) == "fault" and run(["b"]) == "fault"
    assert run(["a"]) == "fault"                                   # the input ended too early


# ----------------------------------------------------------------------------------------------- laws

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from dsl.automata import accepts  # noqa: E402


@settings(max_examples=30, deadline=None)
@given(st.floats(0.001, 1.0), st.floats(0.05, 0.5), st.floats(0.1, 2.0))
def test_fig12_grammar_equals_the_closed_form_profile(distance, v_max, a_max):
    profile = Trapezoid.plan(distance, v_max, a_max)
    parser, times, outputs = run_profile(profile, profile.tn + 0.05)
    want_x, want_v = profile.sample(times)
    assert np.allclose([o["x_r"] for o in outputs], want_x, atol=1e-9)
    assert np.allclose(np.array([o["v_r"] for o in outputs], dtype=float), want_v, atol=1e-9)
    assert parser.status == "accepted"


words_st = st.lists(st.lists(st.sampled_from("abc"), min_size=1, max_size=4), min_size=1, max_size=4)


@settings(max_examples=40, deadline=None)
@given(words_st, st.lists(st.sampled_from("abc"), max_size=5))
def test_task_grammar_accepts_what_the_dfa_accepts(demos, word):
    dfa = from_strings(demos)
    expansion = dsl.loads("grammar g\n  <work> -> {step} ;\n").grammars[0]
    compiled = compile_grammar(task_grammar(dfa, expansion, lambda s: NonterminalRef("work")),
                               {"step": lambda: None})
    parser = OnlineParser(compiled, trace=False)
    for k, s in enumerate(word):
        if parser.tick({"time": float(k)}, [s]) is None:
            break
    else:
        parser.finish()
        parser.tick({"time": float(len(word))})
    assert (parser.status == "accepted") == accepts(dfa, word)
