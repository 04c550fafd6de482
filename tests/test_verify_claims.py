"""Every claim form of `mgc verify`, passing and failing (docs/language.md, "Verification claims").

The fixtures in tests/fixtures/verify/ come in pairs: in `*_pass.mg` every claim holds, in `*_fail.mg` every
claim fails, and both use every claim form of their family. Forms whose failing case the front end already
rejects (cyclic orders E110, ill-typed arguments E107) fail here on IR values built in Python.
"""
from __future__ import annotations

from pathlib import Path

import pytest

import dsl
from mgc import shipped
import verify
from dsl.core.diagnostics import MgError
from dsl.core.ir import (AutomatonDecl, Claim, Domain, GrammarDecl, Method, NonterminalRef, ObjectDecl, Operator,
                    Param, Production, Subtask, TaskDecl, Terminal, TypeDecl)
from verify import Status, VerifyOptions

FIXTURES = Path(__file__).parent / "fixtures" / "verify"

FORMS = {
    "automata": {"deterministic", "complete", "minimal", "trim", "deadlock_free", "empty", "nonempty", "finite",
                 "infinite", "within", "equivalent"},
    "grammars": {"productive", "reachable", "nullable", "nonempty", "ll1", "left_recursion_free", "unambiguous",
                 "within"},
    "htn": {"methods", "acyclic", "typed", "decomposable", "recognized", "box", "diamond"},
}
IR_ONLY_FAILURES = {"acyclic", "typed"}


def _claims(path: Path) -> list[verify.Result]:
    report = verify.run(dsl.load(str(path)), VerifyOptions(builtins=False))
    assert all(r.origin == "claim" for r in report.results)
    return list(report.results)


@pytest.mark.parametrize("family", sorted(FORMS))
def test_every_claim_in_the_pass_fixture_holds(family):
    results = _claims(FIXTURES / f"{family}_pass.mg")
    assert {r.claim.property for r in results} == FORMS[family]
    bad = [(r.claim_text, r.status.value, r.message) for r in results if r.status is not Status.PASS]
    assert bad == []


@pytest.mark.parametrize("family", sorted(FORMS))
def test_every_claim_in_the_fail_fixture_fails(family):
    results = _claims(FIXTURES / f"{family}_fail.mg")
    assert {r.claim.property for r in results} == FORMS[family] - IR_ONLY_FAILURES
    bad = [(r.claim_text, r.status.value, r.message) for r in results if r.status is not Status.FAIL]
    assert bad == []


def _by_claim(path: Path) -> dict[str, verify.Result]:
    return {r.claim_text: r for r in _claims(path)}


def test_automaton_counterexamples_are_shortest_and_exact():
    r = _by_claim(FIXTURES / "automata_fail.mg")
    assert r["any within fig8"].counterexample == ()  # ε ∈ L(any), ε ∉ L(fig8)
    assert r["fig8 complete"].counterexample == ("1.0-0→0.1-0",)
    assert r["stuck deadlock_free dfa"].counterexample == ("a",)
    assert r["fig8 empty"].counterexample == ("1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-1")
    assert "ε-move" in r["fig8 deterministic nfa"].message
    assert "the minimal DFA of its language has 1" in r["loop minimal dfa"].message
    assert "finite (2 string(s))" in r["fig8 infinite"].message


def test_grammar_failures_name_their_evidence():
    r = _by_claim(FIXTURES / "grammars_fail.mg")
    assert "S2 → else S | S2 → ε" in r["dangling ll1"].message
    amb = r["expr unambiguous up_to_5"]
    assert amb.counterexample == ("id", "plus", "id", "plus", "id") and len(amb.details["trees"]) == 2
    assert r["step within two_ticks"].counterexample == ("done",)
    assert "direct left recursion" in r["expr left_recursion_free"].message
    assert r["loop productive"].details["unproductive"] == ["b"]


def test_section_V_C_dynamic_logic_claims_print_the_breaking_plan():
    r = _by_claim(FIXTURES / "htn_fail.mg")
    box = r["[pick_up(block1)] on(block1, ground)"]
    assert box.counterexample == ("GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)",
                                  "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)")
    assert "on(block1, ground)" not in box.details["final_state"]
    assert r["pick_up recognized"].counterexample is not None


def test_shipped_seed_000_domain_claims_hold():
    report = verify.run(dsl.load("grammars/pick_up.mg"), VerifyOptions(builtins=False))
    assert report.results and all(r.status is Status.PASS for r in report.results)
    assert {r.claim.property for r in report.results} >= {"box", "diamond"}


# ----------------------------------------------------------------------------------------------- IR-only failures


