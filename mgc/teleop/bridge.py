"""Operator ⇄ link ⇄ session: the wiring every front end (REPL, web console, replay) shares, and its clocks.

`Bridge` puts a `Link` between the operator and the `Session`: the operator's lines go out as link messages
and reach `Session.receive` when they arrive; the session's events go back as compact JSON messages and reach
the operator's callback in order, each once. The operator's end also watches the link and emits its own
``link`` events: when it goes down or comes back, and a closing one with the bandwidth figures (bytes per report
message against streaming the joint state at the control rate for as long).

Two drivers: `run_script` on simulated time (a line is sent once the robot is idle and every message has been
acknowledged, or, written ``@S line``, S seconds after the previous line — tests and scripted sessions, never
sleeping), and `WallClock` in real time for a person at the keyboard or in the browser.
"""
from __future__ import annotations

import json
import re
import threading
import time
from typing import Callable, Iterable

from mgc.teleop.engine import Session
from mgc.teleop.link import Link, LinkSettings

MAX_SCRIPT_WAIT = 3600.0
"""Session seconds a script waits for the robot to be idle and the link quiet before it gives up (E978)."""

_AT = re.compile(r"^@(\d+(?:\.\d*)?)\s+(.*)$")


class Bridge:
    """One session behind one link, seen from the operator's end (see the module docstring)."""

    def __init__(self, session: Session, on_event: Callable[[dict], None], settings: LinkSettings | None = None):
        self.session = session
        self.on_event = on_event
        self.settings = settings or LinkSettings()
        self.simulated = settings is not None
        self.link = Link(self.settings, self._to_robot, self._to_operator)
        self.session.on_event = self._from_robot
        self.up = True
        self.reports = [0, 0, 0]                 # report messages, their bytes, the bytes of their sentences
        self.started = self.session.time
        if self.simulated:
            s = self.settings
            self.on_event({"event": "link", "time": 0.0, "state": "up", "latency": s.latency, "jitter": s.jitter,
                           "drop": s.drop})

    # ------------------------------------------------------------------------------------------ traffic

    def send(self, text: object) -> None:
        """The operator sends a message (its command text; a client's raw value is passed on as it is)."""
        self.link.send("operator", text if isinstance(text, str) else {"raw": _jsonable(text)})

    def _to_robot(self, message: object) -> None:
        self.session.receive(message["raw"] if isinstance(message, dict) and "raw" in message else message)

    def _from_robot(self, event: dict) -> None:
        size = self.link.send("robot", event)
        if event["event"] == "report":
            self.reports[0] += 1
            self.reports[1] += size
            self.reports[2] += len(" ".join(event.get("sentences", ())).encode("utf-8"))

    def _to_operator(self, message: object) -> None:
        self.on_event(message)

    def advance(self, now: float) -> None:
        """The link's clock to `now`; a change of the link's state becomes a ``link`` event."""
        self.link.advance(now)
        up = self.link.up("operator")
        if self.simulated and up != self.up:
            self.up = up
            self.on_event({"event": "link", "time": round(now, 6), "state": "up" if up else "down",
                           "unacked": self.link.unacked("operator")})

    @property
    def settled(self) -> bool:
        """The robot is idle and every message has been delivered and acknowledged."""
        return self.session.idle and self.link.quiet

    def close(self) -> dict:
        """The closing ``link`` event: messages, packets and bytes each way, bytes per report message (and of its
        sentences alone), and what streaming the joint state (8-byte floats at the control rate) would have cost
        for the same time."""
        s = self.session
        duration = s.time - self.started
        dof = s.world.sim.model.dof
        stream = int(round(duration * s.rate)) * dof * 8
        reports, report_bytes, sentence_bytes = self.reports
        event = {"event": "link", "time": round(s.time, 6), "state": "closed", "stats": self.link.stats(),
                 "reports": reports, "bytes_per_report": round(report_bytes / reports, 1) if reports else 0.0,
                 "sentence_bytes_per_report": round(sentence_bytes / reports, 1) if reports else 0.0,
                 "joint_stream_bytes": stream, "duration": round(duration, 6)}
        if self.simulated:
            self.on_event(event)
        return event


