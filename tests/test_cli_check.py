"""`mgc check`, `mgc compile` and `mgc demo` through the CLI: output shapes and exit codes (docs/cli.md)."""
from __future__ import annotations

import json
import re

import pytest

import grammars
from mgc.cli import main

BAD = "domain d\ntypes object\ninit far(x)\noperator A(o: object) pre , near(o)\n"


@pytest.fixture
def bad_file(tmp_path):
    path = tmp_path / "bad.mg"
    path.write_text(BAD, encoding="utf-8")
    return path


def test_check_clean_files_exit_0(capsys):
    files = [str(p) for p in grammars.shipped_grammars()]
    assert main(["check", *files]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out.strip() == f"{len(files)} files checked: no errors"


def test_check_text_diagnostics_gcc_style_with_caret(bad_file, capsys):
    assert main(["check", str(bad_file)]) == 1
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert lines[0] == f"{bad_file}:3:6: error[E102]: undefined predicate 'far'"
    assert lines[1] == "  init far(x)" and lines[2] == "       ^~~"
    assert re.search(rf"^{re.escape(str(bad_file))}:4:27: error\[E001\]: unexpected ','", err, re.M)
    assert out.strip() == "1 file checked: 2 errors"


def test_check_json_shape(bad_file, capsys, tmp_path):
    good = grammars.path("pick_up.mg")
    assert main(["check", "--format", "json", str(good), str(bad_file)]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert list(doc) == ["files"]
    assert [f["path"] for f in doc["files"]] == [str(good), str(bad_file)]
    assert doc["files"][0]["diagnostics"] == []
    first = doc["files"][1]["diagnostics"][0]
    assert list(first) == ["severity", "code", "message", "line", "column", "end_line", "end_column"]
    assert first == {"severity": "error", "code": "E102", "message": "undefined predicate 'far'", "line": 3,
                     "column": 6, "end_line": 3, "end_column": 9}


def test_check_json_columns_are_code_points(tmp_path, capsys):
    path = tmp_path / "u.mg"
    path.write_text('automaton a strings ["→→→", $]\n', encoding="utf-8")
    assert main(["check", "--format", "json", str(path)]) == 1
    d = json.loads(capsys.readouterr().out)["files"][0]["diagnostics"][0]
    assert (d["code"], d["line"], d["column"], d["end_column"]) == ("E002", 1, 29, 30)


def test_check_missing_file_is_a_located_error(tmp_path, capsys):
    missing = tmp_path / "missing.mg"
    assert main(["check", str(missing)]) == 1
    assert f"{missing}:1:1: error[E007]" in capsys.readouterr().err


def test_check_usage_error_exits_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["check"])
    assert info.value.code == 2
    with pytest.raises(SystemExit) as info:
        main(["check", "--format", "yaml", "x.mg"])
    assert info.value.code == 2


def test_compile_writes_json_atomically(tmp_path, capsys):
    out = tmp_path / "sub" / "pick_up.json"
    assert main(["compile", str(grammars.path("pick_up.mg")), "-o", str(out)]) == 0
    assert capsys.readouterr().out.startswith(f"wrote {out}: domain pick_up, 5 operators, 2 tasks, 3 methods")
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert doc["format"] == "mgc-domain/1" and doc["name"] == "pick_up"
    assert not [p for p in out.parent.iterdir() if p.name.endswith(".tmp")]


def test_compile_json_summary_and_stdout(tmp_path, capsys):
    out = tmp_path / "a.json"
    assert main(["compile", str(grammars.path("assembly.mg")), "-o", str(out), "--format", "json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["path"] == str(out) and summary["counts"]["automata"] == 3
    assert main(["compile", str(grammars.path("assembly.mg"))]) == 0
    assert json.loads(capsys.readouterr().out)["name"] == "assembly"


def test_compile_bad_file_exits_1_and_writes_nothing(bad_file, tmp_path, capsys):
    out = tmp_path / "out.json"
    assert main(["compile", str(bad_file), "-o", str(out)]) == 1
    assert "error[E102]" in capsys.readouterr().err and not out.exists()


def test_demo_checks_and_compiles_every_shipped_grammar(tmp_path):
    # the first stage of `mgc demo` (the whole demo is tests/test_demo.py)
    from mgc.demo import DemoContext, DemoOptions, stage_grammars
    from mgc.progress import Progress

    data = stage_grammars(DemoContext(DemoOptions(out=tmp_path), Progress(enabled=False)))
    assert data["failed"] == [] and data["files"] == len(grammars.shipped_grammars())
    for path in grammars.shipped_grammars():
        compiled = tmp_path / "grammars" / f"{path.stem}.json"
        assert json.loads(compiled.read_text(encoding="utf-8"))["source"] == str(path)