def _htn_domain(order=(("a", "b"),), subtask_arg="o") -> Domain:
    return Domain(
        "ir", types=(TypeDecl("object"), TypeDecl("block", "object"), TypeDecl("location")),
        objects=(ObjectDecl("b1", "block"), ObjectDecl("floor", "location")),
        operators=(Operator("A", (Param("o", "object"),)), Operator("B", (Param("o", "block"),))),
        tasks=(TaskDecl("t", (Param("o", "block"),)),),
        methods=(Method("m", "t", ("o",), (Param("o", "block"), Param("l", "location")),
                        subtasks=(Subtask("a", "A", ("o",)), Subtask("b", "B", (subtask_arg,))), order=order),),
        claims=(Claim("t", "acyclic"), Claim("t", "typed")))


def test_acyclic_and_typed_pass_and_fail_on_ir_values():
    ok = {r.claim.property: r for r in verify.run(_htn_domain(), VerifyOptions(builtins=False)).results}
    assert ok["acyclic"].status is Status.PASS and ok["typed"].status is Status.PASS
    bad = verify.run(_htn_domain(order=(("a", "b"), ("b", "a")), subtask_arg="l"),
                     VerifyOptions(builtins=False)).results
    bad = {r.claim.property: r for r in bad}
    assert bad["acyclic"].status is Status.FAIL and bad["acyclic"].counterexample in (("a", "b", "a"),
                                                                                      ("b", "a", "b"))
    assert bad["typed"].status is Status.FAIL and "l is a location, but o must be a block" in bad["typed"].message


def test_front_end_rejects_what_acyclic_and_typed_would_catch():
    src = (FIXTURES / "htn_pass.mg").read_text(encoding="utf-8")
    cyclic = src.replace("order reach < close", "order reach < close, close < reach")
    with pytest.raises(MgError) as info:
        dsl.loads(cyclic, "cyclic.mg")
    assert any(d.code == "E110" for d in info.value.diagnostics)


# ----------------------------------------------------------------------------------------------- undecided and skipped


def _grammar_domain(*claims: Claim) -> Domain:
    expr = GrammarDecl("g", (
        Production("e", (), (NonterminalRef("e"), Terminal("plus"), NonterminalRef("e"))),
        Production("e", (), (Terminal("id"),)),
    ))
    return Domain("g", grammars=(expr,), automata=(AutomatonDecl("a", "regex", regex="x y*"),),
                  claims=tuple(claims))


def test_undecided_claims_are_errors_not_passes():
    report = verify.run(_grammar_domain(Claim("g", "unambiguous", "up to 30"), Claim("g", "unambiguous", "soon"),
                                        Claim("a", "trim", "weird"), Claim("a", "shiny"), Claim("zz", "ll1")),
                        VerifyOptions(builtins=False, ambiguity_limit=1))
    statuses = [r.status for r in report.results]
    assert statuses == [Status.ERROR] * 5
    assert "--ambiguity-limit" in report.results[0].message
    assert "bad bound" in report.results[1].message
    assert "unknown stage" in report.results[2].message
    assert "unknown property 'shiny'" in report.results[3].message
    assert "not a subject the verifier knows" in report.results[4].message
    assert report.exit_code == 1


def test_regex_specification_in_python_claims():
    report = verify.run(_grammar_domain(Claim("a", "within", "x (y | z)*"), Claim("a", "equivalent", "x y y*")),
                        VerifyOptions(builtins=False))
    within, equiv = report.results
    assert within.status is Status.PASS
    assert equiv.status is Status.FAIL and equiv.counterexample == ("x",)
    assert "accepted by a but not" in equiv.message


PLACEMENTS_UNAVAILABLE = "not evaluated: placements need the arm and the construction kit"


def test_without_the_arm_and_kit_the_placement_properties_are_not_evaluated():
    # verify is a library: the arm and the kit are passed in (`mgc verify` passes the shipped ones, so there the
    # same file passes: tests/test_verify_reach.py), and without them nothing is claimed either way
    domain = dsl.load(str(FIXTURES / "reach_pentagon_fail.mg"))
    report = verify.run(domain)
    placements = [r for r in report.results if r.rule.startswith("assembly.")]
    # the claim `shape collision_free` supersedes the built-in of the same rule (verify.run)
    assert {(r.rule, r.origin) for r in placements} == {("assembly.collision_free", "claim"),
                                                        ("assembly.reachable", "builtin")}
    for r in placements:
        assert r.status is Status.SKIPPED and r.message.startswith(PLACEMENTS_UNAVAILABLE), r
        assert "VerifyOptions(robot=…, kit=…)" in r.message
    assert report.exit_code == 0                               # not evaluated is neither a pass nor a failure
    assert verify.run(domain, VerifyOptions(strict=True)).exit_code == 1
    with_them = verify.run(domain, VerifyOptions(robot=shipped.robot(), kit=shipped.kit()))
    assert {r.status for r in with_them.results if r.rule.startswith("assembly.")} == {Status.FAIL}
    assert all(not r.message.startswith(PLACEMENTS_UNAVAILABLE) for r in with_them.results)


