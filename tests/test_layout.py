"""The layout holds (DESIGN.md, "Rooms and front doors"): no forbidden arrow between packages, no import circle
(not even through an import inside a function), nothing imported across a subpackage boundary but the door's
public names, doors that hold only imports and describe every public name, long modules that say why — and
the rules catch each kind of violation the project once had (small trees built to break them)."""
from __future__ import annotations

import importlib
import textwrap
from pathlib import Path

import pytest

from layout_rules import PACKAGES, check, modules

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def findings():
    return check(ROOT)


@pytest.mark.parametrize("rule", ["forbidden", "circles", "private", "deep", "doors", "long"])
def test_the_project_keeps_the_rule(findings, rule):
    assert getattr(findings, rule) == []


def test_every_door_exports_what_it_lists():
    for name, path in modules(ROOT).items():
        if path.name != "__init__.py" or name.split(".")[0] == "grammars":
            continue
        module = importlib.import_module(name)
        for public in getattr(module, "__all__", ()):
            assert hasattr(module, public), f"{name}.__all__ lists {public}, which it does not define"


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    for package in PACKAGES:
        (tmp_path / package).mkdir(exist_ok=True)
        (tmp_path / package / "__init__.py").write_text('"""A package."""\n')
    for rel, text in files.items():
        path = tmp_path / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return tmp_path


def test_a_library_that_finds_the_shipped_data_is_a_forbidden_arrow(tmp_path):
    root = _tree(tmp_path, {"verify/placements.py": "def robot():\n    import grammars\n"})
    assert check(root).forbidden == ["verify/placements.py:2 verify.placements -> grammars"]


def test_an_import_inside_a_function_still_closes_a_circle(tmp_path):
    root = _tree(tmp_path, {"dsl/checker.py": "from dsl import checker_lang\n",
                            "dsl/checker_lang.py": "def f():\n    from dsl.checker import Scope\n"})
    assert check(root).circles == [["dsl.checker", "dsl.checker_lang"]]


def test_a_private_name_across_a_boundary(tmp_path):
    root = _tree(tmp_path, {"dsl/parser.py": "def _literals():\n    pass\n",
                            "mgc/lsp/__init__.py": '"""The server.\n\nPublic names:\n"""\n__all__ = []\n',
                            "mgc/lsp/complete.py": "from dsl.parser import _literals\n"})
    assert check(root).private == ["mgc/lsp/complete.py:1 mgc.lsp.complete imports dsl.parser._literals"]


def test_an_inner_module_across_a_boundary(tmp_path):
    root = _tree(tmp_path, {"dsl/htn/__init__.py": '"""HTN.\n\n- `plan`: plan\n"""\nfrom .ground import plan\n'
                                                   '__all__ = ["plan"]\n',
                            "dsl/htn/ground.py": "def apply_action():\n    pass\n\ndef plan():\n    pass\n",
                            "verify/htn.py": "from dsl.htn.ground import apply_action\nfrom dsl.htn import plan\n"})
    findings = check(root)
    assert findings.deep == ["verify/htn.py:1 verify.htn imports dsl.htn.ground (not the door dsl.htn)"]


def test_a_door_with_code_or_an_undescribed_name(tmp_path):
    root = _tree(tmp_path, {"dsl/hddl/__init__.py": '"""HDDL.\n\n- `read_hddl`: read\n"""\n'
                                                    '__all__ = ["read_hddl", "write_mg"]\n\ndef read_hddl():\n    pass\n'})
    doors = check(root).doors
    assert any("holds code" in d for d in doors) and any("write_mg has no line" in d for d in doors)


def test_a_long_module_says_why(tmp_path):
    body = "x = 1\n" * 601
    root = _tree(tmp_path, {"dsl/big.py": '"""Big."""\n' + body,
                            "dsl/fine.py": '"""Big, but one concern (long module: the grammar\'s rules).."""\n' + body})
    assert [f.split(":")[0] for f in check(root).long] == ["dsl/big.py"]
