"""The `.mg` constructs HDDL needs: forall effects, (in)equality constraints, narrowed method variables and
the initial task network (``init tasks``) — checked by `mgc check`, honoured by the planner and the checker."""
from __future__ import annotations

import dsl
from dsl.core.diagnostics import MgError
from dsl.htn import plan
from dsl.htn.checker import check_plan

import pytest
from tests.htn_domains import HDDL_CONSTRUCTS as LANG


def load(tmp_path, text: str, name: str = "lang.mg"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return dsl.load(str(path))


def test_constructs_reach_the_ir(tmp_path):
    domain = load(tmp_path, LANG)
    move = domain.operator_map["MOVE"]
    assert [str(c) for c in move.constraints] == ["f != g"]
    assert [(e.delete, e.atom.predicate, [p.type for p in e.params]) for e in move.forall] == [(True, "seen", ["loc"])]
    parcel = next(m for m in domain.methods if m.name == "go_parcel")
    assert dict((p.name, p.type) for p in parcel.params)["x"] == "parcel"      # narrowed task argument
    assert [str(c) for c in parcel.constraints] == ["x == q"]
    assert domain.network.labels == ("t1", "t2") and domain.network.order == {("t1", "t2")}


def test_planner_honours_forall_and_constraints(tmp_path):
    domain = load(tmp_path, LANG)
    found = plan(domain, domain.network)
    assert found.verified
    assert [str(a) for a in found.actions] == ["MOVE(p, a, b)", "MARK(p)", "MOVE(q, a, c)", "MARK(q)"]
    document = found.to_json()
    assert check_plan(domain, document) == []


def test_checker_rejects_a_broken_constraint_and_a_forall_that_did_not_happen(tmp_path):
    domain = load(tmp_path, LANG)
    document = plan(domain, domain.network).to_json()
    bad = dict(document, plan=[{"action": "MOVE", "args": ["p", "a", "a"]}] + document["plan"][1:])
    assert any("constraint a != a" in str(p) for p in check_plan(domain, bad))
    # the forall delete of MOVE removes seen(a): a plan that needs it afterwards is rejected
    text = LANG.replace("operator MARK(x: pkg) pre moved(x)", "operator MARK(x: pkg) pre moved(x), seen(a)")
    strict = load(tmp_path, text, "strict.mg")
    with pytest.raises(MgError):
        plan(strict, strict.network)
    problems = check_plan(strict, document)
    assert any("seen(a)" in str(p) for p in problems)


def test_method_constraint_is_checked_on_the_tree(tmp_path):
    domain = load(tmp_path, LANG.replace("x == q", "x != q"))
    # go(q, c) may now only use go_there; the tree says so and the checker agrees
    found = plan(domain, domain.network)
    assert [n.method for n in found.tree] == ["go_there", "go_there"]
    document = found.to_json()
    document["tree"][1]["method"] = "go_parcel"
    document["tree"][1]["children"] = document["tree"][1]["children"][:1]
    assert any("constraint q != q" in str(p) for p in check_plan(domain, document))


@pytest.mark.parametrize("extra, code, needle", [
    ("operator X(o: pkg) pre o != zz\n", "E104", "constraint side 'zz'"),
    ("operator Y(o: pkg) del forall (o: loc) seen(o)\n", "E105", "forall variable 'o' shadows"),
    ("operator Z(o: pkg) add forall (l: loc) at(o, o)\n", "E107", "'o' has type pkg"),
    ("init tasks t1: go(p, b), t1: go(q, a)\n", "E117", "duplicate task label 't1'"),
    ("init tasks u: go(p, nowhere)\n", "E104", "'nowhere'"),
    ("init tasks u: go(p, b), v: go(q, a) order u < v, v < u\n", "E110", "ordering cycle"),
])
def test_check_reports_bad_constructs(tmp_path, extra, code, needle):
    base = LANG if not extra.startswith("init tasks") else LANG[:LANG.index("init tasks")]
    path = tmp_path / "bad.mg"
    path.write_text(base + extra, encoding="utf-8")
    with pytest.raises(MgError) as info:
        dsl.load(str(path))
    found = [(d.code, d.message, d.span.line) for d in info.value.diagnostics]
    assert any(c == code and needle in m and line == base.count("\n") + 1 for c, m, line in found), found


def test_compile_json_carries_the_constructs(tmp_path, capsys):
    import json

    from mgc.cli import main

    src = tmp_path / "lang.mg"
    src.write_text(LANG, encoding="utf-8")
    out = tmp_path / "lang.json"
    assert main(["compile", str(src), "-o", str(out)]) == 0
    doc = json.loads(out.read_text(encoding="utf-8"))
    move = next(o for o in doc["operators"] if o["name"] == "MOVE")
    assert move["constraints"] == [["f", "!=", "g"]]
    assert move["forall"][0]["delete"] and move["forall"][0]["atom"]["predicate"] == "seen"
    parcel = next(m for m in doc["methods"] if m["name"] == "go_parcel")
    assert parcel["constraints"] == [["x", "==", "q"]]
    assert doc["network"]["order"] == [["t1", "t2"]]