def test_a_robot_without_a_kit_is_not_enough_for_the_placement_properties():
    report = verify.run(dsl.load(str(FIXTURES / "reach_pentagon_fail.mg")), VerifyOptions(robot=shipped.robot()))
    assert {r.status for r in report.results if r.rule.startswith("assembly.")} == {Status.SKIPPED}


def test_builtin_properties_cover_every_declaration():
    report = verify.run(dsl.load(str(FIXTURES / "grammars_fail.mg")), VerifyOptions())
    builtins = [r for r in report.results if r.origin == "builtin"]
    rules = {(r.rule, r.subject) for r in builtins}
    claimed = {(r.rule, r.subject) for r in report.results if r.origin == "claim"}
    assert ("grammar.ll1", "dangling") in claimed - rules  # the claim supersedes the built-in it restates
    assert ("automaton.nonempty", "two_ticks") in rules
    failing = {(r.rule, r.subject) for r in builtins if r.status is Status.FAIL}
    assert ("grammar.productive", "never") in failing and ("grammar.ll1", "expr") in failing
    assert ("grammar.productive", "loop") in claimed - rules and ("grammar.reachable", "orphan") in claimed - rules
    assert ("grammar.ll1", "step") not in failing


def test_property_providers_are_an_extension_point():
    def evaluate(claim, ctx):
        if claim.property != "collision_free":
            return None
        return verify.Result("placement.collision_free", claim.subject, Status.PASS, "no contact", claim.span, claim)

    extra = verify.PropertyProvider("placements", (verify.Rule("placement.collision_free", "no collisions"),),
                                    evaluate)
    domain = _grammar_domain(Claim("g", "collision_free"))
    report = verify.run(domain, VerifyOptions(builtins=False), providers=(extra,) + verify.DEFAULT_PROVIDERS)
    assert report.results[0].status is Status.PASS
    assert any(r.id == "placement.collision_free" for r in report.rules)


def test_a_grammar_is_no_regular_specification():
    g = GrammarDecl("g", (Production("s", (), (Terminal("x"),)),))
    d = Domain("d", grammars=(g,), claims=(Claim("g", "within", "g"),))
    (r,) = verify.run(d, VerifyOptions(builtins=False)).results
    assert r.status is Status.ERROR and "must be regular" in r.message


def test_formulas_must_name_declared_predicates():
    domain = dsl.load(str(FIXTURES / "htn_pass.mg"))
    bad = Domain(**{**{f: getattr(domain, f) for f in domain.__dataclass_fields__},
                    "claims": (Claim("pick_up(block1)", "box", "levitating(block1)"),)})
    (r,) = verify.run(bad, VerifyOptions(builtins=False)).results
    assert r.status is Status.ERROR and "levitating is not a declared predicate" in r.message


def test_section_VI_shipped_assembly_claims():
    report = verify.run(dsl.load("grammars/assembly.mg"), shipped.verify_options(builtins=False))
    by = {r.claim_text: r for r in report.results}
    assert by["trapezoid ll1"].status is Status.PASS and by["pick_place ll1"].status is Status.PASS
    assert by["fig8 within first_and_last"].status is Status.PASS
    # the learned automaton needs the demonstration reader: pass when it is there, never a silent pass otherwise
    learned = by["fig8 equivalent fig8_learned"]
    assert learned.status in (Status.PASS, Status.SKIPPED)


# ----------------------------------------------------------------------------------------------- laws

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def _regexes():
    leaf = st.sampled_from(["a", "b", "eps"])
    return st.recursive(leaf, lambda r: st.one_of(
        st.tuples(r, r).map(lambda p: f"({p[0]} {p[1]})"),
        st.tuples(r, r).map(lambda p: f"({p[0]} | {p[1]})"),
        r.map(lambda x: f"({x})*")), max_leaves=5)


@settings(max_examples=40, deadline=None)
@given(_regexes(), _regexes())
def test_within_and_equivalent_claims_agree_with_enumeration(left, right):
    import itertools

    from dsl.automata import accepts, parse_regex, thompson

    d = Domain("law", automata=(AutomatonDecl("l", "regex", regex=left), AutomatonDecl("r", "regex", regex=right)),
               claims=(Claim("l", "within", "r"), Claim("l", "equivalent", "r")))
    within, equiv = verify.run(d, VerifyOptions(builtins=False)).results
    nl, nr = thompson(parse_regex(left)), thompson(parse_regex(right))
    words = [w for n in range(7) for w in itertools.product("ab", repeat=n)]
    outside = [w for w in words if accepts(nl, w) and not accepts(nr, w)]
    differ = [w for w in words if accepts(nl, w) != accepts(nr, w)]
    assert (within.status is Status.PASS) == (not outside)
    assert (equiv.status is Status.PASS) == (not differ)
    if outside:
        assert within.counterexample == outside[0] or len(within.counterexample) == len(outside[0])
    if differ:
        assert len(equiv.counterexample) == len(differ[0])
