"""Bad input never crashes `mgc check`: random bytes and mutated copies of the shipped grammars exit 0 or 1,
print no traceback, and every error is located inside the file (issue: "Bad input")."""
from __future__ import annotations

import re

from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import dsl
import grammars
from dsl.frontend import normalize_line_ends
from dsl.frontend.parser import DECLARATION_KEYWORDS, split_declarations
from mgc.cli import main

SHIPPED = [p.read_bytes() for p in grammars.shipped_grammars()]
LOCATED = re.compile(r"^.+:\d+:\d+: (error|warning)\[[EW]\d{3}\]: .+$", re.M)
FUZZ = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                         HealthCheck.too_slow])

PIECES = [b"(", b")", b"[", b"]", b"{", b"}", b"\\", b"\xce\xbb", b"\xe2\x86\x92", b'"', b"#", b"\n", b";",
          b"lexicon", b"method", b"check", b"grammar", b"<", b">", b"->", b":=", b"\xff", b"\x00", b" not ",
          b"@", b"|", b"*" * 3, b"(" * 120, b"f(" * 80]


@st.composite
def mutated(draw):
    data = bytearray(draw(st.sampled_from(SHIPPED)))
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(data)))
        action = draw(st.sampled_from(["delete", "insert", "replace", "truncate", "duplicate"]))
        if action == "delete":
            del data[i:i + draw(st.integers(1, 40))]
        elif action == "insert":
            data[i:i] = draw(st.sampled_from(PIECES) | st.binary(max_size=8))
        elif action == "replace" and i < len(data):
            data[i] = draw(st.integers(0, 255))
        elif action == "truncate":
            del data[i:]
        else:
            data[i:i] = data[max(0, i - 200):i]
    return bytes(data)


def _check_cli(tmp_path, capsys, data: bytes) -> None:
    path = tmp_path / "fuzz.mg"
    path.write_bytes(data)
    code = main(["check", str(path)])
    out, err = capsys.readouterr()
    assert code in (0, 1)
    assert "Traceback" not in out + err
    if code == 1:
        assert LOCATED.search(err), err[:500]


def _check_locations(data: bytes) -> None:
    domain, found = dsl.check_source(data, "fuzz.mg")
    errors = [d for d in found if d.severity.value == "error"]
    assert (domain is None) == bool(errors)
    try:
        lines = normalize_line_ends(data.decode("utf-8-sig")).split("\n")  # a lone CR ends a line too
    except UnicodeDecodeError:
        assert [d.code for d in found] == ["E006"]
        return
    for d in found:
        assert 1 <= d.span.line <= len(lines), d
        assert 1 <= d.span.column <= len(lines[d.span.line - 1]) + 1, d


@FUZZ
@given(data=st.binary(max_size=3000))
def test_random_bytes(tmp_path, capsys, data):
    _check_cli(tmp_path, capsys, data)
    _check_locations(data)


@FUZZ
@given(data=mutated())
def test_mutated_shipped_grammars(tmp_path, capsys, data):
    _check_cli(tmp_path, capsys, data)
    _check_locations(data)


TOKENS = list("ab(){}[]<>\\/.,;:=@|*+?-\"# \n") + ["λ", "→", "not", "and", "x", "lexicon", "grammar", "method"]


@FUZZ
@given(text=st.lists(st.sampled_from(TOKENS), max_size=300).map("".join))
def test_random_token_soup(tmp_path, capsys, text):
    data = text.encode("utf-8")
    _check_cli(tmp_path, capsys, data)
    _check_locations(data)


def test_large_and_deep_inputs_stay_fast_and_located(tmp_path, capsys):
    for data in (b"x" * 10_000_000,                        # 10 MB, one token
                 b"check " * 200_000,                       # a million errors: capped (E008)
                 b'lexicon "a" : S := ' + b"f(" * 100_000,  # deep and truncated
                 b"grammar g <A> -> [" + b"(" * 50_000 + b"x" + b")" * 50_000 + b"] ;"):
        _check_cli(tmp_path, capsys, data)


SYNTAX = {"E001", "E002", "E003", "E004", "E005"}
PREFIX = grammars.path("pick_up.mg").read_text(encoding="utf-8")


@FUZZ
@given(data=mutated())
@example(data=b"lexiconlexicon")  # once read as a lexicon block holding 'lexicon'
def test_syntax_errors_are_local_to_their_declaration(data):
    """Error recovery: a file's syntax errors do not change when other, valid declarations precede it."""
    text = data.decode("utf-8", errors="replace")
    starts = [s for s in split_declarations(text) if text.startswith(DECLARATION_KEYWORDS, s)]
    assume(starts)
    text = text[starts[0]:]  # from its first declaration on, so that nothing joins the prefix's last one
    alone = [(d.code, d.span.line, d.span.column) for d in dsl.check_source(text, "f.mg")[1]
             if d.code in SYNTAX]
    shift = PREFIX.count("\n") + 1
    joined = [(d.code, d.span.line - shift, d.span.column)
              for d in dsl.check_source(PREFIX + "\n" + text, "f.mg")[1] if d.code in SYNTAX]
    assume(len(alone) < 150)  # far from the diagnostics cap
    assert joined == alone
