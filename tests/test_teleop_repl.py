"""`mgc teleop FILE.mg --repl --format json` end to end (a subprocess, as an operator's script would run it): the
event stream, reports shaped as `mgc recognize --format json`, errors that do not end the session, the lossy link
losing nothing, and --log/--replay."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

import grammars
from mgc.teleop import EVENTS, Link, LinkSettings

PICK_UP = str(grammars.path("pick_up.mg"))


def teleop(*args: str, stdin: str = "", check: bool = True) -> tuple[int, list[dict], str]:
    proc = subprocess.run([sys.executable, "-m", "mgc", "teleop", PICK_UP, "--repl", "--format", "json", *args],
                          input=stdin, capture_output=True, text=True, timeout=240)
    events = [json.loads(line) for line in proc.stdout.splitlines() if line.strip()]
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc.returncode, events, proc.stderr


def of(events, kind):
    return [e for e in events if e["event"] == kind]


def recognize_json(*actions: str) -> list[dict]:
    proc = subprocess.run([sys.executable, "-m", "mgc", "recognize", PICK_UP, *actions, "--format", "json"],
                          capture_output=True, text=True, timeout=120, check=True)
    return [json.loads(line) for line in proc.stdout.splitlines()]


SEED = "move to the block\nsearch the block\nfinish picking up the block\n"


def test_repl_script_of_the_seeds_pick_up_half_operator_half_robot():
    _, events, _ = teleop(stdin=SEED)
    assert {e["event"] for e in events} <= set(EVENTS)
    actions = of(events, "action")
    assert [(a["action"], a["origin"], a["status"]) for a in actions] == [
        ("GO_TO(block1)", "operator", "ok"), ("SEARCH(block1)", "operator", "ok"),
        ("MOVE_HAND_TO(block1)", "robot", "ok"), ("CLOSE_FINGERS(block1)", "robot", "ok"),
        ("MOVE_HAND_UP(block1)", "robot", "ok")]
    reports = [r for r in of(events, "report") if not r.get("final")]
    expected = recognize_json(*(a["action"] for a in actions))
    fields = ("step", "observed", "rejected", "completed", "pending", "explanations", "approximate", "sentences")
    assert [{k: r[k] for k in fields} for r in reports] == expected
    assert [e["text"] for e in of(events, "command")] == SEED.splitlines()
    assert of(events, "reading")[0]["logical_form"] == "GO_TO(the(block))"


def test_a_rejected_command_is_an_error_event_and_the_session_goes_on():
    _, events, _ = teleop(stdin="pick up the banana\nsearch the block\n")
    errors = of(events, "error")
    assert errors and errors[0]["code"] == "E601" and "banana" in errors[0]["message"]
    assert of(events, "action")[0]["action"] == "SEARCH(block1)"


def test_stop_mid_motion_through_the_repl():
    _, events, _ = teleop(stdin="pick up the block\n@1.5 stop\n")
    stopped = of(events, "stopped")[0]
    assert stopped["interrupted"] == "GO_TO(block1)" and stopped["time"] == pytest.approx(1.5, abs=0.02)
    assert of(events, "action") == []
    assert of(events, "report")[-1]["final"]


def test_the_link_at_30_percent_drop_and_500_ms_loses_no_report():
    _, events, _ = teleop("--latency", "500", "--jitter", "100", "--drop", "0.3", "--seed", "7",
                          "--outage", "3:6", stdin=SEED)
    links = of(events, "link")
    assert links[0]["state"] == "up" and links[-1]["state"] == "closed"
    assert "down" in [e["state"] for e in links]          # the outage was seen by the operator
    reports = [r for r in of(events, "report") if not r.get("final")]
    assert [r["step"] for r in reports] == [1, 2, 3, 4, 5]      # complete, in order, no duplicates
    assert len(of(events, "action")) == 5
    times = [e["time"] for e in events if e["event"] != "link"]
    assert times == sorted(times)
    closed = links[-1]
    assert 0 < closed["bytes_per_report"] and closed["joint_stream_bytes"] > 20 * closed["bytes_per_report"]


def test_log_and_replay_reach_the_same_world(tmp_path):
    log = tmp_path / "session.jsonl"
    _, events, _ = teleop("--log", str(log), "--latency", "200", "--drop", "0.2",
                          stdin="pick up the block\n@0.7 stop\nmove to the block\ncontinue\n")
    logged = [json.loads(line) for line in log.read_text().splitlines()]
    assert logged == events
    proc = subprocess.run([sys.executable, "-m", "mgc", "teleop", PICK_UP, "--replay", str(log), "--format", "json"],
                          capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    replayed = [json.loads(line) for line in proc.stdout.splitlines()]
    assert of(replayed, "report")[-1]["world"] == of(events, "report")[-1]["world"]
    assert [a["action"] for a in of(replayed, "action")] == [a["action"] for a in of(events, "action")]


def test_replay_refuses_a_broken_log_and_a_different_world(tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"event": "command", "time": 0, "text": "search the block"}\nnot json\n')
    proc = subprocess.run([sys.executable, "-m", "mgc", "teleop", PICK_UP, "--replay", str(bad)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and f"{bad}:2" in proc.stdout + proc.stderr and "Traceback" not in proc.stderr
    lied = tmp_path / "lied.jsonl"
    lied.write_text('{"event": "command", "time": 0, "text": "search the block"}\n'
                    '{"event": "report", "time": 1, "final": true, "world": {"q": [], "objects": {}, "grasped": null}}\n')
    proc = subprocess.run([sys.executable, "-m", "mgc", "teleop", PICK_UP, "--replay", str(lied), "--format", "json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and of([json.loads(x) for x in proc.stdout.splitlines()], "error")[-1]["code"] == "E979"


@pytest.mark.parametrize("option", [["--drop", "1"], ["--latency", "-5"], ["--outage", "5:2"], ["--drop", "x"]])
def test_bad_link_options_are_refused(option):
    proc = subprocess.run([sys.executable, "-m", "mgc", "teleop", PICK_UP, "--repl", *option],
                          input="", capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


# ------------------------------------------------------------------------------------------------ the link alone

from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), drop=st.floats(0, 0.6), latency=st.floats(0, 1.0), jitter=st.floats(0, 0.5),
       sends=st.lists(st.tuples(st.sampled_from(["operator", "robot"]), st.floats(0, 20)), max_size=40),
       outage=st.tuples(st.floats(0, 10), st.floats(0, 5)))
def test_link_delivers_every_message_once_in_order(seed, drop, latency, jitter, sends, outage):
    got = {"operator": [], "robot": []}
    start, length = outage
    link = Link(LinkSettings(latency, jitter, drop, seed, ((start, start + length),) if length else ()),
                got["robot"].append, got["operator"].append)
    sent = {"operator": [], "robot": []}
    now = 0.0
    for k, (end, at) in enumerate(sorted(sends, key=lambda x: x[1])):
        while now < at:
            now += 0.05
            link.advance(now)
        message = {"n": k, "from": end}
        link.send(end, message)
        sent[end].append(message)
    for _ in range(100_000):                # simulated time: a few hundred seconds at most
        if link.quiet:
            break
        now += 0.05
        link.advance(now)
    assert link.quiet
    assert got["robot"] == sent["operator"] and got["operator"] == sent["robot"]
