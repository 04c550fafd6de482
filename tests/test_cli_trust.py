"""Issue 21, "no traceback on any input": every command that writes goes through the one writer and refuses a
folder, a FIFO or a link to one with a located E011; `mgc.cli.main` lets no exception out; a usage error names
the command's own options and suggests the nearest; swapped arguments are recognised. Only temporary paths made
here, and simulated operating-system errors (CI runs as root)."""
from __future__ import annotations

import errno
import json
import os
import re
from pathlib import Path

import pytest

import grammars
from mgc.cli import main

PICK_UP = str(grammars.path("pick_up.mg"))
ASSEMBLY = str(grammars.path("assembly.mg"))
HDDL = Path(__file__).parent / "fixtures" / "hddl"
LOCATED = re.compile(r"^\S.*:\d+:\d+: error\[E\d{3}\]: .+$", re.M)


def writers(out: str) -> list[list[str]]:
    """A command line per command that writes `out`, each otherwise good."""
    demos = str(grammars.path("demos", "fig8.txt"))
    return [["compile", PICK_UP, "-o", out],
            ["verify", PICK_UP, "-o", out],
            ["verify", PICK_UP, "--format", "sarif", "-o", out],
            ["learn", demos, "-o", out],
            ["learn", demos, "--dot", out],
            ["plan", PICK_UP, "--task", "pick_up(block1)", "-o", out],
            ["export-hddl", PICK_UP, "--problem", out],
            ["import-hddl", str(HDDL / "lights-domain.hddl"), str(HDDL / "lights-problem.hddl"), "-o", out]]


def _run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


@pytest.mark.parametrize("kind", ["folder", "dot", "fifo", "link to fifo"])
def test_every_writer_refuses_a_target_that_is_not_a_regular_file(tmp_path, capsys, monkeypatch, kind):
    monkeypatch.chdir(tmp_path)
    node = tmp_path / "node"
    if kind == "folder":
        node.mkdir()
        out = str(node)
    elif kind == "dot":
        out = "."
    else:
        os.mkfifo(node)
        out = str(node)
        if kind == "link to fifo":
            (tmp_path / "link").symlink_to(node)
            out = str(tmp_path / "link")
    before = sorted(os.listdir(tmp_path))
    for argv in writers(out):
        code, _, err = _run(capsys, argv)
        assert code == 1, argv
        assert f"{out}:1:1: error[E011]: cannot write {out}: it is " in err, (argv, err)
        assert sorted(os.listdir(tmp_path)) == before, argv  # nothing replaced, no temporary file left


def test_every_writer_follows_a_symlink_and_replaces_its_target(tmp_path, capsys):
    real = tmp_path / "real"
    real.mkdir()
    for n, argv in enumerate(writers(str(tmp_path / "link"))):
        target = real / f"out{n}"
        target.write_text("stale")
        link = tmp_path / "link"
        if link.is_symlink():
            link.unlink()
        link.symlink_to(target)
        code, _, _ = _run(capsys, argv)
        assert code == 0, argv
        assert link.is_symlink() and target.read_text() != "stale", argv
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]


@pytest.mark.parametrize("number", [errno.EACCES, errno.EBUSY, errno.ENOSPC, errno.ENAMETOOLONG])
def test_simulated_os_errors_are_located_for_every_writer(tmp_path, capsys, monkeypatch, number):
    def refuse(*args, **kwargs):
        raise OSError(number, os.strerror(number))

    monkeypatch.setattr(os, "replace", refuse)
    for argv in writers(str(tmp_path / "out")):
        code, _, err = _run(capsys, argv)
        assert code == 1 and "error[E011]: cannot write" in err, (argv, err)
    assert list(tmp_path.iterdir()) == []


