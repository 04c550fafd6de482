"""`mgc plan --batch DIR`: many problems on a Dask cluster, one result line each in a resumable results file,
an IPC plan per solved problem, bad inputs located — through `mgc.cli.main` and `mgc.batch`.

The problems are the project's own tiny HDDL fixtures and `.mg` files (never the IPC's).
"""
from __future__ import annotations

import io
import json
import shutil
import signal
from pathlib import Path

import distributed
import pytest

from dsl.hddl import parse_ipc
from mgc.batch import PlanLimits, Problem, find_problems, plan_problem, read_results
from mgc.batch.plan import failure_outcome
from mgc.cli import main

FIXTURES = Path(__file__).parent / "fixtures"

UNSOLVABLE = """domain stuck
types thing
objects x: thing
predicates ready(o: thing)
operator use(o: thing)
  pre ready(o)
task work(o: thing)
method work_1 = work(o): s: use(o)
init tasks g: work(x)
"""

NO_INIT_TASKS = "domain lib\ntypes thing\noperator use(o: thing)\n"


@pytest.fixture
def problems(tmp_path) -> Path:
    """A batch folder: two HDDL pairs (one in a track subfolder with a shared domain.hddl), a `.mg` problem,
    an unsolvable `.mg` problem and a `.mg` library without init tasks (not a problem)."""
    root = tmp_path / "problems"
    (root / "lights").mkdir(parents=True)
    for name in ("lights-domain.hddl", "lights-problem.hddl"):
        shutil.copy(FIXTURES / "hddl" / name, root / "lights" / name)
    (root / "track" / "transport").mkdir(parents=True)
    shutil.copy(FIXTURES / "hddl" / "transport-domain.hddl", root / "track" / "transport" / "domain.hddl")
    shutil.copy(FIXTURES / "hddl" / "transport-problem.hddl", root / "track" / "transport" / "p01.hddl")
    shutil.copy(FIXTURES / "htn" / "interleave.mg", root / "interleave.mg")
    (root / "stuck.mg").write_text(UNSOLVABLE, encoding="utf-8")
    (root / "lib.mg").write_text(NO_INIT_TASKS, encoding="utf-8")
    return root


KEYS = ["interleave.mg", "lights/lights-problem.hddl", "stuck.mg", "track/transport/p01.hddl"]


def _batch(args: list[str], capsys) -> tuple[int, dict]:
    code = main(["plan", "--batch", *args, "--format", "json"])
    return code, json.loads(capsys.readouterr().out)


def test_problems_are_found_as_the_ipc_lays_them_out(problems):
    found = find_problems(problems)
    assert [p.key for p in found] == KEYS
    transport = found[-1]
    assert transport.kind == "hddl" and transport.domain.endswith("track/transport/domain.hddl")
    assert found[0] == Problem("interleave.mg", "mg", str(problems / "interleave.mg"), None)


def test_a_batch_on_a_local_cluster_writes_one_line_and_one_ipc_plan_per_problem(problems, tmp_path, capsys):
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address="127.0.0.1:0") as cluster:
        code, summary = _batch([str(problems), "-o", str(out), "--cluster", cluster.scheduler_address,
                                "--timeout", "60"], capsys)
    assert code == 0, summary
    assert summary["problems"] == 4 and summary["ran"] == 4 and summary["skipped"] == 0
    assert summary["outcomes"] == {"solved": 3, "no-plan": 1}
    lines = read_results(out / "results.jsonl")
    assert sorted(line["problem"] for line in lines) == KEYS
    by_key = {line["problem"]: line for line in lines}
    assert by_key["stuck.mg"]["code"] == "E302" and "plan_file" not in by_key["stuck.mg"]
    assert by_key["stuck.mg"]["where"].startswith(str(problems / "stuck.mg") + ":")
    for key in ("interleave.mg", "lights/lights-problem.hddl", "track/transport/p01.hddl"):
        line = by_key[key]
        assert line["outcome"] == "solved" and line["length"] > 0 and line["memory_mb"] > 0
        text = (out / line["plan_file"]).read_text(encoding="utf-8")
        assert text.startswith("==>\n") and len(parse_ipc(text).actions) == line["length"]
    assert (out / "plans" / "track" / "transport" / "p01.hddl.plan").is_file()


