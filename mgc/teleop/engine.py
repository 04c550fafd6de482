"""The teleoperation session (seed 000, Fig. 2): translator, planner, executor and plan recognizer in one loop.

A `Session` holds one `World` (the simulated arm and scene, persisting across commands), the operator's
messages, a queue of commands, the plan being executed, and everything executed so far — by the robot's own
plans and by the operator's direct commands alike — which the recognizer (`dsl.recognize.Recognizer`) reads;
its report goes back after every executed action in the domain's controlled language.

`Session.step()` is one control tick. It first reads the operator's messages in order: ``stop`` acts at once (the
arm halts at the tick reached, the rest of the plan and the queued commands are dropped, the goal stays
pending); an answer resumes the open question; a command or ``finish`` waits in the queue. A command at the head
of the queue is handed to the deliberator (`mgc.teleop.worker`), off the control loop; while it decides, the
session's clock stands still (the arm is at rest: nothing has been planned for it), so a session is a function
of its messages and the session times at which they arrived — `--replay` relies on it. A decision becomes
events: ``reading`` and ``plan``, a ``question`` (the queue waits for the answer; any other command replaces the
question), or ``error``. The plan's actions are then played one at a time: each action's motion is computed from
the current world (`World.plan_motion`, with collision checks) and advanced one tick per step; when it ends it
is committed, recorded, observed by the recognizer and reported (``action`` then ``report``). A failed action
ends its plan.

Events are plain dicts ``{"event": kind, "time": seconds, …}`` handed to the `on_event` callback; their fields
are documented in docs/cli.md (`mgc teleop`). The session keeps no event history of its own.
"""
from __future__ import annotations

import math
from collections import deque
from typing import Callable, Iterable

from dsl.core import Domain, MgError
from dsl.htn import State, apply_action
from dsl.recognize import Recognizer

from mgc.teleop.deliberation import Decision, Request, state_after
from mgc.teleop.vocabulary import MAX_COMMAND_LENGTH, check_length, classify
from mgc.teleop.world import Motion, World
from mgc.teleop.worker import InlineDeliberator, Job

EVENTS = ("command", "reading", "question", "plan", "action", "report", "stopped", "error", "link")
"""The kinds of event a session (and its link) emits, in the order a command usually produces them."""

GOAL_TIE = 1e-9
"""Pending goals whose probabilities differ by less than this are equally probable: "finish it" asks which."""


def _key(name: str) -> str:
    return name.replace("_", "").lower()


def goal_task(domain: Domain, goal: str) -> str | None:
    """The task term a recognized goal stands for: a goal category names the compound task (or operator) whose
    name it is up to case and underscores (``PickUp(block1)`` → ``pick_up(block1)``), the convention the
    recognizer's sentences follow; None when no task has that name.

    >>> import dsl, grammars
    >>> goal_task(dsl.load(grammars.path("pick_up.mg")), "PickUp(block1)")
    'pick_up(block1)'
    """
    name, _, rest = goal.partition("(")
    names = {_key(n): n for n in list(domain.operator_map) + list(domain.task_map)}
    task = names.get(_key(name))
    return None if task is None else f"{task}({rest}" if rest else task


