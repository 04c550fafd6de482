"""The shipped grammars: they check clean and hold the seeds' worked examples; compile round-trips; wheel."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import dsl
import grammars
from dsl.core.lam import alpha_equal, beta_normal
from dsl.frontend.parser import parse_regex, parse_term
from dsl.compiled.serialize import domain_to_json
from mgc.cli import main

ROOT = Path(__file__).resolve().parents[1]

FIG8 = [
    ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-1", "1.2-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1"],
    ["1.0-0→0.0-0", "1.1-0→0.0-1", "1.2-0→0.1-0", "1.0-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1"],
    ["1.0-0→0.0-0", "1.1-0→0.0-1", "1.0-0→0.1-0", "1.1-0→0.2-0", "1.2-0→0.1-1", "1.2-0→0.2-1"],
]


@pytest.fixture(scope="module")
def pick_up():
    return dsl.load(grammars.path("pick_up.mg"))


@pytest.fixture(scope="module")
def assembly():
    return dsl.load(grammars.path("assembly.mg"))


def test_every_shipped_grammar_checks_without_any_diagnostic():
    files = grammars.shipped_grammars()
    assert {p.name for p in files} >= {"pick_up.mg", "assembly.mg"}
    for path in files:
        domain, found = dsl.check_file(path)
        assert found == [] and domain is not None, (path, [str(d) for d in found])


def test_section_III_A_primitive_and_compound_tasks(pick_up):
    ops = {o.name for o in pick_up.operators}
    assert ops == {"GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"}
    assert {t.name for t in pick_up.tasks} == {"pick_up", "grasp"} and not ops & {"pick_up", "grasp"}
    assert pick_up.object_map["block1"].type == "block" and pick_up.is_subtype("block", "object")
    assert pick_up.object_map["ground"].type == "location"


def test_section_V_B_methods_and_partial_orders(pick_up):
    by_name = {m.name: m for m in pick_up.methods}
    m = by_name["m_pickup"]
    assert {s.label: s.task for s in m.subtasks} == {"move_to": "GO_TO", "search": "SEARCH", "grasp": "grasp",
                                                     "lift_up": "MOVE_HAND_UP"}
    assert set(m.order) == {("move_to", "grasp"), ("search", "grasp"), ("grasp", "lift_up")}
    g = by_name["m_grasp"]
    assert [s.task for s in g.subtasks] == ["MOVE_HAND_TO", "CLOSE_FINGERS"]
    assert g.order == (("reach_out", "close_fingers"),)
    near = by_name["m_pickup_near"]  # "move to near the block (if necessary)"
    assert near.task == "pick_up" and [str(a) for a in near.pre] == ["near(o)"]
    assert "GO_TO" not in {s.task for s in near.subtasks}
    assert len(pick_up.methods_by_task["pick_up"]) == 2


def test_section_V_B_operators_chain_in_the_seed_plan_order(pick_up):
    """GO_TO;SEARCH;MOVE_HAND_TO;CLOSE_FINGERS;MOVE_HAND_UP is executable from init (STRIPS replay)."""
    state = {(a.predicate, a.args) for a in pick_up.init}
    for name in ["GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"]:
        op = pick_up.operator_map[name]
        bind = {op.params[0].name: "block1"}
        ground = lambda a: (a.predicate, tuple(bind.get(x, x) for x in a.args))  # noqa: E731
        assert all((ground(a) in state) != a.negated for a in op.pre), name
        state = (state - {ground(a) for a in op.delete}) | {ground(a) for a in op.add}
    assert ("lifted", ("block1",)) in state and ("on", ("block1", "ground")) not in state


def test_table_I_lexicon_semantics(pick_up):
    lex = {e.text: e for e in pick_up.lexicon}
    for phrase, term in [("move to", r"\x. GO_TO(x)"), ("search", r"\x. SEARCH(x)"),
                         ("reach out", r"\x. MOVE_HAND_TO(x)"), ("lift up", r"\x. MOVE_HAND_UP(x)"),
                         ("pick up", r"\x. pick_up(x)"), ("then", r"\b a. seq(a, b)")]:
        assert alpha_equal(lex[phrase].semantics, parse_term(term)), phrase
    assert str(lex["the block"].category) == "S\\(S/NP)"
    assert alpha_equal(beta_normal(lex["the block"].semantics), parse_term(r"\x. x @ the(block)"))


@pytest.mark.parametrize("sentence", [
    "robot pick up the wooden block from the ground",
    "move to the block then search the block then grasp the block then lift up the block",
    "move to the block then search the block then reach out to the block then close fingers "
    "then lift up the block",
])
def test_section_III_A_phrasings_are_covered_by_the_lexicon(pick_up, sentence):
    phrases = sorted((e.phrase for e in pick_up.lexicon), key=len, reverse=True)
    words = sentence.split()
    i = 0
    while i < len(words):
        match = next((p for p in phrases if tuple(words[i:i + len(p)]) == p), None)
        assert match is not None, f"no lexicon entry starts at {words[i]!r}"
        i += len(match)


def test_section_V_A_recognition_lexicon(pick_up):
    rec = pick_up.recognition
    cats = {e.action: str(e.category) for e in rec.entries}
    assert cats == {"GO_TO": "MoveTo(o)", "SEARCH": "Search(o)",
                    "MOVE_HAND_TO": "PreGrasp(o)\\{MoveTo(o), Search(o)}",
                    "CLOSE_FINGERS": "Grasp(o)\\PreGrasp(o)", "MOVE_HAND_UP": "PickUp(o)\\Grasp(o)"}
    assert rec.goals == ("PickUp",) and not rec.derived
    assert all(e.params[0].type == "object" for e in rec.entries)


def test_section_V_D_affordances(pick_up):
    assert [(a.type, a.actions) for a in pick_up.affordances] == [
        ("block", ("MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"))]
    assert pick_up.affords("block", "CLOSE_FINGERS") and not pick_up.affords("location", "CLOSE_FINGERS")


def test_fig8_strings_inline_and_in_the_demonstration_file(assembly):
    auto = assembly.automaton_map
    assert [list(s) for s in auto["fig8"].strings] == FIG8
    path = Path(auto["fig8_learned"].path)
    assert path.is_file() and path.parent.name == "demos"  # resolved against the .mg file's folder
    lines = [re.findall(r'"([^"]*)"', line) for line in path.read_text(encoding="utf-8").splitlines()]
    assert lines == FIG8
    regex = parse_regex(auto["first_and_last"].regex)
    assert regex.items[0].symbol == "1.0-0→0.0-0" and regex.items[-1].symbol == "1.2-0→0.2-1"


def test_fig12_trapezoid_uses_the_corrected_acceleration_terms(assembly):
    from dsl.cfg.grammar import expr_text
    g = assembly.grammar_map["trapezoid"]
    assert [p.lhs for p in g.productions] == ["T1", "T2", "T3", "T4"] and g.start == "T1"
    rules = {p.lhs: {i.target: expr_text(i.value) for s in p.rhs if hasattr(s, "items") for i in s.items}
             for p in g.productions}
    assert "a_m" in rules["T1"]["x_r"] and "v_m" not in rules["T1"]["x_r"]
    assert rules["T1"]["v_r"].replace(" ", "") == "a_m*t"
    assert rules["T4"] == {"x_r": "x_n", "v_r": "0"}


def test_fig13_pick_and_place_grammar(assembly):
    g = assembly.grammar_map["pick_place"]
    heads = {p.lhs: p.params for p in g.productions}
    assert g.start == "connect" and heads["connect"] == ("o_i", "c_j", "o_k", "c_l")
    assert {"P", "pick", "place", "move", "grasp", "ungrasp"} <= set(heads)
    connect = [p for p in g.productions if p.lhs == "connect"]
    assert len(connect) >= 2 and connect[0].rhs[-1].name == "connect"  # the recursive alternative first
    from dsl.cfg.grammar import expr_text
    assert expr_text(connect[0].rhs[0].expr) == "not placed(o_i)"  # [¬placed(o_i)] as in Fig. 13
    assert {c.property for c in assembly.claims} == {"within", "equivalent", "ll1"}


def test_compile_json_round_trips(tmp_path, pick_up):
    out = tmp_path / "pick_up.json"
    assert main(["compile", str(grammars.path("pick_up.mg")), "-o", str(out)]) == 0
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert doc == domain_to_json(pick_up)
    assert [o["name"] for o in doc["operators"]] == [o.name for o in pick_up.operators]
    assert doc["operators"][0]["pre"] == [{"predicate": "near", "args": ["o"], "negated": True}]
    assert {m["name"]: [tuple(p) for p in m["order"]] for m in doc["methods"]} == {
        m.name: list(m.order) for m in pick_up.methods}
    for entry, lex in zip(doc["lexicon"], pick_up.lexicon):
        assert entry["phrase"] == lex.text and entry["category"] == str(lex.category)
        assert alpha_equal(parse_term(entry["semantics"]), beta_normal(lex.semantics))
    assert doc["recognition"]["goals"] == ["PickUp"]


def test_compile_assembly_json(tmp_path, assembly):
    out = tmp_path / "a.json"
    assert main(["compile", str(grammars.path("assembly.mg")), "-o", str(out)]) == 0
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert doc["automata"][0]["strings"] == FIG8
    t1 = doc["grammars"][0]["productions"][0]
    assert [s["kind"] for s in t1["rhs"]] == ["guard", "action", "nonterminal"]
    assert t1["rhs"][0]["text"] == "t >= t0"


@pytest.mark.slow
def test_wheel_contains_the_shipped_grammars(tmp_path):
    """`pip wheel --no-deps` (isolated build: pip fetches the build backend from the package index)."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    for pkg in ("dsl", "verify", "kinematics", "vision", "mgc", "grammars"):
        shutil.copytree(ROOT / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    run = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
                          "-w", str(tmp_path / "dist"), str(src)], capture_output=True, text=True, timeout=240)
    if run.returncode != 0:
        pytest.skip(f"wheel build tooling unavailable here (offline?): {run.stderr.strip()[-300:]}")
    wheel_file = next((tmp_path / "dist").glob("motion_grammar-*.whl"))
    names = set(zipfile.ZipFile(wheel_file).namelist())
    assert {"grammars/pick_up.mg", "grammars/assembly.mg", "grammars/demos/fig8.txt", "dsl/frontend/mg.lark"} <= names