def test_a_rerun_skips_what_is_done_and_an_interrupted_run_resumes(problems, tmp_path, capsys, monkeypatch):
    """Interrupted after its second result (Ctrl-C), the batch keeps the two lines; a torn last line (a kill in
    the middle of a write) is ignored and cut off; the re-run plans only the rest."""
    import mgc.batch.planbatch as planbatch

    out = tmp_path / "out"
    original = planbatch.run_batch

    def interrupted(*args, progress=None, **kwargs):
        def stop(done, total, result):
            if done == 2:
                raise KeyboardInterrupt
        return original(*args, progress=stop, **kwargs)

    monkeypatch.setattr(planbatch, "run_batch", interrupted)
    assert main(["plan", "--batch", str(problems), "-o", str(out), "--workers", "1", "--no-progress"]) == 130
    monkeypatch.setattr(planbatch, "run_batch", original)
    first = read_results(out / "results.jsonl")
    assert [line["problem"] for line in first] == KEYS[:2]
    with open(out / "results.jsonl", "a", encoding="utf-8") as fh:
        fh.write('{"problem": "stuck.mg", "outco')                # torn by a kill
    capsys.readouterr()
    code, summary = _batch([str(problems), "-o", str(out), "--workers", "1"], capsys)
    assert code == 0 and (summary["skipped"], summary["ran"]) == (2, 2)
    lines = (out / "results.jsonl").read_text(encoding="utf-8").splitlines()
    assert [json.loads(line)["problem"] for line in lines] == KEYS    # the torn line is gone, each key once
    code, summary = _batch([str(problems), "-o", str(out)], capsys)   # nothing left: no cluster is started
    assert code == 0 and (summary["skipped"], summary["ran"]) == (4, 0)


def test_text_output_shows_progress_on_a_terminal_and_a_summary(problems, tmp_path, capsys, monkeypatch):
    import sys

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    (problems / "stuck.mg").unlink()
    shutil.rmtree(problems / "track")
    assert main(["plan", "--batch", str(problems), "-o", str(tmp_path / "out"), "--workers", "1"]) == 0
    shown = capsys.readouterr().out
    assert "2 problems: 2 solved" in shown and "results.jsonl" in shown
    drawn = terminal.getvalue()      # the finished bar is erased: the command prints its own summary
    assert "problems [" in drawn and "1/2 interleave.mg: solved" in drawn and drawn.endswith("\r\x1b[K")


def test_bad_problems_are_located_result_lines_and_exit_1(problems, tmp_path, capsys):
    """A problem without a domain file, one that is not UTF-8, a dangling link and a malformed one: each is
    its own located error line; the other is planned; the batch exits 1 without a traceback."""
    shutil.rmtree(problems / "track")
    (problems / "stuck.mg").unlink()
    (problems / "lights" / "lights-problem.hddl").unlink()
    shutil.copy(FIXTURES / "hddl" / "lights-domain.hddl", problems / "lights" / "domain.hddl")
    (problems / "orphan").mkdir()
    (problems / "orphan" / "p09.hddl").write_text("(define (problem p9))\n")
    (problems / "lights" / "binary-problem.hddl").write_bytes(b"\xff\xfe\x00(define")
    (problems / "lights" / "gone-problem.hddl").symlink_to(problems / "nowhere.hddl")
    (problems / "lights" / "torn-problem.hddl").write_text("(define (problem x\n")
    (problems / "lights" / "torn-domain.hddl").write_text((FIXTURES / "hddl" / "lights-domain.hddl").read_text())
    code, summary = _batch([str(problems), "-o", str(tmp_path / "out"), "--workers", "1"], capsys)
    assert code == 1
    assert summary["outcomes"] == {"solved": 1, "error": 4}
    by_file = {Path(d["file"]).name: d for d in summary["diagnostics"]}
    assert by_file["p09.hddl"]["code"] == "E311"
    assert by_file["torn-problem.hddl"]["code"] == "E951" and by_file["torn-problem.hddl"]["line"] == 1
    assert by_file["binary-problem.hddl"]["code"] == "E950" and by_file["gone-problem.hddl"]["code"] == "E950"
    captured = capsys.readouterr()
    assert "Traceback" not in captured.out + captured.err