def _jsonable(value: object) -> object:
    try:
        json.dumps(value)
        return value
    except (TypeError, ValueError):          # not data: it arrives as a malformed message, never as text
        return {"unserializable": type(value).__name__}


# ---------------------------------------------------------------------------------------------- drivers


def step_once(bridge: Bridge) -> None:
    """One tick on simulated time: the link to the session's clock, then one session step (waiting, without
    advancing the clock, while deliberation runs elsewhere)."""
    session = bridge.session
    bridge.advance(session.time)
    while not session.step():
        time.sleep(0.001)
        bridge.advance(session.time)


def run_script(bridge: Bridge, lines: Iterable[str], on_error: Callable[[dict], None] | None = None) -> None:
    """Send the lines on simulated time (see the module docstring), then wait until everything has settled."""
    session = bridge.session
    last = session.time
    for raw in lines:
        line = raw.rstrip("\r\n")
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        at = _AT.match(line.strip())
        if at:
            due = last + float(at.group(1))
            while session.time + 1e-9 < due:
                step_once(bridge)
            line = at.group(2)
        else:
            _settle(bridge, on_error)
        bridge.send(line)
        last = session.time
        step_once(bridge)
    _settle(bridge, on_error)
    session.final_report()
    _settle(bridge, on_error)


def _settle(bridge: Bridge, on_error) -> None:
    session = bridge.session
    start = session.time
    while not bridge.settled:
        if session.time - start > MAX_SCRIPT_WAIT:
            event = {"event": "error", "time": round(session.time, 6), "id": None, "code": "E978",
                     "message": f"nothing settled within {MAX_SCRIPT_WAIT:g} s of session time",
                     "notes": [f"{bridge.link.unacked('operator')} command(s) and {bridge.link.unacked('robot')} "
                               "event(s) unacknowledged"]}
            (on_error or bridge.on_event)(event)
            return
        step_once(bridge)


def replay(session: Session, events: Iterable[dict]) -> None:
    """Feed a logged session's commands to `session` at the session times they were read, then run until idle:
    the same commands at the same times give the same world (deliberation and motion are deterministic)."""
    due = sorted(((float(e["time"]), i, e["text"]) for i, e in enumerate(events) if e.get("event") == "command"),
                 key=lambda x: (x[0], x[1]))
    k = 0
    while k < len(due) or session.busy:
        while k < len(due) and due[k][0] <= round(session.time, 6) + 1e-9:
            session.receive(due[k][2])
            k += 1
        if not session.step():
            time.sleep(0.001)
    session.final_report()


class WallClock:
    """Drive a bridge in real time on a thread: ticks at the control rate, the link on the wall clock.

    `submit` may be called from any thread (the web console's callbacks, a stdin reader)."""

    def __init__(self, bridge: Bridge, speed: float = 1.0, on_tick: Callable[[], None] | None = None):
        self.bridge = bridge
        self.speed = speed
        self.on_tick = on_tick
        self.lock = threading.RLock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="mgc-teleop-control", daemon=True)
        self.errors: list[BaseException] = []

    def start(self) -> "WallClock":
        self._thread.start()
        return self

    def submit(self, text: object) -> None:
        with self.lock:
            self.bridge.send(text)

    def _run(self) -> None:
        session = self.bridge.session
        dt = 1.0 / session.rate / self.speed
        t0 = time.monotonic()
        next_tick = t0
        try:
            while not self._stop.is_set():
                with self.lock:
                    self.bridge.advance((time.monotonic() - t0) * self.speed)
                    moved = session.step()
                if moved and self.on_tick is not None:
                    self.on_tick()
                next_tick += dt
                pause = next_tick - time.monotonic()
                if pause > 0:
                    time.sleep(pause)
                elif pause < -0.5:                  # fell behind (a motion was being computed): do not race
                    next_tick = time.monotonic()
        except BaseException as exc:            # reported by the front end; the thread must not die silently
            self.errors.append(exc)
            raise

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5)