def test_demo_run_and_simulate_refuse_an_output_folder_that_is_a_file(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    for argv in (["simulate", ASSEMBLY, "--out", str(blocker)],
                 ["run", str(grammars.path("put_on_table.mg")), "--task", "put_on(block1, table1)", "--out",
                  str(blocker)]):
        code, _, err = _run(capsys, argv)
        assert code == 1 and "error[E011]" in err, (argv, err)
    assert blocker.read_text() == ""


@pytest.mark.parametrize("exc", [OSError(errno.EIO, "Input/output error", "/some/file"), MemoryError(),
                                 RecursionError("maximum recursion depth exceeded"),
                                 UnicodeDecodeError("utf-8", b"\xff", 0, 1, "invalid start byte"),
                                 ValueError("unexpected"), KeyError("x")])
@pytest.mark.parametrize("fmt", ["text", "json"])
def test_main_lets_no_exception_out(capsys, monkeypatch, exc, fmt):
    import mgc.commands.check as check

    def explode(args):
        raise exc
    monkeypatch.setattr(check, "run", explode)
    code, out, err = _run(capsys, ["check", PICK_UP, "--format", fmt])
    assert code == 1
    if fmt == "json":
        [d] = json.loads(out)["diagnostics"]
        assert d["code"] in ("E012", "E013")
    else:
        assert LOCATED.search(err) and len(err.splitlines()) <= 3, err
        assert ("E013" in err) == isinstance(exc, OSError)


def test_a_misspelled_option_gets_the_commands_usage_and_a_suggestion(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["plan", PICK_UP, "--taks", "pick_up(block1)"])
    err = capsys.readouterr().err
    assert exit_.value.code == 2
    assert err.startswith("usage: mgc plan ") and "did you mean '--task'?" in err


def test_a_misspelled_command_gets_a_suggestion(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["verfy", PICK_UP])
    assert exit_.value.code == 2 and "did you mean 'verify'?" in capsys.readouterr().err


def test_swapped_arguments_are_recognised(capsys):
    code, _, err = _run(capsys, ["parse", "pick up the block", PICK_UP])
    assert code == 1
    assert err.startswith("<command line>:1:1: error[E014]: the arguments look swapped")


def test_check_walks_a_folder(tmp_path, capsys):
    (tmp_path / "a.mg").write_text("domain a\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.mg").write_text("domain b\ntypes x < nothing\n")
    (tmp_path / ".hidden").mkdir()
    (tmp_path / ".hidden" / "c.mg").write_text("garbage (\n")
    (tmp_path / "notes.txt").write_text("not a grammar")
    code, out, _ = _run(capsys, ["check", str(tmp_path), "--format", "json"])
    files = json.loads(out)["files"]
    assert [os.path.relpath(f["path"], tmp_path) for f in files] == ["a.mg", os.path.join("sub", "b.mg")]
    assert code == 1 and files[1]["diagnostics"][0]["code"] == "E101"
    empty = tmp_path / "empty"
    empty.mkdir()
    code, _, err = _run(capsys, ["check", str(empty)])
    assert code == 1 and "E007" in err
    code, out, _ = _run(capsys, ["check", str(grammars.path())])
    assert code == 0 and f"{len(list(grammars.shipped_grammars()))} files checked: no errors" in out


def test_diagnostics_about_a_non_source_file_show_no_line_of_it(tmp_path, capsys):
    """A whole-file diagnostic (zero-width at 1:1) never prints the file's first line or raw bytes."""
    from dsl.core import Span, error
    from mgc.output import format_diagnostic

    secret = tmp_path / "passwd"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n")
    binary = tmp_path / "rec.npz"
    binary.write_bytes(b"PK\x03\x04\x00\x01binary\n")
    assert "root:x" not in format_diagnostic(error("E801", "not a URDF", Span.unknown(str(secret))))
    shown = format_diagnostic(error("E801", "bad", Span(str(binary), 1, 2, 1, 4)))
    assert shown.splitlines() == [f"{binary}:1:2: error[E801]: bad"]
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    assert format_diagnostic(error("E007", "x", Span(str(fifo), 1, 2, 1, 3))).count("\n") == 0  # never blocks


def test_an_empty_output_path_is_a_usage_error_not_stdout(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for argv in writers("") + [["simulate", ASSEMBLY, "--out", ""], ["demo", "--out", ""]]:
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        out, err = capsys.readouterr()
        assert exit_.value.code == 2 and out == "" and "Traceback" not in err, (argv, out, err)
        assert "expected a path, got an empty one" in err, (argv, err)
    assert list(tmp_path.iterdir()) == []


def test_options_may_stand_between_a_commands_positionals(capsys):
    """`mgc recognize FILE.mg --format json GO_TO(block1)` as users write it: argparse alone took the
    positionals in one go and left the action over as "unrecognized"."""
    tabletop = str(grammars.path("tabletop.mg"))
    hddl = [str(HDDL / "lights-domain.hddl"), str(HDDL / "lights-problem.hddl")]
    for argv, key in ((["recognize", PICK_UP, "--format", "json", "GO_TO(block1)"], "observed"),
                      (["check", PICK_UP, "--format", "json", tabletop], "files"),
                      (["import-hddl", hddl[0], "--format", "json", hddl[1]], "objects"),
                      (["plan", PICK_UP, "--format", "json", "pick up the block"], "plan")):
        code, out, err = _run(capsys, argv)
        assert code == 0 and err == "", (argv, err)
        first = json.loads(out.splitlines()[0]) if argv[0] == "recognize" else json.loads(out)
        assert key in first, (argv, out)
    # what is left over after the second reading is still refused, naming only the unknown words
    with pytest.raises(SystemExit) as exit_:
        main(["recognize", PICK_UP, "--format", "json", "GO_TO(block1)", "--bogus"])
    assert exit_.value.code == 2 and "unrecognized argument: --bogus" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["verify", PICK_UP, "--plan-length", "-1"],       # was a run with three failed properties
    ["verify", PICK_UP, "--max-plans", "0"],          # was "undecided"
    ["verify", PICK_UP, "--max-states", "-2"],
    ["learn", str(grammars.path("demos", "fig8.txt")), "--method", "ktails", "-k", "-3"],
    ["learn", str(grammars.path("demos", "fig8.txt")), "--report-limit", "-1"],   # was "first 1 shown"
    ["learn", str(grammars.path("demos", "fig8.txt")), "--report-length", "-5"],
    ["learn", str(grammars.path("demos", "fig8.txt")), "--max-states", "-1"],
    ["replay", "--port", "70000", "."],
    ["run", PICK_UP, "pick up the block", "--reading", "0"],
    ["vision", "synth", str(grammars.path("demos", "fig8.txt")), "-o", "x.npz", "--seed", "-1"],  # was E012
])
def test_a_numeric_option_out_of_its_range_is_a_usage_error(tmp_path, capsys, monkeypatch, argv):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "Traceback" not in err and "error: argument" in err, err
    assert list(tmp_path.iterdir()) == []
