"""Reading demonstrations: Fig. 8's format, bare tokens, JSON, and located errors."""
from __future__ import annotations

import json

import pytest

from dsl.core.diagnostics import MgError
from dsl.learn import parse_demonstrations, read_demonstrations, read_sample
from grammars import __file__ as grammars_init
from pathlib import Path

FIG8_FILE = Path(grammars_init).parent / "demos" / "fig8.txt"


def test_section_IV_D_fig8_file_reads_as_three_strings_of_six_symbols():
    words = read_demonstrations(FIG8_FILE)
    assert len(words) == 3 and all(len(w) == 6 for w in words)
    assert words[0][0] == "1.0-0→0.0-0" and words[2][4] == "1.2-0→0.1-1"


def test_bare_and_quoted_tokens_comments_and_the_empty_demonstration():
    text = '# a comment\n\na b  c\n"x y" z\n  -\n"-"\n"say \\"hi\\""\n'
    sample = parse_demonstrations(text, "d.txt")
    assert sample.positive == (("a", "b", "c"), ("x y", "z"), (), ("-",), ('say "hi"',))
    assert [s.line for s in sample.positive_spans] == [3, 4, 5, 6, 7]


def test_json_list_and_object(tmp_path):
    path = tmp_path / "d.json"
    path.write_text(json.dumps({"positive": [["a", "b"], []], "negative": [["b"]]}), encoding="utf-8")
    sample = read_sample(path)
    assert sample.positive == (("a", "b"), ()) and sample.negative == (("b",),)
    assert parse_demonstrations('[["1.0-0→0.0-0"]]').positive == (("1.0-0→0.0-0",),)


@pytest.mark.parametrize("text, line, column, code", [
    ('a b\n"x" "open\n', 2, 5, "E541"),
    ('a\n  "x"y\n', 2, 6, "E542"),
    ('[["a"], [1]]', 1, 1, "E544"),
    ('{"positive": [["a"]], "bogus": []}', 1, 1, "E544"),
    ('[["a"],\n  ["b"', 2, 7, "E543"),
])
def test_bad_demonstrations_are_located(text, line, column, code):
    with pytest.raises(MgError) as info:
        parse_demonstrations(text, "bad.txt")
    d = info.value.diagnostics[0]
    assert (d.span.file, d.span.line, d.span.column, d.code) == ("bad.txt", line, column, code)


def test_every_bad_line_is_reported(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text('"a\nok line\n"b\n', encoding="utf-8")
    with pytest.raises(MgError) as info:
        read_sample(path)
    assert [d.span.line for d in info.value.diagnostics] == [1, 3]


def test_missing_file_is_an_error_not_a_traceback(tmp_path):
    with pytest.raises(MgError) as info:
        read_sample(tmp_path / "nope.txt")
    assert info.value.diagnostics[0].code == "E540"