@pytest.mark.parametrize("args, code", [
    (["--batch", "{missing}"], "E310"),
    (["--batch", "{empty}"], "E310"),
    (["--batch", "{problems}", "--cluster", "tcp://127.0.0.1:9", "--connect-timeout", "0.5"], "E312"),
    (["--batch", "{problems}", "--cluster", "no-port-here"], "E312"),
    (["--batch", "{problems}", "--hddl", "d.hddl", "p.hddl"], "E301"),
    (["--batch", "{problems}", "--format", "ipc"], "E301"),
    (["{problems}/interleave.mg", "--workers", "2"], "E301"),
])
def test_bad_batch_arguments_are_located_at_the_command_line(problems, tmp_path, capsys, args, code):
    (tmp_path / "empty").mkdir()
    filled = [a.format(missing=tmp_path / "missing", empty=tmp_path / "empty", problems=problems) for a in args]
    assert main(["plan", *filled, "-o", str(tmp_path / "out")]) == 1
    captured = capsys.readouterr()
    assert f"<command line>:1:1: error[{code}]" in captured.err
    assert "Traceback" not in captured.err


def test_a_damaged_results_file_is_refused_at_its_line(problems, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.jsonl").write_text('{"problem": "a"}\nnot json\n{"problem": "b"}\n')
    assert main(["plan", "--batch", str(problems), "-o", str(out)]) == 1
    assert f"{out / 'results.jsonl'}:2:1: error[E313]" in capsys.readouterr().err


def test_a_problem_past_its_limits_is_a_result_not_a_dead_batch():
    """A real child killed at its wall-clock limit; the other endings from the child's status and stderr."""
    problem = Problem("interleave.mg", "mg", str(FIXTURES / "htn" / "interleave.mg"), None)
    killed = plan_problem(problem, PlanLimits(wall_limit=0.05))
    assert (killed["outcome"], killed["code"]) == ("timeout", "E315")
    assert killed["problem"] == "interleave.mg" and "wall-clock" in killed["message"]
    solved = plan_problem(problem, PlanLimits(timeout=30))
    assert solved["outcome"] == "solved" and solved["plan_text"].startswith("==>")


@pytest.mark.parametrize("status, stderr, outcome, code", [
    (-signal.SIGSEGV, "", "crashed", "E314"),
    (-signal.SIGKILL, "", "crashed", "E314"),                 # the kernel's out-of-memory killer, or a user
    (-signal.SIGXCPU, "", "timeout", "E307"),                 # the CPU-time ceiling
    (1, "p.hddl:1:1: error[E306]: no plan within 8 MiB\n", "memory", "E306"),
    (1, "<mgc>:1:1: error[E012]: out of memory: the input is too large for this machine\n", "memory", "E012"),
    (1, "<mgc>:1:1: error[E012]: internal error: KeyError (a bug; please report it)\n", "crashed", "E012"),
    (1, "d.hddl:4:2: warning[W961]: ignored\np.hddl:3:7: error[E953]: unknown task\n", "error", "E953"),
    (1, "something went wrong\n", "crashed", "E314"),
])
def test_how_a_child_ended_is_its_outcome(status, stderr, outcome, code):
    found = failure_outcome(status, stderr, "p.hddl")
    assert (found["outcome"], found["code"]) == (outcome, code)
    if code == "E953":
        assert found["where"] == "p.hddl:3:7"


def test_a_local_cluster_is_the_default_for_several_workers(problems, tmp_path, capsys):
    (problems / "stuck.mg").unlink()
    shutil.rmtree(problems / "track")
    code, summary = _batch([str(problems), "-o", str(tmp_path / "out"), "--workers", "2"], capsys)
    assert code == 0 and summary["outcomes"] == {"solved": 2}


@pytest.mark.slow
def test_a_batch_killed_outright_keeps_its_lines_and_resumes(problems, tmp_path):
    """SIGKILL of `mgc plan --batch` once a line is written: the lines written stay (a torn one would be
    tolerated), and the re-run plans only the rest."""
    import subprocess
    import sys
    import time

    out = tmp_path / "out"
    results = out / "results.jsonl"
    batch = subprocess.Popen([sys.executable, "-m", "mgc", "plan", "--batch", str(problems), "-o", str(out),
                              "--workers", "1", "--no-progress"], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while not (results.exists() and results.read_bytes().count(b"\n") >= 1) and time.monotonic() < deadline:
        assert batch.poll() is None, "the batch ended before it could be killed"
        time.sleep(0.02)
    batch.kill()
    batch.wait()
    kept = read_results(results)
    assert 1 <= len(kept) < len(KEYS)
    assert main(["plan", "--batch", str(problems), "-o", str(out), "--workers", "1", "--no-progress"]) == 0
    lines = read_results(results)
    assert sorted(line["problem"] for line in lines) == KEYS and len(lines) == len(KEYS)


STARTER = """
import os, subprocess, sys
child = subprocess.Popen([sys.executable, "-m", "mgc.batch.limited", "0", "0", "--", "lsp"],
                         env=dict(os.environ, MGC_BATCH_PARENT=str(os.getpid())))
print(child.pid, flush=True)
child.wait()
"""


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_child_dies_with_the_process_that_started_it():
    """The planner's child asks to be killed with its starter: a batch killed outright leaves none running.
    The child here (the language server) would otherwise wait forever on the stdin the test keeps open."""
    import subprocess
    import sys
    import time

    starter = subprocess.Popen([sys.executable, "-c", STARTER], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    child = int(starter.stdout.readline())
    time.sleep(0.5)                              # the child has set its death signal by now, or is setting it
    assert _alive(child)
    starter.kill()
    starter.wait()
    deadline = time.monotonic() + 30
    while _alive(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(child)
    starter.stdin.close()


def _alive(pid: int) -> bool:
    """A live process (not gone, not a zombie), read from /proc."""
    try:
        with open(f"/proc/{pid}/stat", encoding="utf-8") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("processes", [False, True])
def test_the_default_local_cluster_listens_on_this_machine_only(processes):
    """The local cluster's scheduler (and the HTTP server it starts even without a dashboard) binds 127.0.0.1."""
    from mgc.batch.runner import dask_client

    with dask_client(None, 1, processes=processes) as client:
        scheduler = client.cluster.scheduler
        hosts = {s.getsockname()[0] for s in scheduler.http_server._sockets.values()}
        assert hosts == {"127.0.0.1"}
        assert not processes or scheduler.address.startswith("tcp://127.0.0.1:")


def test_a_plan_whose_tree_is_past_the_json_nesting_limit_is_solved(tmp_path):
    """A recursive domain's tree is as deep as its plan is long: 1,200 steps nest past what `json.load` reads
    (it raises RecursionError). The child's plan is still a solved result, its length read from the IPC text."""
    n = 1200
    domain = tmp_path / "domain.hddl"
    domain.write_text("""(define (domain walk) (:requirements :typing :hierarchy)
      (:types spot) (:predicates (at ?x - spot) (next ?x ?y - spot) (end ?x - spot))
      (:task walk :parameters ())
      (:method again :parameters (?x ?y - spot) :task (walk) :precondition (and (at ?x) (next ?x ?y))
        :ordered-subtasks (and (step ?x ?y) (walk)))
      (:method stop :parameters (?x - spot) :task (walk) :precondition (and (at ?x) (end ?x)) :ordered-subtasks (and))
      (:action step :parameters (?x ?y - spot) :precondition (and (at ?x) (next ?x ?y))
        :effect (and (not (at ?x)) (at ?y))))""")
    spots = " ".join(f"s{i}" for i in range(n + 1))
    links = " ".join(f"(next s{i} s{i + 1})" for i in range(n))
    problem = tmp_path / "p.hddl"
    problem.write_text(f"""(define (problem p) (:domain walk) (:objects {spots} - spot)
      (:htn :ordered-subtasks (and (t (walk)))) (:init (at s0) {links} (end s{n})))""")
    result = plan_problem(Problem("p.hddl", "hddl", str(problem), str(domain)), PlanLimits(timeout=120))
    assert result["outcome"] == "solved" and result["length"] == n and "wall" in result
