"""The VS Code package (editors/vscode): language registration, configuration, TextMate grammar and its
syntax tests (run with `vscode-tmgrammar-test`, the package's devDependency, when node and npm exist)."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from dsl.frontend.parser import DECLARATION_KEYWORDS

VSCODE = Path(__file__).parent.parent / "editors" / "vscode"
NPM_INSTALL_SECONDS = 240


def load(name: str) -> dict:
    return json.loads((VSCODE / name).read_text(encoding="utf-8"))


def test_package_registers_the_mg_language_and_starts_mgc_lsp():
    pkg = load("package.json")
    (lang,) = pkg["contributes"]["languages"]
    assert lang["id"] == "mg" and lang["extensions"] == [".mg"]
    assert (VSCODE / lang["configuration"]).is_file()
    (gram,) = pkg["contributes"]["grammars"]
    assert gram["language"] == "mg" and gram["scopeName"] == "source.mg" and (VSCODE / gram["path"]).is_file()
    assert "vscode-tmgrammar-test" in pkg["devDependencies"]
    assert pkg["contributes"]["configuration"]["properties"]["mg.server.command"]["default"] == ["mgc", "lsp"]
    client = (VSCODE / pkg["main"]).read_text(encoding="utf-8")
    assert "LanguageClient" in client and '["mgc", "lsp"]' in client and '"server.command"' in client


def test_language_configuration():
    conf = load("language-configuration.json")
    assert conf["comments"]["lineComment"] == "#"
    assert ["(", ")"] in conf["brackets"] and ["{", "}"] in conf["brackets"]
    assert {p["open"] for p in conf["autoClosingPairs"]} == {"(", "[", "{", '"'}


def _scopes(node) -> list[str]:
    if isinstance(node, dict):
        out = [node["name"]] if isinstance(node.get("name"), str) and "patterns" not in node or \
            isinstance(node.get("name"), str) and "match" in node else []
        if "begin" in node and isinstance(node.get("name"), str):
            out = [node["name"]]
        for key, value in node.items():
            if key != "name":
                out += _scopes(value)
        return out
    if isinstance(node, list):
        return [s for v in node for s in _scopes(v)]
    return []


def test_every_textmate_scope_ends_with_mg():
    grammar = load("syntaxes/mg.tmLanguage.json")
    scopes = _scopes(grammar["repository"])
    assert len(scopes) > 20
    assert all(s.endswith(".mg") for s in scopes), [s for s in scopes if not s.endswith(".mg")]


def test_syntax_tests_cover_every_declaration_keyword():
    text = (VSCODE / "tests" / "syntax" / "constructs.mg").read_text(encoding="utf-8")
    code = [line for line in text.split("\n") if not line.startswith("#")]
    for keyword in DECLARATION_KEYWORDS + ("pre", "add", "del", "vars", "order", "goals", "strings", "learned",
                                           "regex", "eps", "->", ":=", "λ"):
        word = rf"(?<![A-Za-z_]){re.escape(keyword)}(?![A-Za-z_])" if keyword.isascii() and keyword.isalpha() \
            else re.escape(keyword)
        assert any(re.search(word, line) for line in code), keyword


def test_textmate_syntax_tests_pass():
    npm, npx = shutil.which("npm"), shutil.which("npx")
    if not npm or not npx:
        pytest.skip("node/npm not installed: the TextMate syntax tests need vscode-tmgrammar-test")
    if not (VSCODE / "node_modules" / "vscode-tmgrammar-test").is_dir():
        try:
            done = subprocess.run([npm, "install", "--no-audit", "--no-fund"], cwd=VSCODE, capture_output=True,
                                  text=True, timeout=NPM_INSTALL_SECONDS)
        except subprocess.TimeoutExpired:
            pytest.skip("npm install of editors/vscode timed out (no package registry?)")
        if done.returncode != 0:
            pytest.skip(f"npm install of editors/vscode failed (no package registry?): {done.stderr[-300:]}")
    run = subprocess.run([npm, "run", "--silent", "test:grammar"], cwd=VSCODE, capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "constructs.mg run successfuly" in run.stdout or "successful" in run.stdout


def packaged_files() -> list[str]:
    """The files `vsce package` would ship: everything but node_modules (its production dependencies are
    bundled by vsce itself) less the patterns of .vscodeignore."""
    import fnmatch

    ignore = [line.strip() for line in (VSCODE / ".vscodeignore").read_text("utf-8").splitlines()
              if line.strip() and not line.startswith("#")]
    out = []
    for path in sorted(VSCODE.rglob("*")):
        rel = path.relative_to(VSCODE).as_posix()
        if path.is_dir() or rel.startswith("node_modules/") or rel == ".vscodeignore":
            continue
        if any(fnmatch.fnmatch(rel, pat) or fnmatch.fnmatch(rel, pat.replace("**/", "")) for pat in ignore):
            continue
        out.append(rel)
    return out


def test_the_package_ships_a_license_and_not_its_tests():
    files = packaged_files()
    assert "LICENSE" in files and "BSD 3-Clause" in (VSCODE / "LICENSE").read_text("utf-8")
    assert load("package.json")["license"] == "BSD-3-Clause"
    assert {"package.json", "extension.js", "language-configuration.json", "syntaxes/mg.tmLanguage.json"} <= set(files)
    assert not [f for f in files if f.startswith("tests/")] and ".npmrc" not in files


def test_eps_is_the_empty_word_in_a_regex_and_a_name_elsewhere():
    grammar = load("syntaxes/mg.tmLanguage.json")
    regex = grammar["repository"]["regex-clause"]
    assert re.match(regex["begin"], "regex")
    empty = next(p for p in regex["patterns"] if p.get("name") == "constant.language.empty.mg")
    assert re.search(empty["match"], '("a" | b)* eps') and re.search(empty["match"], "∅")
    assert not any(re.search(p.get("match", "^$"), "eps") for p in grammar["repository"]["constant"]["patterns"])
