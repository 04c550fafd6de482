"""The REPL: `mgc teleop FILE.mg --repl` — operator lines on stdin, the session's events on stdout.

``--format json`` prints one JSON object per event and line (docs/cli.md lists the fields); ``text`` prints a
line or a few per event, for a person. ``--log FILE`` writes the same JSON lines to a file as they arrive (each
line flushed, so a crash keeps what happened); ``--replay FILE`` feeds a log's commands to a fresh session at the
session times they were read and prints the new events (`mgc.teleop.bridge.replay`).

On a terminal the session runs in real time and lines are sent as they are typed (a ``stop`` lands mid-motion);
from a pipe or file it runs on simulated time as a script (`mgc.teleop.bridge.run_script`: each line waits for
the robot to be idle, ``@S line`` is sent S seconds after the previous line).
"""
from __future__ import annotations

import json
import sys
import threading
from typing import Callable, IO, Iterable

from dsl.core import MgError, Span, error, os_error_text
from dsl.frontend import decode_source, normalize_line_ends

from mgc.teleop.bridge import Bridge, WallClock, run_script


def format_event(event: dict) -> str:
    """An event as text for a person (one or a few lines)."""
    kind = event.get("event")
    t = f"{event.get('time', 0.0):7.2f}"
    if kind == "command":
        return f"{t} > {event['text']}"
    if kind == "reading":
        extra = f" (reading {event['reading']} of {event['readings']})" if event.get("readings", 1) > 1 else ""
        return f"{t}   reading: {event['logical_form']}{extra}"
    if kind == "question":
        return "\n".join([f"{t} ? {event['question']}"] + [f"          {n}. {c}" for n, c in
                                                            enumerate(event["choices"], start=1)])
    if kind == "plan":
        text = f"{t}   plan: {' '.join(event['actions'])}"
        if event.get("done"):
            text += f"  (finishing {event['goal']}; done: {' '.join(event['done'])})"
        return text
    if kind == "action":
        note = f" — {event['message']}" if event.get("message") else ""
        return f"{t}   {event['action']} {event['status']} ({event['origin']}){note}"
    if kind == "report" and event.get("final"):
        world = event.get("world", {})
        where = ", ".join(f"{n} at ({', '.join(f'{v:.3f}' for v in xyz)})" for n, xyz in world.get("objects", {}).items())
        held = f"; holding {world['grasped']}" if world.get("grasped") else ""
        return f"{t}   end of session: {where}{held}"
    if kind == "report":
        return f"{t}   robot: {' '.join(event.get('sentences') or ['(nothing to report)'])}"
    if kind == "stopped":
        what = f"stopped {event['interrupted']}" if event.get("interrupted") else "stopped (nothing was moving)"
        if event.get("dropped"):
            what += f"; not executed: {' '.join(event['dropped'])}"
        return f"{t}   {what}"
    if kind == "error":
        lines = [f"{t}   error[{event['code']}]: {event['message']}"]
        lines.extend(f"          note: {n}" for n in event.get("notes", ()))
        return "\n".join(lines)
    if kind == "link":
        if event["state"] == "closed":
            return (f"{t}   link closed: {event['reports']} reports, {event['bytes_per_report']} bytes each; "
                    f"streaming the joints would have been {event['joint_stream_bytes']} bytes")
        return f"{t}   link {event['state']}"
    return f"{t}   {json.dumps(event)}"


class Printer:
    """Writes each event to `out` (text or JSON lines) and to the log, flushing every line."""

    def __init__(self, out: IO[str], fmt: str = "text", log: IO[str] | None = None):
        self.out, self.fmt, self.log = out, fmt, log
        self.lock = threading.Lock()
        self.errors = 0

    def __call__(self, event: dict) -> None:
        line = json.dumps(event, ensure_ascii=False)
        with self.lock:
            if event.get("event") == "error":
                self.errors += 1
            self.out.write((line if self.fmt == "json" else format_event(event)) + "\n")
            self.out.flush()
            if self.log is not None:
                self.log.write(line + "\n")
                self.log.flush()


def run_lines(bridge: Bridge, lines: Iterable[str], *, realtime: bool, speed: float = 1.0) -> None:
    """Send the operator's lines: as a script on simulated time, or as typed, in real time."""
    if not realtime:
        run_script(bridge, lines)
        bridge.close()
        return
    clock = WallClock(bridge, speed).start()
    try:
        for line in lines:
            if line.strip() and not line.lstrip().startswith("#"):
                clock.submit(line.rstrip("\r\n"))
        _wait_settled(bridge, clock)
        with clock.lock:
            bridge.session.final_report()
        _wait_settled(bridge, clock)
    finally:
        clock.stop()
    if clock.errors:
        raise clock.errors[0]
    bridge.close()


def _wait_settled(bridge: Bridge, clock: WallClock) -> None:
    """End of input: let the robot finish and the link settle."""
    while True:
        with clock.lock:
            if bridge.settled or clock.errors:
                return
        threading.Event().wait(0.02)


def read_log(path: str) -> list[dict]:
    """The events of a ``--log`` file; MgError located at the line that is not an event (E978), at the byte
    that is not UTF-8 (E006), or naming the file it cannot read (E978)."""
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except OSError as exc:
        raise MgError(error("E978", f"cannot read the log: {os_error_text(exc)}", Span.unknown(path))) from None
    text, problems = decode_source(data, path)
    if text is None:
        raise MgError(problems)

    def fail(number: int, message: str) -> MgError:
        return MgError(error("E978", message, Span(path, number, 1, number, 2)))

    events = []
    for number, line in enumerate(normalize_line_ends(text).split("\n"), start=1):
        if not line.strip():
            continue
        try:
            event = json.loads(line)
        except ValueError as exc:
            if number == 1 and exc.pos == 0:     # not a log at all: the whole file (none of its lines shown)
                raise MgError(error("E978", f"not a session log: {exc.msg}", Span.unknown(path))) from None
            raise fail(number, f"not a JSON line ({exc.msg})") from None
        except RecursionError:
            raise fail(number, "a JSON line nested too deep") from None
        if not isinstance(event, dict) or "event" not in event:
            raise fail(number, 'not an event (an object with "event")')
        if event["event"] == "command" and not (isinstance(event.get("text"), str)
                                                and isinstance(event.get("time"), (int, float))):
            raise fail(number, 'a command event needs "text" and "time"')
        events.append(event)
    return events


def stdin_lines() -> Iterable[str]:
    """Lines of stdin as they come (not buffered ahead: a terminal's lines are sent when typed). Bytes that are
    not UTF-8 (which stdin passes on as lone surrogates) become U+FFFD, so that the parser reports the word
    they are in rather than the link failing to encode it."""
    for line in iter(sys.stdin.readline, ""):
        yield line.encode("utf-8", "surrogateescape").decode("utf-8", "replace") if _has_surrogates(line) else line


def _has_surrogates(text: str) -> bool:
    try:
        text.encode("utf-8")
        return False
    except UnicodeEncodeError:
        return True
