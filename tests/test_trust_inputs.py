"""Issue 21's remaining cases, each through the CLI and the library: a plan file of any JSON shape or encoding
for ``mgc plan --check``, a misspelled ``--task`` located at the command line with a did-you-mean, regular
expressions nested past the front end's cap from Python, ``mgc export-hddl --task``, progress drawn only on
a terminal and never with ``--format json``, and a language-server message that is not JSON logged in one line."""
from __future__ import annotations

import io
import json
from contextlib import redirect_stderr, redirect_stdout

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import dsl
import grammars
from dsl.htn import check_plan, plan, task_network, parse_task
from mgc.cli import main

PICK_UP = str(grammars.path("pick_up.mg"))


def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
    assert "Traceback" not in out.getvalue() + err.getvalue()
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def domain():
    return dsl.load(PICK_UP)


@pytest.fixture(scope="module")
def good_plan(domain) -> dict:
    return json.loads(json.dumps(plan(domain, task_network(domain, [parse_task("pick_up(block1)")])).to_json()))


# ------------------------------------------------------------------------------------------- mgc plan --check


@pytest.mark.parametrize("document", [{"plan": 5}, {"plan": "GO_TO"}, {"plan": {"action": "GO_TO"}},
                                      {"plan": [5]}, {"plan": [{"action": 1}]}, {"plan": None, "network": 3},
                                      {"plan": [], "tree": "x"}, {"plan": [], "tree": [5], "network": []}])
def test_plan_check_of_a_wrong_shape_is_an_invalid_plan(tmp_path, document):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(document), "utf-8")
    code, _, err = _cli(["plan", "--check", str(path), PICK_UP])
    assert code == 1 and f"{path}:1:1: error[E305]" in err and "E012" not in err
    code, out, _ = _cli(["plan", "--check", str(path), PICK_UP, "--format", "json"])
    result = json.loads(out)
    assert code == 1 and result["valid"] is False and result["problems"]


@pytest.mark.parametrize("data, line, column", [
    ('{"plan": [{"action": "GO_TO", "args": ["bl\xf6ck1"]}]}'.encode("latin-1"), 1, 43),
    (b'{"plan": [],\n "network": "caf\xe9"}', 2, 17),
    ('==> \n0 GO_TO bl\xf6ck1\n'.encode("latin-1"), 2, 11),
])
def test_plan_check_of_a_file_that_is_not_utf8_is_located_at_the_byte(tmp_path, data, line, column):
    path = tmp_path / "plan.json"
    path.write_bytes(data)
    code, out, _ = _cli(["plan", "--check", str(path), PICK_UP, "--format", "json"])
    [d] = json.loads(out)["diagnostics"]
    assert code == 1 and (d["code"], d["file"], d["line"], d["column"]) == ("E006", str(path), line, column)


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=6)
    | st.sampled_from(["GO_TO", "block1", "pick_up", "m_pickup", "t1", "ground"]),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
        st.sampled_from(["plan", "tree", "network", "action", "args", "label", "task", "method", "children", "step",
                         "tasks", "order", "id", "primitive"]) | st.text(max_size=3), inner, max_size=5),
    max_leaves=25)


def _paths(value, at=()):
    yield at
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, item in items:
        yield from _paths(item, (*at, key))


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_hypothesis_any_json_in_any_place_of_a_plan_is_problems_not_an_exception(domain, good_plan, data):
    """Any JSON value put anywhere in a valid plan document (or as the whole document): `check_plan` returns
    problems (or none), it never raises."""
    document = json.loads(json.dumps(good_plan))
    where = data.draw(st.sampled_from(list(_paths(document))))
    value = data.draw(JSON_VALUES)
    if not where:
        document = value if isinstance(value, dict) else {"plan": value}
    else:
        node = document
        for key in where[:-1]:
            node = node[key]
        node[where[-1]] = value
    problems = check_plan(domain, document)
    assert all(p.where and p.message for p in problems)


