"""The session vocabulary: the few words that steer the session rather than the robot (seed 000, Section III.B).

Everything the operator types is either one of these *session words* or a command of the domain's controlled
language, which only ever reaches the CCG parser (`dsl.request.task_request`). Session words are matched on the
whole line, case-insensitively, after surrounding whitespace and a final ``.`` or ``!`` are dropped; they are
not part of any `.mg` lexicon and no lexicon can redefine them:

    stop | halt                       halt within one control tick; the goal stays pending
    finish it | finish | continue     plan the remaining subtasks of the most probable pending goal
      | go on | carry on              from the current state and execute only those
    finish COMMAND                    the same for the task(s) COMMAND names ("finish picking up the block")
    N | the Nth (first … fifth)       answer the open question with choice N (a choice's own text works too)

After ``finish``, a first word in ``-ing`` that the lexicon does not know is replaced by the lexicon's base form
("picking" → "pick", "moving" → "move", "putting" → "put"): the one inflection the session understands, so that
"finish picking up the block" names the task "pick up the block" does.

    >>> classify("Stop!", 0).kind, classify("finish it", 0).kind, classify("2", 3).choice
    ('stop', 'finish', 2)
    >>> classify("pick up the block", 0).kind
    'command'
"""
from __future__ import annotations

import re
from typing import Iterable, NamedTuple

MAX_COMMAND_LENGTH = 500
"""Most characters of one operator message. The CCG chart grows with the cube of the words, so a long paste
must not stall deliberation; ``mgc teleop --max-command-length`` raises it."""

STOP_WORDS = ("stop", "halt")
FINISH_WORDS = ("finish it", "finish", "continue", "go on", "carry on")
ORDINALS = ("first", "second", "third", "fourth", "fifth")


class Utterance(NamedTuple):
    """One operator line, classified: `kind` is ``stop``, ``finish``, ``answer`` or ``command``; `text` the
    command (for ``finish COMMAND``, the COMMAND), `choice` the answer's number (1-based)."""

    kind: str
    text: str
    choice: int | None = None


def _clean(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip().rstrip(".!").strip()


def classify(text: str, open_choices: int, choice_texts: Iterable[str] = ()) -> Utterance:
    """What a line says: a session word, an answer to the open question (which has `open_choices` choices,
    0 when none is open) or a command for the CCG parser."""
    line = _clean(text)
    low = line.lower()
    if low in STOP_WORDS:
        return Utterance("stop", "")
    if low in FINISH_WORDS:
        return Utterance("finish", "")
    if low.startswith("finish "):
        return Utterance("finish", line[len("finish "):].strip())
    if open_choices:
        number = _ordinal(low)
        if number is not None:
            return Utterance("answer", line, number)
        for n, choice in enumerate(choice_texts, start=1):
            if low == _clean(choice).lower():
                return Utterance("answer", line, n)
    return Utterance("command", line)


def _ordinal(low: str) -> int | None:
    if low.isdigit():
        return int(low)
    words = low.split()
    if len(words) == 2 and words[0] == "the" and words[1] in ORDINALS:
        return ORDINALS.index(words[1]) + 1
    if low in ORDINALS:
        return ORDINALS.index(low) + 1
    return None


def base_form(command: str, known_words: Iterable[str]) -> str:
    """`command` with a first word in ``-ing`` replaced by the lexicon word it inflects, if there is one.

    >>> base_form("picking up the block", {"pick", "up", "the", "block"})
    'pick up the block'
    >>> base_form("putting the block on the table", {"put"}), base_form("closing fingers", {"close"})
    ('put the block on the table', 'close fingers')
    """
    words = command.split(" ")
    known = set(known_words)
    first = words[0].lower() if words else ""
    if not first.endswith("ing") or first in known:
        return command
    stem = first[:-3]
    candidates = [stem, stem + "e"]
    if len(stem) > 2 and stem[-1] == stem[-2]:
        candidates.append(stem[:-1])
    for c in candidates:
        if c in known:
            return " ".join([c] + words[1:])
    return command


def check_length(text: str, limit: int = MAX_COMMAND_LENGTH) -> str | None:
    """None, or why the message is refused (too long, or a control character a keyboard does not type)."""
    if len(text) > limit:
        return f"the command has {len(text)} characters, more than the limit of {limit} (--max-command-length)"
    bad = next((c for c in text if ord(c) < 32 and c not in "\t"), None)
    if bad is not None:
        return f"the command contains the control character U+{ord(bad):04X}"
    return None