class Session:
    """One operator's session with one robot (see the module docstring)."""

    def __init__(self, domain: Domain, world: World, on_event: Callable[[dict], None], *,
                 deliberator=None, max_command_length: int = MAX_COMMAND_LENGTH):
        self.domain = domain
        self.world = world
        self.on_event = on_event
        self.deliberator = deliberator or InlineDeliberator(domain)
        self.max_command_length = max_command_length
        self.rate = world.sim.settings.rate
        self.ticks = 0
        self.recognizer = Recognizer(domain)
        self.recognition = self.recognizer.initial()
        self.facts: State = state_after(domain, ())
        self.history: list[tuple[str, tuple[str, ...]]] = []
        self._inbox: deque = deque()
        self._queue: deque[tuple[int, Request]] = deque()
        self._job: tuple[int, Job] | None = None
        self._plan: deque[tuple[int, tuple[str, tuple[str, ...]], str]] = deque()
        self._motion: tuple[int, Motion] | None = None
        self._question: tuple[int, tuple] | None = None
        self._commands = 0
        self.intent: tuple[str, ...] = ()
        """The tasks of the last command that asked for a compound task (or of the last finish), until its plan
        has run to the end: what "finish it" resumes after a stop or a failure, before the recognizer's goals."""

    # ------------------------------------------------------------------------------------------ state

    @property
    def time(self) -> float:
        """Session time in seconds: control ticks played (the clock stands still while deliberating)."""
        return self.ticks / self.rate

    @property
    def idle(self) -> bool:
        """Nothing to read, decide or execute (an open question waits for the operator: that is idle too)."""
        return not (self._inbox or self._queue or self._job or self._plan or self._motion)

    @property
    def busy(self) -> bool:
        return not self.idle

    @property
    def motion(self) -> Motion | None:
        return self._motion[1] if self._motion else None

    @property
    def question(self) -> dict | None:
        if self._question is None:
            return None
        cid, (text, choices) = self._question
        return {"id": cid, "question": text, "choices": [c.text for c in choices]}

    def final_report(self) -> None:
        """Emit the closing ``report``: the recognizer's report with ``"final": true`` and the world (joints,
        object positions, what is held), which `--replay` compares."""
        self._emit("report", id=None, final=True, world=self.world.snapshot(), **self.report())

    def report(self) -> dict:
        """The recognizer's report on everything executed so far (`mgc recognize --format json`'s object)."""
        return self.recognizer.report(self.recognition, render=True).to_json()

    # ------------------------------------------------------------------------------------------ input

    def receive(self, message: object) -> None:
        """An operator message: a string, or ``{"text": str}`` from a client. Anything else is answered with an
        error event when it is read; nothing in it is ever executed, commands only reach the CCG parser."""
        self._inbox.append(message)

    def _emit(self, kind: str, **fields) -> None:
        self.on_event({"event": kind, "time": round(self.time, 6), **fields})

    def _error(self, cid: int | None, code: str, message: str, *notes: str) -> None:
        self._emit("error", id=cid, code=code, message=message, notes=list(notes))

    def _read(self, message: object) -> None:
        text = message.get("text") if isinstance(message, dict) else message
        if not isinstance(text, str):
            self._error(None, "E971", "malformed message: expected a command text (a string, or {\"text\": …})",
                        f"got {type(message).__name__}" + (f" with keys {sorted(map(str, message))[:8]}"
                                                           if isinstance(message, dict) else ""))
            return
        self._commands += 1
        cid = self._commands
        problem = check_length(text, self.max_command_length)
        shown = text if problem is None else text[:80] + ("…" if len(text) > 80 else "")
        self._emit("command", id=cid, text=shown)
        if problem is not None:
            self._error(cid, "E970", problem)
            return
        choices = self._question[1][1] if self._question else ()
        said = classify(text, len(choices), [c.text for c in choices])
        if said.kind == "stop":
            self._stop(cid)
        elif said.kind == "answer":
            self._answer(cid, said.choice)
        elif not said.text and said.kind == "command":
            self._error(cid, "E970", "the command is empty")
        else:
            self._question = None
            if said.kind == "finish":
                self._queue.append((cid, Request("finish", said.text)))
            else:
                self._queue.append((cid, Request("command", said.text)))

    def _answer(self, cid: int, choice: int) -> None:
        qid, (_, choices) = self._question
        if not 1 <= choice <= len(choices):
            self._error(cid, "E976", f"choose one of 1–{len(choices)}", *[f"{n}: {c.text}" for n, c in
                                                                            enumerate(choices, start=1)])
            return
        self._question = None
        self._queue.appendleft((qid, choices[choice - 1].resume))

    def _stop(self, cid: int) -> None:
        interrupted = None
        if self._motion is not None:
            _, motion = self._motion
            self.world.interrupt(motion)
            interrupted = _text(motion.action)
            self._motion = None
        dropped = [_text(a) for _, a, _ in self._plan]
        self._plan.clear()
        if self._job is not None:
            self._job[1].cancelled = True
            self._job = None
        dropped_commands = len(self._queue)
        self._queue.clear()
        self._question = None
        self._emit("stopped", id=cid, interrupted=interrupted, dropped=dropped, dropped_commands=dropped_commands)
        self._emit("report", id=cid, **self.report())

    # ------------------------------------------------------------------------------------------ the loop

    def step(self) -> bool:
        """One control tick; False when the clock stood still because deliberation is not done yet."""
        while self._inbox:
            self._read(self._inbox.popleft())
        while True:
            if self._job is not None:
                cid, job = self._job
                if not job.done():
                    return False
                self._job = None
                self._decided(cid, job.result())
                continue
            if self._motion is None and not self._plan and self._queue and self._question is None:
                cid, request = self._queue.popleft()
                self._job = (cid, self.deliberator.submit(self._with_context(request)))
                continue
            break
        if self._motion is None and self._plan:
            cid, action, origin = self._plan.popleft()
            self._motion = (cid, self.world.plan_motion(action, origin, self.time))
        self.ticks += 1
        if self._motion is not None:
            cid, motion = self._motion
            motion.advance()
            if motion.finished:
                self._finished(cid, motion)
        return True

    def _with_context(self, request: Request) -> Request:
        goals: tuple[str, ...] = ()
        if request.kind == "finish" and not request.text and not request.goals and self.intent:
            return request._replace(history=tuple(self.history), goals=self.intent, together=True)
        if request.kind == "finish" and not request.text and not request.goals:
            pending = self.recognizer.report(self.recognition).pending
            top = pending[0].probability if pending else 0.0
            tasks = [goal_task(self.domain, p.goal) for p in pending if top - p.probability < GOAL_TIE]
            goals = tuple(dict.fromkeys(t for t in tasks if t is not None))
        return request._replace(history=tuple(self.history), goals=request.goals or goals)

    def _decided(self, cid: int, decision: Decision) -> None:
        if decision.kind == "error":
            for e in decision.errors:
                self._error(cid, e["code"], e["message"], *e.get("notes", ()))
            return
        if decision.kind == "question":
            self._question = (cid, (decision.question, decision.choices))
            self._emit("question", id=cid, question=decision.question,
                       choices=[c.text for c in decision.choices])
            return
        if decision.reading is not None:
            self._emit("reading", id=cid, **decision.reading)
        unbound = sorted({name for (name, _), _ in decision.actions if name not in self.world.registry})
        if unbound:
            self._error(cid, "E420", f"no motion routine bound to {', '.join(unbound)}: the plan is not executed",
                        "plan: " + " ".join(decision.plan["actions"]),
                        "bound actions: " + ", ".join(sorted(self.world.registry)))
            return
        self._emit("plan", id=cid, **decision.plan)
        if any(origin == "robot" for _, origin in decision.actions):
            self.intent = decision.goals
        self._plan.extend((cid, action, origin) for action, origin in decision.actions)


    def _finished(self, cid: int, motion: Motion) -> None:
        self._motion = None
        last = not self._plan
        self.world.commit(motion)
        result = motion.result
        ok = result is not None and result.outcome == "ok"
        name, args = motion.action
        self._emit("action", id=cid, action=_text(motion.action), origin=motion.origin,
                   status="ok" if ok else "failed", outcome=result.outcome if result else "failed",
                   start=round(motion.start.time, 6), end=round(self.time, 6),
                   message=result.message if result else "")
        if ok:
            self.history.append((name, args))
            self.facts = apply_action(self.facts, self.domain.operator_map[name], args)
            try:
                observation = self.recognizer.parse(f"{name}({', '.join(args)})", len(self.history) - 1)
            except MgError:             # an action the recognition lexicon has no entry for: nothing to explain
                observation = None
            if observation is not None:
                self.recognition = self.recognizer.observe(self.recognition, observation)
            if last and motion.origin == "robot":
                self.intent = ()                        # the robot's plan ran to its end: nothing to resume
            self._emit("report", id=cid, **self.report())
        else:
            dropped = [_text(a) for _, a, _ in self._plan]
            self._plan.clear()
            self._error(cid, "E977", f"{_text(motion.action)} failed: {result.message if result else 'no motion'}",
                        *([f"not executed: {', '.join(dropped)}"] if dropped else []))

    # ------------------------------------------------------------------------------------------ drivers

    def run_until_idle(self, max_ticks: int | None = None) -> None:
        """Step until nothing is left to do (simulated time: no waiting on the wall clock)."""
        limit = math.inf if max_ticks is None else max_ticks
        n = 0
        while self.busy and n < limit:
            if self.step():
                n += 1

    def close(self) -> None:
        self.deliberator.close()


def _text(action: tuple[str, Iterable[str]]) -> str:
    name, args = action
    return f"{name}({', '.join(args)})"
