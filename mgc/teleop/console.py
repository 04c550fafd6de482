"""The web console: `mgc teleop FILE.mg` serves the session in a browser, on viser (3D scene, GUI, websockets).

The page shows the arm and scene in 3D (`mgc.teleop.scene3d`), updated live while the arm moves; a command box
with completions from the file's lexicon and the session words; for each command its reading (λ-term, and the
derivation in a collapsed folder), its plan, its progress and the robot's reports in controlled language; the
pending goals with their probabilities; the link's state; the open question as one button per choice.

The console is the operator's end of the link (`Bridge`): what it shows arrived over the link, in order. The
3D view is the direct observation channel of the seed's Fig. 2 — the camera, not the link — and is drawn from
the simulation. Security is `mgc.teleop.gate`: 127.0.0.1 unless ``--host``, the session token in the URL, the
console's own Host and Origin only. Nothing typed is executed: it only ever reaches the CCG parser.
"""
from __future__ import annotations

import threading
from collections import deque
from typing import Callable

from mgc.teleop.bridge import Bridge, WallClock
from mgc.teleop.engine import Session
from mgc.teleop.gate import Gate, guarded_serve, new_token
from mgc.teleop.link import LinkSettings
from mgc.teleop.scene3d import SceneView
from mgc.teleop.vocabulary import FINISH_WORDS, STOP_WORDS

MAX_SHOWN_COMMANDS = 12
"""Commands kept on the page (older ones leave it; the log keeps everything)."""

FRAME_TICKS = 3
"""Control ticks between two 3D frames (100 Hz control, about 33 frames a second)."""

MAX_SUGGESTIONS = 12
"""Completions offered for the word being typed."""


def completions(phrases: list[str], text: str, limit: int = MAX_SUGGESTIONS) -> list[str]:
    """Phrases that continue `text`: those starting with its last word(s), as the whole command would read.

    >>> completions(["pick up", "put", "the block", "then"], "robot p")
    ['robot pick up', 'robot put']
    """
    words = text.split(" ")
    out: list[str] = []
    for k in range(min(3, len(words)), 0, -1):
        head, tail = " ".join(words[:-k]), " ".join(words[-k:]).lower()
        for p in phrases:
            if p.startswith(tail) and p != tail:
                option = (head + " " + p).strip()
                if option not in out:
                    out.append(option)
    return out[:limit]


