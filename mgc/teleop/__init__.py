"""``mgc teleop``: seed 000's semi-autonomous teleoperation loop, live (DESIGN.md, "The teleoperation loop").

Modules: `vocabulary` (the session words: stop, finish, answers), `deliberation` (command → reading, question
or verified plan; finish's remaining subtasks), `worker` (deliberation inline or in a time-limited process),
`world` (the arm and scene that persist, motions tick by tick), `engine` (the session), `link` (the simulated
lossy link with sequenced, acknowledged messages), `bridge` (operator ⇄ link ⇄ session, and the clocks), `repl`
(stdin/stdout, logs), `start` (opening a session on a file), `console` (the web console on viser), `gate` (who
may connect: the token, Host and Origin) and `scene3d` (the arm and scene in viser's 3D view).

Public names:

- `Session`: one operator's session with one robot: messages in, events out, one control tick per `step()`
- `open_session`: a fresh session on a `.mg` file: domain, scene, simulated arm, deliberator
- `World`: the simulated arm and scene of a session; motions computed, played and committed or interrupted
- `Motion`: one action's motion and how many of its ticks have been played
- `Request`: what to deliberate: a command or finish, the history, the operator's answers
- `Decision`: what deliberation decided: a plan, a question or errors
- `Choice`: one answer to a question and the request it resumes
- `deliberate`: decide one request (pure: a function of the domain and the request)
- `state_after`: the STRIPS state after executed actions, from the domain's init
- `goal_task`: the task term a recognized goal category stands for (``PickUp(block1)`` → ``pick_up(block1)``)
- `InlineDeliberator`: decides requests at once in the calling thread
- `ProcessDeliberator`: decides requests in a worker process, each within a time limit
- `Job`: a request being decided, polled between ticks
- `Utterance`: one operator line classified: stop, finish, answer or command
- `classify`: what an operator line says (a session word, an answer, or a command for the parser)
- `Link`: the simulated link: latency, jitter, loss, outages; sequence numbers, acknowledgements, retransmission
- `LinkSettings`: latency, jitter, drop probability, seed and outages of a link
- `Bridge`: one session behind one link, seen from the operator's end
- `WallClock`: drive a bridge in real time on a thread
- `run_script`: send lines on simulated time (idle-waiting, or ``@S line``)
- `replay`: feed a logged session's commands at their session times
- `run_lines`: the REPL's loop: a script on simulated time, or lines as typed in real time
- `Printer`: writes events as text or JSON lines, and to the log
- `format_event`: an event as text for a person
- `read_log`: the events of a ``--log`` file (MgError located at the line that is not an event)
- `stdin_lines`: stdin's lines as they come
- `serve_console`: serve the web console for a session (blocks until interrupted)
- `EVENTS`: the kinds of event a session and its link emit
- `MAX_COMMAND_LENGTH`: most characters of one operator message
- `DELIBERATION_TIME`: seconds one command may spend in the parser and planner
- `MAX_FINISH_PLANS`: most plans of a goal enumerated per candidate start when matching what is done
- `MAX_FINISH_LOOKBACK`: most recent executed actions searched for a goal's first step
"""
from __future__ import annotations

from .bridge import Bridge, WallClock, replay, run_script
from .console import serve_console
from .deliberation import (Choice, Decision, MAX_FINISH_LOOKBACK, MAX_FINISH_PLANS, Request, deliberate,
                           state_after)
from .engine import EVENTS, Session, goal_task
from .link import Link, LinkSettings
from .repl import Printer, format_event, read_log, run_lines, stdin_lines
from .start import open_session
from .vocabulary import MAX_COMMAND_LENGTH, Utterance, classify
from .worker import DELIBERATION_TIME, InlineDeliberator, Job, ProcessDeliberator
from .world import Motion, World

__all__ = [
    "Bridge", "Choice", "DELIBERATION_TIME", "Decision", "EVENTS", "InlineDeliberator", "Job", "Link",
    "LinkSettings", "MAX_COMMAND_LENGTH", "MAX_FINISH_LOOKBACK", "MAX_FINISH_PLANS", "Motion", "Printer",
    "ProcessDeliberator", "Request", "Session", "Utterance", "WallClock", "World", "classify", "deliberate",
    "format_event", "goal_task", "open_session", "read_log", "replay", "run_lines", "run_script",
    "serve_console", "state_after", "stdin_lines",
]
