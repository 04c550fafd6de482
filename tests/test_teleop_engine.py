"""The teleoperation session (seed 000, Sections III.A–B and VIII; DESIGN.md "The teleoperation loop"), through its
Python API on simulated time: mixed initiative, stop, questions, bad messages, memory, replay."""
from __future__ import annotations

import gc
import tracemalloc

import numpy as np
import pytest

import dsl
import grammars
from kinematics import load_scene, load_urdf, make_simulation
from mgc.run import find_scene, motion_registry
from mgc.teleop import EVENTS, Bridge, LinkSettings, Session, World, replay, run_script

PICK_UP = grammars.path("pick_up.mg")
TABLETOP = grammars.path("tabletop.mg")


@pytest.fixture(scope="module")
def sims():
    """One simulation per domain for the module (a session's World sets the object poses before each motion)."""
    cache = {}

    def get(path):
        if path not in cache:
            scene = load_scene(find_scene(path))
            cache[path] = make_simulation(scene, load_urdf(scene.robot))
        return cache[path]
    return get


@pytest.fixture
def session(sims):
    """A factory: a fresh session (and its event list) on a domain file."""
    made = []

    def make(path=PICK_UP, domain=None):
        events: list[dict] = []
        s = Session(domain or dsl.load(path), World(sims(path), motion_registry()), events.append)
        made.append(s)
        return s, events
    yield make
    for s in made:
        s.close()


def say(s: Session, *lines: str) -> None:
    for line in lines:
        s.receive(line)
        s.run_until_idle()


def of(events, kind):
    return [e for e in events if e["event"] == kind]


def test_section_III_A_pick_up_half_by_the_operator_finished_by_the_robot(session):
    s, events = session()
    say(s, "move to the block", "search the block", "finish it")
    actions = [(e["action"], e["origin"], e["status"]) for e in of(events, "action")]
    assert actions == [("GO_TO(block1)", "operator", "ok"), ("SEARCH(block1)", "operator", "ok"),
                       ("MOVE_HAND_TO(block1)", "robot", "ok"), ("CLOSE_FINGERS(block1)", "robot", "ok"),
                       ("MOVE_HAND_UP(block1)", "robot", "ok")]
    finish = of(events, "plan")[-1]
    assert finish["done"] == ["GO_TO(block1)", "SEARCH(block1)"] and finish["goal"] == "pick_up(block1)"
    last = of(events, "report")[-1]
    assert [c["task"] for c in last["completed"] if c["goal"]] == ["PickUp(block1)"] and last["pending"] == []
    assert last["sentences"] == ["I have done: pick up the block."]
    # one world across the commands: the block went up with the hand, by the lift height
    start = load_scene(find_scene(PICK_UP)).objects["block1"].pose[:3, 3]
    lifted = np.asarray(s.world.state.objects["block1"])[:3, 3]
    assert s.world.state.grasped == "block1"
    assert lifted[2] - start[2] == pytest.approx(s.world.sim.settings.lift, abs=0.01)
    assert {e["event"] for e in events} <= set(EVENTS)


def test_finish_picking_up_the_block_names_the_goal_and_redoes_nothing(session):
    s, events = session()
    say(s, "move to near the block", "finish picking up the block")
    actions = [e["action"] for e in of(events, "action")]
    assert actions == ["GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)",
                       "MOVE_HAND_UP(block1)"]
    assert of(events, "plan")[-1]["done"] == ["GO_TO(block1)"]


def test_stop_halts_within_one_tick_and_continue_finishes_the_goal(session):
    s, events = session()
    s.receive("pick up the block")
    for _ in range(100):                                # one second into GO_TO
        s.step()
    moving = s.motion
    assert moving is not None and moving.action == ("GO_TO", ("block1",))
    q_then = moving.q().copy()
    s.receive("stop")
    s.step()
    stopped = of(events, "stopped")[-1]
    assert stopped["interrupted"] == "GO_TO(block1)" and "MOVE_HAND_UP(block1)" in stopped["dropped"]
    assert np.array_equal(s.world.state.q, q_then)      # not one tick more
    assert s.idle and of(events, "action") == []        # GO_TO did not complete, nothing was observed
    s.run_until_idle()
    assert np.array_equal(s.world.state.q, q_then)
    say(s, "continue")
    assert [e["action"] for e in of(events, "action")][-1] == "MOVE_HAND_UP(block1)"
    assert [c["task"] for c in of(events, "report")[-1]["completed"] if c["goal"]] == ["PickUp(block1)"]


def test_ambiguous_noun_phrase_is_a_question_the_operator_answers(session):
    s, events = session(TABLETOP)
    say(s, "pick up the red block")
    question = of(events, "question")[-1]
    assert question["choices"] == ["red_big", "red_small"] and of(events, "plan") == []
    say(s, "7")
    assert of(events, "error")[-1]["code"] == "E976" and s.question is not None
    say(s, "red_small")
    assert of(events, "plan")[-1]["actions"][0] == "GO_TO(red_small)"
    assert of(events, "action")[-1]["action"] == "MOVE_HAND_UP(red_small)"


def test_two_readings_are_a_question(session, tmp_path):
    path = tmp_path / "pick_up.mg"        # the shipped scene is found by the file's name
    path.write_text(PICK_UP.read_text() + '\nlexicon\n  "get" : S/NP := \\x. GO_TO(x)\n'
                    '  "get" : S/NP := \\x. pick_up(x)\n')
    s, events = session(PICK_UP, dsl.load(path))
    say(s, "get the block")
    question = of(events, "question")[-1]
    assert len(question["choices"]) == 2 and "GO_TO" in question["choices"][0]
    say(s, "the second")
    assert of(events, "reading")[-1]["logical_form"] == "pick_up(the(block))"
    assert len(of(events, "action")) == 5


