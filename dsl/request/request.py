"""What the operator asks for, as a task network: a command in the domain's controlled language (parsed with its
CCG lexicon), task terms given directly (``pick_up(block1)``), or — with neither — the file's own initial task
network (``init tasks …``, HDDL's ``:htn``). One function for every front end that plans (``mgc parse``,
``mgc plan``, ``mgc run``, the teleoperation session), so that they accept the same requests."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from dsl.ccg import CommandParse, parse_command
from dsl.core import Diagnostic, Domain, MgError, Span, TaskNetwork, error
from dsl.htn import typed_task_network

COMMAND_LINE = "<command line>"
"""The place named by diagnostics about the request itself (both or neither of a command and tasks)."""


@dataclass(frozen=True)
class TaskRequest:
    """A request resolved against a domain: the task network to plan (None when the request has errors), where
    it came from (``"command"``, ``"tasks"`` or ``"init"``), the CCG parse of a command, and every diagnostic."""

    network: TaskNetwork | None
    origin: str
    command: str | None = None
    parse: CommandParse | None = None
    diagnostics: tuple[Diagnostic, ...] = ()

    @property
    def ok(self) -> bool:
        return self.network is not None and not self.diagnostics

    def require(self) -> TaskNetwork:
        """The network, or `MgError` with every diagnostic of the request."""
        if not self.ok:
            raise MgError(list(self.diagnostics) or [error("E301", "the request gives no task network",
                                                           Span.unknown(COMMAND_LINE))])
        return self.network


def task_request(domain: Domain, command: str | None = None, tasks: Sequence[str] = (), *,
                 reading: int | None = None, **parse_options) -> TaskRequest:
    """Resolve a request: `command` (parsed with `dsl.ccg.parse_command`, `reading` choosing among several
    readings, `parse_options` passed on: ``all_derivations``, ``max_chart_items``…), or `tasks` (task terms, done
    in sequence), or neither — the domain's ``init tasks``. Never raises for a bad request: its problems are the
    result's diagnostics (E301 for both or neither).

    >>> import dsl
    >>> d = dsl.loads("domain d\\ntypes block\\nobjects b: block\\noperator GO_TO(o: block)\\n"
    ...               "task go(o: block)\\nmethod go(o): g: GO_TO(o)\\ninit tasks go(b)\\n")
    >>> request = task_request(d)
    >>> request.origin, str(request.require().alpha["t1"])
    ('init', 'go(b)')
    >>> task_request(d, tasks=["go(b)"]).origin, task_request(d, "go", ["go(b)"]).ok
    ('tasks', False)
    """
    if command and tasks:
        return TaskRequest(None, "tasks", command, None, (error(
            "E301", "give either a COMMAND or --task, not both", Span.unknown(COMMAND_LINE)),))
    if tasks:
        try:
            return TaskRequest(typed_task_network(domain, tasks, COMMAND_LINE), "tasks")
        except MgError as exc:
            return TaskRequest(None, "tasks", diagnostics=tuple(exc.diagnostics))
    if command:
        parsed = parse_command(domain, command, reading=reading, **parse_options)
        network = parsed.network if parsed.ok else None
        problems = tuple(parsed.errors)
        if network is None and not problems:
            problems = (error("E301", f"the command {command!r} gives no task network", Span.unknown(COMMAND_LINE)),)
        return TaskRequest(network, "command", command, parsed, problems)
    if domain.network is not None:
        return TaskRequest(domain.network, "init")
    return TaskRequest(None, "init", diagnostics=(error(
        "E301", "give a COMMAND or --task 'TASK(ARGS)' (the file has no `init tasks`)", Span.unknown(COMMAND_LINE)),))
