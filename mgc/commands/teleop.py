"""``mgc teleop FILE.mg``: the seed's live loop — a web console (default) or a REPL (`--repl`) on one session.

The operator commands at any level of the task hierarchy; the robot plans, acts on the simulated arm and reports
in the domain's controlled language (`mgc.teleop`). ``--latency/--jitter/--drop/--outage`` put a simulated link
between operator and robot. ``--log`` records every event as JSON lines, ``--replay`` replays a log's commands
to the same final world. Exit 0 at the end of input (errors in commands are events, not failures); 1 on a bad
file, scene, option or log, or when a replay ends in a different world.
"""
from __future__ import annotations

import argparse
import sys
from contextlib import ExitStack


from mgc.commands._args import output_path, port, positive_int


def _milliseconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected milliseconds, got {text!r}") from None
    if not 0 <= value <= 600_000:
        raise argparse.ArgumentTypeError(f"expected 0 to 600000 ms, got {text}")
    return value / 1000.0


def _probability(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a probability, got {text!r}") from None
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"expected a drop probability in [0, 1), got {text}")
    return value


def _outage(text: str) -> tuple[float, float]:
    start, _, end = text.partition(":")
    try:
        a, b = float(start), float(end)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:END in seconds, got {text!r}") from None
    if not 0 <= a < b:
        raise argparse.ArgumentTypeError(f"expected 0 <= START < END, got {text}")
    return a, b


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text}")
    return value


def register(subparsers) -> None:
    p = subparsers.add_parser("teleop", help="the live teleoperation loop: web console or REPL",
                              description="Command the simulated arm at any level of the task hierarchy; it "
                                          "plans, acts and reports back in the controlled language. Serves a "
                                          "web console on 127.0.0.1, or reads commands with --repl.")
    p.add_argument("file", metavar="FILE.mg")
    p.add_argument("--scene", metavar="SCENE.json", help="object positions (default as for mgc run)")
    p.add_argument("--repl", action="store_true", help="read commands from stdin instead of serving the console")
    p.add_argument("--format", choices=("text", "json"), default="text", help="REPL output (json: one event a line)")
    p.add_argument("--log", type=output_path, metavar="SESSION.jsonl", help="record every event as JSON lines")
    p.add_argument("--replay", metavar="SESSION.jsonl", help="replay a log's commands and check the final world")
    clock = p.add_mutually_exclusive_group()
    clock.add_argument("--realtime", dest="realtime", action="store_true", default=None,
                       help="REPL: run in real time, lines sent as read (default on a terminal)")
    clock.add_argument("--script", dest="realtime", action="store_false",
                       help="REPL: simulated time, each line once the robot is idle (default from a pipe)")
    p.add_argument("--speed", type=_seconds, default=1.0, metavar="X", help="real-time speed factor (default 1)")
    link = p.add_argument_group("simulated link between operator and robot")
    link.add_argument("--latency", type=_milliseconds, default=None, metavar="MS", help="one-way delay")
    link.add_argument("--jitter", type=_milliseconds, default=None, metavar="MS", help="± uniform delay variation")
    link.add_argument("--drop", type=_probability, default=None, metavar="P", help="packet loss probability")
    link.add_argument("--outage", type=_outage, action="append", default=[], metavar="START:END",
                      help="the link is down from START to END seconds of session time (repeatable)")
    link.add_argument("--seed", type=int, default=0, help="random seed of the link (default 0)")
    web = p.add_argument_group("web console")
    web.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1: this machine only)")
    web.add_argument("--port", type=port, default=None, help="port (default: a free one)")
    limits = p.add_argument_group("limits")
    limits.add_argument("--time-limit", type=_seconds, default=None, metavar="S",
                        help="seconds one command may spend in the parser and planner (default 10)")
    limits.add_argument("--max-command-length", type=positive_int, default=None, metavar="N",
                        help="most characters of one command (default 500)")
    p.set_defaults(func=run)


def _link_settings(args: argparse.Namespace):
    from mgc.teleop import LinkSettings

    if args.latency is None and args.jitter is None and args.drop is None and not args.outage:
        return None
    return LinkSettings(args.latency or 0.0, args.jitter or 0.0, args.drop or 0.0, args.seed, tuple(args.outage))


def run(args: argparse.Namespace) -> int:
    from mgc.teleop import (Bridge, DELIBERATION_TIME, MAX_COMMAND_LENGTH, Printer, open_session, read_log, replay,
                            run_lines, stdin_lines)

    limits = dict(time_limit=args.time_limit or DELIBERATION_TIME,
                  max_command_length=args.max_command_length or MAX_COMMAND_LENGTH)
    with ExitStack() as stack:
        log = stack.enter_context(open(args.log, "w", encoding="utf-8")) if args.log else None
        printer = Printer(sys.stdout, args.format, log)
        if args.replay:
            events = read_log(args.replay)
            session = open_session(args.file, args.scene, on_event=printer, **limits)
            stack.callback(session.close)
            replay(session, events)
            logged = next((e.get("world") for e in reversed(events) if e.get("event") == "report" and e.get("final")),
                          None)
            world = session.world.snapshot()
            if logged is not None and logged != world:
                printer({"event": "error", "time": round(session.time, 6), "id": None, "code": "E979",
                         "message": "the replay ends in a different world than the log",
                         "notes": [f"logged: {logged}", f"replayed: {world}"]})
                return 1
            return 0
        session = open_session(args.file, args.scene, **limits)
        stack.callback(session.close)
        if args.repl:
            bridge = Bridge(session, printer, _link_settings(args))
            realtime = sys.stdin.isatty() if args.realtime is None else args.realtime
            run_lines(bridge, stdin_lines(), realtime=realtime, speed=args.speed)
            return 0
        from mgc.teleop import serve_console

        return serve_console(session, args.file, host=args.host, port=args.port, link=_link_settings(args),
                             log=printer, speed=args.speed)