def test_equally_probable_goals_make_finish_ask(session):
    s, events = session(TABLETOP)
    say(s, "move to the big red block", "search the big red block", "finish it")
    question = of(events, "question")[-1]
    assert sorted(question["choices"]) == ["fetch(red_big)", "pick_up(red_big)"]
    say(s, str(question["choices"].index("pick_up(red_big)") + 1))
    assert [e["action"] for e in of(events, "action")][2:] == ["MOVE_HAND_TO(red_big)", "CLOSE_FINGERS(red_big)",
                                                               "MOVE_HAND_UP(red_big)"]


@pytest.mark.parametrize("message, code", [
    (123, "E971"), (None, "E971"), ({"text": 5}, "E971"), ({"cmd": "pick up"}, "E971"), ([1, 2], "E971"),
    ("x" * 501, "E970"), ("pick up\x00 the block", "E970"), ("   ", "E970"),
    ("__import__('os').system('true')", "E601"), ("pick up the the block", "E602"),
])
def test_malformed_messages_are_answered_with_an_error_and_the_session_goes_on(session, message, code):
    s, events = session()
    s.receive(message)
    s.run_until_idle()
    assert {e["code"] for e in of(events, "error")} == {code}
    say(s, "search the block")
    assert of(events, "action")[-1]["status"] == "ok"


@pytest.mark.slow
def test_a_thousand_commands_without_memory_growth(session):
    s, events = session(TABLETOP)
    events_seen = [0]
    s.on_event = lambda e: events_seen.__setitem__(0, events_seen[0] + 1)   # keep nothing
    script = ["pick up the red block", "pick up the glass", "3", "finish it", "stop",
              "pick up the the block", "red_big", "move to the blue block", "stop", "2"] * 2
    script[-1] = "search the blue block"

    def run(n):
        for i in range(n):
            s.receive(script[i % len(script)])
            s.run_until_idle()

    run(200)
    gc.collect()
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    run(800)
    gc.collect()
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    growth = sum(stat.size_diff for stat in after.compare_to(before, "filename"))
    assert events_seen[0] > 2000
    # what a session must keep grows with what it executed (the history, the recognizer's observations), a few
    # hundred bytes per executed action; nothing per command on top of that
    executed = len(s.history)
    print(f"memory growth over 800 commands: {growth} bytes, {executed} actions executed")
    assert growth < 64_000 + 2_000 * executed, f"{growth} bytes more after 800 commands ({executed} executed)"


def test_log_and_replay_give_the_same_world(session):
    s, events = session()
    bridge = Bridge(s, events.append, LinkSettings(latency=0.2, jitter=0.05, drop=0.2, seed=3))
    run_script(bridge, ["pick up the block", "@0.8 stop", "move to the block", "search the block", "continue"])
    logged = [e for e in events]
    again, replayed = session()
    replay(again, logged)
    assert again.world.snapshot() == s.world.snapshot()
    final = [e for e in replayed if e.get("final")][-1]
    assert final["world"] == [e for e in logged if e.get("final")][-1]["world"]
    strip = lambda evs: [(e["action"], e["status"], e["start"], e["end"]) for e in of(evs, "action")]
    assert strip(replayed) == strip(logged)


SLOW = """domain slow
types thing
objects """ + "; ".join(f"o{i}: thing" for i in range(1, 201)) + """
predicates done(x: thing), p, q
init q
operator MARK(x: thing)
  pre not done(x)
  add done(x)
operator FLIP
  pre q
  add p
  del q
operator FINISH
  pre p, q
task all
method m_more = all vars y: thing pre not done(y):
  m: MARK(y), a: all
  order m < a
method m_end = all:
  f: FLIP, g: FINISH
  order f < g
categories S
lexicon
  "do everything" : S := all
"""
"""A domain that no reachability analysis refutes (FINISH is reachable when deletes are ignored) and whose
search orders 200 objects' marks until its node limit: seconds of planning, far past the time limit."""


def test_a_command_past_the_time_limit_is_abandoned_and_the_worker_restarted(tmp_path):
    from mgc.teleop import ProcessDeliberator, Request

    path = tmp_path / "slow.mg"
    path.write_text(SLOW)
    deliberator = ProcessDeliberator(str(path), time_limit=0.5)
    try:
        decision = deliberator.submit(Request("command", "do everything")).result()
        assert decision.kind == "error" and decision.errors[0]["code"] == "E972"
        after = deliberator.submit(Request("command", "do nothing")).result()      # a fresh worker answers
        assert after.errors[0]["code"] == "E601"
    finally:
        deliberator.close()


def test_the_repl_in_real_time_sends_lines_as_typed(sims):
    from mgc.teleop import run_lines

    events: list[dict] = []
    s = Session(dsl.load(PICK_UP), World(sims(PICK_UP), motion_registry()), events.append)
    bridge = Bridge(s, events.append)
    run_lines(bridge, ["search the block\n", "move to the block\n"], realtime=True, speed=20.0)
    assert [e["action"] for e in of(events, "action")] == ["SEARCH(block1)", "GO_TO(block1)"]
    assert of(events, "report")[-1]["final"]
    s.close()


def test_a_clients_malformed_message_crosses_the_link_and_comes_back_as_an_error(session):
    s, events = session()
    bridge = Bridge(s, events.append, LinkSettings(latency=0.1, drop=0.2, seed=5))
    for raw in ({"cmd": "pick up"}, [1, 2, 3], 4.5, {"text": ["search"]}, object()):
        bridge.send(raw)
    run_script(bridge, ["search the block"])
    assert [e["code"] for e in of(events, "error")] == ["E971"] * 5
    assert of(events, "action")[-1]["action"] == "SEARCH(block1)"