class Console:
    """One session served on viser (see the module docstring); `start()` returns the URL to open."""

    def __init__(self, session: Session, title: str, *, host: str = "127.0.0.1", port: int | None = None,
                 link: LinkSettings | None = None, log: Callable[[dict], None] | None = None, speed: float = 1.0):
        self.session = session
        self.title = title
        self.host = host
        self.port = port or 0
        self.gate = Gate(new_token(), host)
        self.log = log
        self.speed = speed
        self.lock = threading.RLock()
        self._events: deque = deque()
        self.bridge = Bridge(session, self._event, link)
        self.clock: WallClock | None = None
        self.server = None
        self._stopped = threading.Event()
        self._ticks = 0
        self._rows: deque = deque()
        self._by_id: dict = {}
        self._question_buttons: list = []
        phrases = sorted({e.text.lower() for e in session.domain.lexicon} | set(STOP_WORDS) | set(FINISH_WORDS))
        self.phrases = phrases

    # ------------------------------------------------------------------------------------------ serving

    def start(self) -> str:
        import contextlib
        import io

        import viser

        with guarded_serve(self.gate), contextlib.redirect_stdout(io.StringIO()):   # its banner has no token
            self.server = viser.ViserServer(host=self.host, port=self.port, verbose=False)
        self.gate.port = self.server.get_port()
        # viser's share button would tunnel the console to a public relay: not for a robot's console
        self.server.request_share_url = lambda *args, **kwargs: None
        self.server.gui.configure_theme(control_width="large", dark_mode=False, show_logo=False,
                                        show_share_button=False)
        self.server.initial_camera.position = (1.35, -1.05, 0.95)
        self.server.initial_camera.look_at = (0.35, 0.0, 0.15)
        self.server.initial_camera.up = (0.0, 0.0, 1.0)
        self._build_gui()
        self.view = SceneView(self.server, self.session.world.sim)
        self._show_world()
        self.clock = WallClock(self.bridge, self.speed, on_tick=self._tick).start()
        threading.Thread(target=self._pump, name="mgc-teleop-console", daemon=True).start()
        shown = "127.0.0.1" if self.host in ("0.0.0.0", "::", "") else self.host
        return f"http://{shown}:{self.gate.port}/{self.gate.token}/"

    def stop(self) -> None:
        self._stopped.set()
        if self.clock is not None:
            self.clock.stop()
        if self.server is not None:
            self.server.stop()

    def submit(self, text: str) -> None:
        if self.clock is not None and text.strip():
            self.clock.submit(text.strip())

    # ------------------------------------------------------------------------------------------ GUI

    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.add_markdown(f"**mgc teleop** — `{self.title}`")
        self.link_md = gui.add_markdown(self._link_text({"state": "up"}) if self.bridge.simulated else "link: direct")
        self.command = gui.add_text("Command", initial_value="", hint="a command of the file's controlled "
                                    "language, or: stop, finish it, continue, finish COMMAND, an answer's number")
        self.suggest = gui.add_dropdown("Complete", options=["(type to see completions)"])
        send = gui.add_button("Send")
        stop = gui.add_button("Stop", color="red")
        finish = gui.add_button("Finish it")
        self.arm_md = gui.add_markdown("arm: at home")
        self.problem_md = gui.add_markdown("")
        with gui.add_folder("Question", expand_by_default=True, visible=False) as self.question_folder:
            self.question_md = gui.add_markdown("")
        with gui.add_folder("Pending goals"):
            self.goals_md = gui.add_markdown("none")
        self.history = gui.add_folder("Commands")

        busy = threading.Lock()        # a change made here must not echo back (options ⇄ value)

        @self.command.on_update
        def _(_event) -> None:
            if busy.acquire(blocking=False):
                try:
                    options = completions(self.phrases, self.command.value) or ["(no completion)"]
                    self.suggest.options = ["(choose a completion)"] + options
                    self.suggest.value = "(choose a completion)"
                finally:
                    busy.release()

        @self.suggest.on_update
        def _(_event) -> None:
            value = self.suggest.value
            if value and not value.startswith("(") and busy.acquire(blocking=False):
                try:
                    self.command.value = value + " "
                finally:
                    busy.release()

        @send.on_click
        def _(_event) -> None:
            self.submit(self.command.value)
            self.command.value = ""

        stop.on_click(lambda _event: self.submit("stop"))
        finish.on_click(lambda _event: self.submit("finish it"))

    def _event(self, event: dict) -> None:
        """An event arrived at the operator's end (control thread): queue it for the GUI thread."""
        self._events.append(event)
        if self.log is not None:
            self.log(event)

    def _pump(self) -> None:
        while not self._stopped.wait(0.02):
            while self._events:
                try:
                    self._show(self._events.popleft())
                except Exception as exc:        # a display problem must not stop the console: say it
                    self.problem_md.content = f"display error: {exc!r}"

    def _row(self, cid) -> dict:
        row = self._by_id.get(cid)
        if row is None:
            with self.history:
                folder = self.server.gui.add_folder(f"#{cid}", order=-float(cid or 0))
            with folder:
                row = {"folder": folder, "head": self.server.gui.add_markdown(""),
                       "reading": self.server.gui.add_markdown(""),
                       "derivation_folder": self.server.gui.add_folder("derivation", expand_by_default=False,
                                                                       visible=False),
                       "plan": self.server.gui.add_markdown(""), "progress": self.server.gui.add_markdown(""),
                       "reports": self.server.gui.add_markdown(""), "done": 0, "total": 0, "lines": []}
            with row["derivation_folder"]:
                row["derivation"] = self.server.gui.add_markdown("")
            self._by_id[cid] = row
            self._rows.append(cid)
            while len(self._rows) > MAX_SHOWN_COMMANDS:
                old = self._by_id.pop(self._rows.popleft())
                old["folder"].remove()
        return row

    def _show(self, e: dict) -> None:
        kind, cid = e["event"], e.get("id")
        if kind == "link":
            self.link_md.content = self._link_text(e)
            return
        if kind == "report" and e.get("final"):
            return
        if kind == "report":
            pending = e.get("pending", [])
            self.goals_md.content = "\n".join(f"- {p['goal']}: {p['probability']:.0%}" +
                                              (f" — next {', '.join(p['next'])}" if p["next"] else "")
                                              for p in pending) or "none"
        if kind == "question":
            self._ask(e)
        elif kind in ("command", "plan", "stopped"):
            self._clear_question()
        if cid is None and kind == "error":
            self.problem_md.content = f"error[{e['code']}]: {_escape(e['message'])}"
            return
        if cid is None:
            return
        row = self._row(cid)
        if kind == "command":
            row["head"].content = f"**> {_escape(e['text'])}**"
        elif kind == "reading":
            row["reading"].content = f"reading: `{e['logical_form']}`"
            row["derivation"].content = "```\n" + e["derivation"] + "\n```"
            row["derivation_folder"].visible = True
        elif kind == "plan":
            row["total"] += len(e["actions"])
            done = f" (already done: {', '.join(e['done'])})" if e.get("done") else ""
            row["plan"].content = f"plan: {' '.join(e['actions'])}{done}"
        elif kind == "action":
            row["done"] += 1
            row["progress"].content = (f"progress: {row['done']}/{row['total']} — {e['action']} {e['status']} "
                                       f"({e['origin']})")
        elif kind in ("report", "stopped", "error", "question"):
            line = {"report": lambda: "robot: " + " ".join(e.get("sentences") or ["(nothing to report)"]),
                    "stopped": lambda: f"stopped {e.get('interrupted') or '(nothing moving)'}",
                    "error": lambda: f"error[{e['code']}]: {_escape(e['message'])}",
                    "question": lambda: f"question: {_escape(e['question'])}"}[kind]()
            row["lines"] = (row["lines"] + [line])[-6:]
            row["reports"].content = "\n\n".join(row["lines"])

    def _ask(self, e: dict) -> None:
        self._clear_question()
        self.question_md.content = _escape(e["question"])
        with self.question_folder:
            for n, choice in enumerate(e["choices"], start=1):
                button = self.server.gui.add_button(f"{n}. {choice}")
                button.on_click(lambda _event, n=n: self.submit(str(n)))
                self._question_buttons.append(button)
        self.question_folder.visible = True

    def _clear_question(self) -> None:
        for b in self._question_buttons:
            b.remove()
        self._question_buttons.clear()
        self.question_folder.visible = False

    def _link_text(self, e: dict) -> str:
        if e.get("state") == "closed":
            return "link: closed"
        s = self.bridge.settings
        return (f"link: **{e.get('state', 'up')}** — latency {s.latency * 1000:.0f} ± {s.jitter * 1000:.0f} ms, "
                f"drop {s.drop:.0%}" + (f", {e['unacked']} unacknowledged" if e.get("unacked") else ""))

    # ------------------------------------------------------------------------------------------ 3D

    def _tick(self) -> None:
        self._ticks += 1
        if self._ticks % FRAME_TICKS == 0:
            self._show_world()

    def _show_world(self) -> None:
        world, motion = self.session.world, self.session.motion
        q = motion.q() if motion is not None else world.state.q
        self.view.show(q, world.objects_at(motion))
        tcp = world.sim.tcp_pose(q)[:3, 3]
        what = f"moving: {motion.action[0]}({', '.join(motion.action[1])})" if motion is not None else "at rest"
        self.arm_md.content = (f"arm: {what}; TCP at ({tcp[0]:.3f}, {tcp[1]:.3f}, {tcp[2]:.3f}) m; "
                               f"t = {self.session.time:.2f} s")


def _escape(text: str) -> str:
    """Text shown as Markdown is shown, not interpreted: no links, images or HTML from what was typed."""
    return "".join("\\" + c if c in "\\`*_{}[]()#+-.!<>|~" else c for c in text)


def serve_console(session: Session, path: str, *, host: str = "127.0.0.1", port: int | None = None,
                  link: LinkSettings | None = None, log: Callable[[dict], None] | None = None,
                  speed: float = 1.0, out=None) -> int:
    """Serve the console until interrupted (Ctrl-C); prints the URL, with the session token, first."""
    import sys
    import time

    console = Console(session, str(path), host=host, port=port, link=link, log=log, speed=speed)
    url = console.start()
    stream = out or sys.stdout
    stream.write(f"mgc teleop: console at {url}\n(the token in the URL is required; Ctrl-C ends the session)\n")
    stream.flush()
    try:
        while console.clock is not None and not console.clock.errors:
            time.sleep(0.2)
        if console.clock is not None and console.clock.errors:
            raise console.clock.errors[0]
    except KeyboardInterrupt:
        pass
    finally:
        console.stop()
    return 0