@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(value=JSON_VALUES)
def test_hypothesis_any_json_file_for_plan_check_exits_0_or_1_located(tmp_path_factory, value):
    path = tmp_path_factory.mktemp("plan") / "plan.json"
    path.write_text(json.dumps(value), "utf-8")
    code, out, err = _cli(["plan", "--check", str(path), PICK_UP])
    assert code in (0, 1) and "E012" not in err
    assert code == 0 or err.startswith(f"{path}:")


# ------------------------------------------------------------------------------------------ --task on the line


@pytest.mark.parametrize("task, column, width, notes", [
    ("pick_up(blok1)", 9, 5, ["did you mean 'block1'?"]),
    ("pik_up(block1)", 1, 6, ["did you mean 'pick_up'?"]),
    ("  grasp( blok1 )", 10, 5, ["did you mean 'block1'?"]),
    ("pick_up(block1, ground)", 1, 7, ["the signature is pick_up(o: object)"]),
    ("pick_up(a,,b)", 11, 1, []),
    ("pick_up(", 1, 8, []),
])
def test_a_bad_task_is_located_at_the_command_line_with_a_suggestion(task, column, width, notes):
    for command in ("plan", "run"):
        code, out, _ = _cli([command, PICK_UP, "--task", task, "--format", "json"]
                            + (["--no-progress"] if command == "run" else []))
        [d] = json.loads(out)["diagnostics"]
        assert code == 1 and d["code"] == "E301" and d["file"] == "<command line>"
        assert (d["line"], d["column"], d["end_column"] - d["column"]) == (1, column, width)
        assert d["notes"] == notes and d["message"].startswith("--task")
    code, _, err = _cli(["plan", PICK_UP, "--task", task])
    assert err.startswith(f"<command line>:1:{column}: error[E301]: --task") and "pick_up.mg" not in err


def test_every_bad_task_of_several_is_reported(domain):
    from dsl.core import MgError
    from dsl.htn import typed_task_network

    with pytest.raises(MgError) as caught:
        typed_task_network(domain, ["pick_up(block1)", "pick_up(blok1)", "grap(block1)"], "<command line>")
    assert [(d.span.column, d.notes) for d in caught.value.diagnostics] == \
        [(9, ("did you mean 'block1'?",)), (1, ("did you mean 'grasp'?",))]
    network = typed_task_network(domain, ["pick_up(block1)", "grasp(block1)"], "<command line>")
    assert [str(network.alpha[t]) for t in network.labels] == ["pick_up(block1)", "grasp(block1)"]
    assert network.order == frozenset({("t1", "t2")})


# ------------------------------------------------------------------------------- regular expressions from Python

REGEX_SHAPES = {"groups": lambda n: "(" * n + "a" + ")" * n, "stars": lambda n: "a" + "*" * n,
                "starred groups": lambda n: "(" * n + "a" + ")*" * n, "unions": lambda n: "(b | " * n + "a" + ")" * n,
                "unions in sequences": lambda n: "((b | " * n + "a" + ") c)" * n,
                "unclosed": lambda n: "(" * n + "a"}


@pytest.mark.parametrize("shape", sorted(REGEX_SHAPES))
@pytest.mark.parametrize("depth", [300, 5000])
def test_parse_regex_nested_past_the_cap_is_E005_not_a_recursion_error(shape, depth):
    from dsl.automata import parse_regex
    from dsl.core import MAX_NESTING_DEPTH, MgError

    with pytest.raises(MgError) as caught:
        parse_regex(REGEX_SHAPES[shape](depth), "spec.txt", 3, 5)
    [d] = caught.value.diagnostics
    assert d.code == "E005" and f"{MAX_NESTING_DEPTH} levels" in d.message
    assert d.span.file == "spec.txt" and d.span.line == 3 and d.span.column > 5


