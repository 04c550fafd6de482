"""The results file of a batch (`mgc.batch.ResultsLog`): a run killed at any byte loses at most the line being
written, and the next run appends after the last whole line."""
from __future__ import annotations

import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mgc.batch import ResultsLog, read_results
from dsl.core import MgError

results = st.lists(st.fixed_dictionaries({"outcome": st.sampled_from(["solved", "timeout"]),
                                          "message": st.text(max_size=12)}), min_size=1, max_size=4)


@settings(max_examples=25)
@given(results, st.data())
def test_a_kill_at_any_byte_loses_at_most_the_line_in_flight(lines, data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "results.jsonl"
        log = ResultsLog.open(path)
        for i, line in enumerate(lines):
            log.append(dict(line, problem=f"p{i}"))
        whole = path.read_bytes()
        cut = data.draw(st.integers(0, len(whole)), label="cut")
        path.write_bytes(whole[:cut])                       # the kill
        kept = whole[:cut].count(b"\n")                     # whole lines before the cut
        survivors = read_results(path)
        assert [r["problem"] for r in survivors] == [f"p{i}" for i in range(kept)]
        resumed = ResultsLog.open(path)
        assert set(resumed.done) == {f"p{i}" for i in range(kept)}
        resumed.append({"problem": "next", "outcome": "solved"})
        assert [r["problem"] for r in read_results(path)] == [f"p{i}" for i in range(kept)] + ["next"]
        assert all(json.loads(raw) for raw in path.read_bytes().split(b"\n")[:-1])
        assert path.read_bytes().isascii()


def test_a_damaged_line_that_is_not_the_last_is_refused_at_its_line(tmp_path):
    path = tmp_path / "results.jsonl"
    path.write_text('{"problem": "a"}\n[1, 2]\n{"problem": "b"}\n')
    with pytest.raises(MgError) as caught:
        read_results(path)
    d = caught.value.diagnostics[0]
    assert (d.code, d.span.file, d.span.line) == ("E313", str(path), 2)


def test_a_results_path_that_is_a_folder_is_refused(tmp_path):
    with pytest.raises(MgError) as caught:
        ResultsLog.open(tmp_path)
    assert caught.value.diagnostics[0].code == "E011"


def test_a_log_without_a_file_keeps_results_in_memory():
    log = ResultsLog.open(None)
    log.append({"problem": "a", "outcome": "solved"})
    assert list(log.done) == ["a"]
