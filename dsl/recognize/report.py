"""What the recognizer says after one observation: `Report`, with its `Completed` and `Pending` goals (the
`--format json` objects of `mgc recognize`, docs/cli.md), their text and notebook forms."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Completed:
    """A task completed in some explanation, with its probability (`goal`: whether it is a declared goal)."""

    task: str
    goal: bool
    probability: float

    def to_json(self) -> dict:
        return {"task": self.task, "goal": self.goal, "probability": round(self.probability, 6)}


@dataclass(frozen=True)
class Pending:
    """A goal started and incomplete in some explanation: its probability, what it lacks, what may come next."""

    goal: str
    missing: tuple[str, ...]
    next: tuple[str, ...]
    probability: float

    def to_json(self) -> dict:
        return {"goal": self.goal, "missing": list(self.missing), "next": list(self.next),
                "probability": round(self.probability, 6)}

    def __str__(self) -> str:
        """``pending: PickUp(block1) (100%) missing …; next …`` — the line `mgc run` prints."""
        text = f"pending: {self.goal} ({self.probability:.0%})"
        if self.missing:
            text += " missing " + ", ".join(self.missing)
        if self.next:
            text += "; next " + ", ".join(self.next)
        return text


@dataclass(frozen=True)
class Report:
    """What the recognizer says after one observation (the `--format json` object of `mgc recognize`)."""

    step: int
    observed: str
    rejected: bool
    completed: tuple[Completed, ...]
    pending: tuple[Pending, ...]
    explanations: int
    approximate: bool
    sentences: tuple[str, ...] = field(default=())

    def __repr__(self) -> str:
        """One line: the observation, what is completed and the most probable pending goal."""
        done = ", ".join(c.task for c in self.completed[:3]) + (", …" if len(self.completed) > 3 else "")
        pending = f"; pending {self.pending[0].goal} ({self.pending[0].probability:.0%})" if self.pending else ""
        more = f" and {len(self.pending) - 1} more" if len(self.pending) > 1 else ""
        state = "rejected" if self.rejected else f"completed {done or 'nothing'}{pending}{more}"
        return f"<Report {self.step}. {self.observed}: {state}>"

    def _repr_html_(self) -> str:
        """The notebook display: the sentences, then the completed and pending goals as tables."""
        from html import escape

        said = "".join(f"<p><i>{escape(t)}</i></p>" for t in self.sentences)
        done = "".join(f"<tr><td>{escape(c.task)}</td><td>{c.probability:.0%}</td></tr>" for c in self.completed)
        pending = "".join(f"<tr><td>{escape(p.goal)}</td><td>{p.probability:.0%}</td>"
                          f"<td>{escape(', '.join(p.missing))}</td><td>{escape(', '.join(p.next))}</td></tr>"
                          for p in self.pending)
        return (f"<div><b>{self.step}. {escape(self.observed)}</b>{' (rejected)' if self.rejected else ''}{said}"
                + (f"<table><tr><th>completed</th><th>P</th></tr>{done}</table>" if done else "")
                + (f"<table><tr><th>pending</th><th>P</th><th>missing</th><th>next</th></tr>{pending}</table>"
                   if pending else "") + "</div>")

    def to_json(self) -> dict:
        return {"step": self.step, "observed": self.observed, "rejected": self.rejected,
                "completed": [c.to_json() for c in self.completed],
                "pending": [p.to_json() for p in self.pending],
                "explanations": self.explanations, "approximate": self.approximate,
                "sentences": list(self.sentences)}


def values(completed: dict[str, list], pending: dict[str, list], said: tuple[dict, dict]
           ) -> tuple[tuple[Completed, ...], tuple[Pending, ...], tuple[dict, dict]]:
    """A report's `Completed` and `Pending` values, most probable first (ties by name), from the merged
    (1 − P, …) entries (`Recognizer.report`), and what to pass as `said` next time: a value the last report
    had with the same fields (`said`) is that report's object (most goals are untouched by one observation)."""
    comp, done_now = _reused(completed, lambda k, v: (k, v[1], 1.0 - v[0]), Completed, said[0])
    pend, pending_now = _reused(pending, lambda k, v: (k, tuple(v[1]), v[2], 1.0 - v[0]), Pending, said[1])
    return comp, pend, (done_now, pending_now)


def _reused(entries: dict[str, list], fields, make, was: dict) -> tuple[tuple, dict]:
    """`make(*fields(k, v))` per entry, most probable first (ties by name), the object `was` holds for the
    same fields where it has one; and the objects by their fields (the next call's `was`)."""
    now: dict[tuple, object] = {}
    out = []
    for k, v in sorted(entries.items(), key=lambda kv: (round(kv[1][0] - 1.0, 12), kv[0])):
        f = fields(k, v)
        value = was.get(f)
        if value is None:
            value = make(*f)
        now[f] = value
        out.append(value)
    return tuple(out), now


def shortest(missing: tuple[str, ...]) -> tuple:
    """The order in which remainders are compared: the shorter first, ties by text."""
    return len(missing), missing
