"""Deep decompositions: a tail-recursive domain whose plan of 1,500 actions nests its tree 1,500 levels deep
(deeper than Python's recursion limit) is planned, verified, printed, written, read back and checked —
tampered too — through the command line."""
from __future__ import annotations

import json

import pytest

from mgc.cli import main
from mgc.output import PRETTY_DEPTH, json_nesting, json_text, read_json

STEPS = 1_500


@pytest.fixture(scope="module")
def deep_domain(tmp_path_factory):
    objects = ", ".join(f"a{i}" for i in range(STEPS + 1))
    links = ", ".join(f"next(a{i}, a{i + 1})" for i in range(STEPS))
    path = tmp_path_factory.mktemp("deep") / "deep.mg"
    path.write_text(f"""domain deep
types thing
objects {objects}: thing
predicates next(x: thing, y: thing)
init {links}
operator act(x: thing)
task walk(x: thing)
method step = walk(x) vars x: thing, y: thing pre next(x, y):
  s: act(x), r: walk(y)
  order s < r
method stop = walk(x) vars x: thing:
""", encoding="utf-8")
    return path


def test_deep_plan_round_trip(deep_domain, tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", str(deep_domain), "--task", "walk(a0)", "--format", "json", "-o", str(out)]) == 0
    printed = read_json(capsys.readouterr().out, "<stdout>")      # (json.loads would recurse too deep)
    written = read_json(out.read_text(encoding="utf-8"), str(out))
    assert json_text(printed) == json_text(written) and written["verified"] is True   # (== would recurse)
    assert [a["args"][0] for a in written["plan"]] == [f"a{i}" for i in range(STEPS)]
    # deep documents are written compactly (indentation would grow with the square of the depth)
    assert json_nesting(written) > PRETTY_DEPTH and "\n " not in out.read_text(encoding="utf-8")

    assert main(["plan", "--check", str(out), str(deep_domain), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"valid": True, "actions": STEPS, "problems": []}

    written["plan"][-1]["args"] = ["a0"]             # the last step claims another action
    bad = tmp_path / "bad.json"
    bad.write_text(json_text(written), encoding="utf-8")     # (json.dumps itself would recurse too deep)
    assert main(["plan", "--check", str(bad), str(deep_domain), "--format", "json"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert report["valid"] is False
    assert any(f"plan step {STEPS - 1} is act(a0)" in p["message"] for p in report["problems"])


def test_deep_plan_text_rendering(deep_domain, capsys):
    assert main(["plan", str(deep_domain), "--task", "walk(a0)"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == f"plan ({STEPS} actions, verified):"
    deepest = [l for l in lines if l.strip().startswith(f"[depth {STEPS}]")]
    assert [l.strip() for l in deepest] == [f"[depth {STEPS}] s: act(a{STEPS - 1})  [step {STEPS}]",
                                            f"[depth {STEPS}] r: walk(a{STEPS})  by stop"]
    assert max(len(l) - len(l.lstrip()) for l in lines) <= 2 * 41     # indentation stops growing


def test_json_deeper_than_the_bound_is_refused_not_a_crash():
    from dsl.core.diagnostics import MgError
    from mgc.output import MAX_JSON_DEPTH

    with pytest.raises(MgError) as read:
        read_json("[" * 60_000 + "]" * 60_000, "deep.json")
    assert read.value.diagnostics[0].code == "E304" and "deep" in read.value.diagnostics[0].message
    value: list = []
    inner = value
    for _ in range(MAX_JSON_DEPTH):
        inner.append([])
        inner = inner[0]
    with pytest.raises(MgError) as written:
        json_text(value)
    assert written.value.diagnostics[0].code == "E010"