@pytest.mark.parametrize("shape", sorted(set(REGEX_SHAPES) - {"unclosed"}))
def test_parse_regex_accepts_whatever_the_front_end_accepts(shape):
    """The same cap: a regex nested as deep as a `.mg` file may hold it parses from Python too."""
    from dsl.automata import format_regex, parse_regex, thompson
    from dsl.core import MgError

    make, accepted = REGEX_SHAPES[shape], 0
    for depth in (1, 5, 12, 24, 48, 60, 97, 98):
        try:
            dsl.loads(f"domain d\nautomaton a regex {make(depth)}\n")
        except MgError:
            break
        accepted = depth
        regex = parse_regex(make(depth))
        assert parse_regex(format_regex(regex)) == regex and thompson(regex).n_states
    assert accepted >= 12


# ------------------------------------------------------------------------------------------------ progress


class _Terminal(io.StringIO):
    """A stderr that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def _with_stderr(argv: list[str], stderr: io.StringIO) -> tuple[int, str]:
    out = io.StringIO()
    with redirect_stdout(out), redirect_stderr(stderr):
        code = main(argv)
    assert "Traceback" not in stderr.getvalue()
    return code, out.getvalue()


SHORT = ["--start-frames", "1", "--approach-frames", "2", "--carry-frames", "2", "--retract-frames", "1",
         "--idle-frames", "1"]


@pytest.fixture(scope="module")
def short_recording(tmp_path_factory):
    folder = tmp_path_factory.mktemp("progress")
    (folder / "seq.txt").write_text('"1.0-0→0.0-0"\n', "utf-8")
    code, _, err = _cli(["vision", "synth", str(folder / "seq.txt"), "-o", str(folder / "r.npz"), *SHORT])
    assert code == 0, err
    (folder / "r2.npz").write_bytes((folder / "r.npz").read_bytes())     # a second recording for learn
    return folder


@pytest.mark.parametrize("command", ["synth", "vision", "learn"])
def test_progress_is_drawn_on_a_terminal_and_never_on_a_pipe_or_with_json(short_recording, command):
    folder = short_recording
    argv = {"synth": ["vision", "synth", str(folder / "seq.txt"), "-o", str(folder / "again.npz"), *SHORT],
            "vision": ["vision", str(folder / "r.npz")],
            "learn": ["learn", "--jobs", "1", "--rgbd", str(folder / "r.npz"), str(folder / "r2.npz"), "-o",
                      str(folder / "learned.mg")]}[command]     # a bar per recording: two show 1/2 first
    terminal = _Terminal()
    code, _ = _with_stderr(argv, terminal)
    assert code == 0 and "\r\x1b[K" in terminal.getvalue() and "/" in terminal.getvalue()   # a bar: done/total
    others = [(["--format", "json"], _Terminal())]
    if command == "vision":     # the same `command_progress` decides for every command
        others += [([], io.StringIO()), (["--no-progress"], _Terminal())]
    for extra, stream in others:
        code, out = _with_stderr(argv + extra, stream)
        assert code == 0 and "\x1b[K" not in stream.getvalue() and "\r" not in stream.getvalue()
        if extra == ["--format", "json"]:
            json.loads(out)


@pytest.mark.parametrize("command", [["run", str(grammars.path("put_on_table.mg")), "--task", "put_on(block1, table1)"],
                                     ["simulate", str(grammars.path("assembly.mg"))]])
def test_run_and_simulate_draw_nothing_with_json_on_a_terminal(command):
    terminal = _Terminal()
    code, out = _with_stderr(command + ["--format", "json"], terminal)
    assert code == 0 and "\x1b[K" not in terminal.getvalue()
    json.loads(out)


# ------------------------------------------------------------------------------------------- export-hddl --task


def _exported_network(domain_path, problem_path):
    from dsl.hddl import read_hddl

    imported = read_hddl(str(domain_path), str(problem_path))
    n = imported.domain.network
    return [(n.alpha[t].name, n.alpha[t].args) for t in n.labels], n.order


def test_export_hddl_task_is_the_problems_htn_and_reads_back(tmp_path):
    out = tmp_path / "pick_up.hddl"
    code, _, err = _cli(["export-hddl", PICK_UP, "--task", "pick_up(block1)", "--task", "grasp(block1)",
                         "-o", str(out)])
    assert code == 0 and "W964" not in err
    problem = tmp_path / "pick_up-problem.hddl"
    assert ":htn" in problem.read_text("utf-8")
    assert _exported_network(out, problem) == ([("pick_up", ("block1",)), ("grasp", ("block1",))],
                                               frozenset({("t1", "t2")}))
    code, hddl_plan, _ = _cli(["plan", "--hddl", str(out), str(problem), "--format", "json"])
    code2, mg_plan, _ = _cli(["plan", PICK_UP, "--task", "pick_up(block1)", "--task", "grasp(block1)",
                              "--format", "json"])
    assert code == code2 and [s["action"] for s in json.loads(hddl_plan).get("plan") or []] == \
        [s["action"] for s in json.loads(mg_plan).get("plan") or []]


def test_export_hddl_defaults_to_init_tasks_and_warns_without_a_network(tmp_path):
    source = (grammars.path("pick_up.mg").read_text("utf-8") + "\ninit tasks pick_up(block1)\n")
    (tmp_path / "with_init.mg").write_text(source, "utf-8")
    code, _, err = _cli(["export-hddl", str(tmp_path / "with_init.mg"), "-o", str(tmp_path / "a.hddl")])
    assert code == 0 and "W964" not in err
    assert _exported_network(tmp_path / "a.hddl", tmp_path / "a-problem.hddl")[0] == [("pick_up", ("block1",))]
    code, out, _ = _cli(["export-hddl", PICK_UP, "--format", "json"])
    result = json.loads(out)
    assert code == 0 and ":htn" not in result["problem"] and "W964" in [w["code"] for w in result["warnings"]]
    code, out, _ = _cli(["export-hddl", PICK_UP, "--task", "pick_up(blok1)", "--format", "json"])
    [d] = json.loads(out)["diagnostics"]
    assert code == 1 and (d["file"], d["column"], d["notes"]) == ("<command line>", 9, ["did you mean 'block1'?"])


def test_an_export_whose_htn_would_not_read_back_is_E960(monkeypatch, domain):
    import dsl.hddl.export as export
    from dsl.core import MgError

    real = export._export

    def wrong_label(d, strict):
        e = real(d, strict)
        return export.Exported(e.domain_text, e.problem_text.replace("(t1 (pick_up", "(t9 (pick_up"), e.warnings)
    monkeypatch.setattr(export, "_export", wrong_label)
    with pytest.raises(MgError) as caught:
        export.export_hddl(domain, network=task_network(domain, [parse_task("pick_up(block1)")]))
    assert [d.code for d in caught.value.diagnostics] == ["E960"]


# ------------------------------------------------------------------------------------------------ mgc lsp


def test_a_message_the_language_server_cannot_read_is_one_log_line_not_a_traceback():
    import os
    import subprocess
    import sys

    body = b'{"a":'
    done = subprocess.run([sys.executable, "-m", "mgc", "lsp"], input=b"Content-Length: %d\r\n\r\n%s" % (len(body), body),
                          capture_output=True, timeout=120,
                          env={k: v for k, v in os.environ.items() if k != "MGC_TRACEBACK"})
    err = done.stderr.decode("utf-8", "replace")
    assert "Traceback" not in err and "mgc lsp: Unable to handle message (JSONDecodeError" in err
    assert b"window/showMessage" in done.stdout       # the client is told


@pytest.mark.parametrize("data, what", [
    (b"Content-Length: 99999999999999\r\n\r\n{}", "announced a message of 99999999999999 bytes"),
    (b"Content-Length: 2" + b"0" * 100_000 + b"\r\n\r\n{}", "header line longer than"),
])
def test_a_language_client_claiming_a_huge_message_ends_the_session_with_one_located_error(data, what):
    """A body or a header over the bounds of `mgc.lsp.stream` is E015 at <stdin> and exit 1 (it was an
    out-of-memory E012: the server tried to read what the client claimed)."""
    import os
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "mgc", "lsp"], input=data, capture_output=True, timeout=120,
                          env={k: v for k, v in os.environ.items() if k != "MGC_TRACEBACK"})
    err = done.stderr.decode("utf-8", "replace")
    assert done.returncode == 1 and err.startswith("<stdin>:1:1: error[E015]: the language client ") and what in err
    assert "Traceback" not in err and "E012" not in err


# ------------------------------------------------------------------------------- more of the attack list's files


def test_teleop_repl_lines_that_are_not_utf8_are_reported_words(monkeypatch):
    import sys

    stdin = io.TextIOWrapper(io.BytesIO(b"pick up the bl\xf6ck\n"), encoding="utf-8", errors="surrogateescape")
    monkeypatch.setattr(sys, "stdin", stdin)
    code, out, err = _cli(["teleop", PICK_UP, "--repl", "--format", "json"])
    events = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and "E012" not in out + err
    assert any(e.get("code") == "E601" for e in events if e.get("event") == "error")


@pytest.mark.parametrize("data, expect", [
    (b"\xff\n", "s.jsonl:1:1: error[E006]"),
    (b"root:x:0:0:root:/root:/bin/bash\n", "s.jsonl:1:1: error[E978]: not a session log"),
    (b'{"event": "command", "text": "x", "time": 0}\n{"event"\n', "s.jsonl:2:1: error[E978]: not a JSON line"),
    (b'{"event": "command"}\n', "s.jsonl:1:1: error[E978]: a command event needs"),
])
def test_teleop_replay_of_a_bad_log_is_located_at_its_line(tmp_path, monkeypatch, data, expect):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.jsonl").write_bytes(data)
    code, _, err = _cli(["teleop", PICK_UP, "--replay", "s.jsonl"])
    assert code == 1 and err.startswith(expect) and "root:x" not in err and "codec" not in err


@pytest.mark.parametrize("data, expect", [
    (b"\xff{}", "scene.json:1:1: error[E006]"),
    (b"root:x:0:0:root:/root:/bin/bash\n", "scene.json:1:1: error[E411]"),
    (b"[" * 100_000, "scene.json:1:1: error[E411]: scene is JSON nested too deep"),
])
def test_a_scene_that_is_not_json_text_is_a_whole_file_error(tmp_path, monkeypatch, data, expect):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "scene.json").write_bytes(data)
    for argv in (["run", str(grammars.path("put_on_table.mg")), "--task", "put_on(block1, table1)", "--no-progress"],
                 ["teleop", str(grammars.path("put_on_table.mg")), "--repl"]):
        code, _, err = _cli([*argv, "--scene", "scene.json"])
        assert code == 1 and err.startswith(expect) and "root:x" not in err, err


def test_vision_synth_sequence_not_utf8_and_options_out_of_range_are_located(tmp_path):
    (tmp_path / "seq.txt").write_bytes(b'"1.0-0\xe2\x86\x920.0-0" \xff\n')
    code, _, err = _cli(["vision", "synth", str(tmp_path / "seq.txt"), "-o", str(tmp_path / "r.npz")])
    assert code == 1 and err.startswith(f"{tmp_path / 'seq.txt'}:1:15: error[E006]")
    (tmp_path / "seq.txt").write_text('"1.0-0→0.0-0"\n', "utf-8")
    code, _, err = _cli(["vision", "synth", str(tmp_path / "seq.txt"), "-o", str(tmp_path / "r.npz"),
                         "--start-frames", "-5"])
    assert code == 1 and err.startswith("<command line>:1:1: error[E814]: --start-frames") and not \
        (tmp_path / "r.npz").exists()
