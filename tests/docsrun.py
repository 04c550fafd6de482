"""Running the command blocks of a Markdown document and comparing what they print with what it shows.

The conventions (docs/tutorial.md and README.md follow them; tests/test_tutorial.py and tests/test_readme.py
run them):

- A fenced block whose info string starts with ``sh`` is a script; the blocks run in order, in one folder.
  ``sh`` alone runs as written. ``sh long`` (minutes of work) and ``sh server`` (a command that does not end
  by itself) run in the shortened or scripted form the test gives for it — a test must name one for each such
  block. ``sh setup`` (what creates the environment the test runs in, such as ``make test``) is checked by
  the test in a form that does not recurse (``make -n``).
- A ``text`` block right after a script (nothing but blank lines between) is what the script prints, standard
  output and error interleaved, compared line by line (trailing spaces ignored). A line that is only ``…``
  stands for any number of lines (trimmed output); a line ending in `` …`` stands for any line that starts
  with the text before it. A script without such a block must still exit 0.
"""
from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path
from typing import NamedTuple

FENCE = re.compile(r"^```([^\n]*)\n(.*?)^```[ \t]*\n", re.S | re.M)
ELLIPSIS = "…"


class Block(NamedTuple):
    """A script of a document, the output it shows (None: not shown) and where it is."""

    kind: str               # "sh", "long", "server" or "setup"
    script: str
    shown: list[str] | None
    line: int


def blocks(path: Path) -> list[Block]:
    """The script blocks of the Markdown file `path`, in order, each with the ``text`` block after it."""
    text = path.read_text(encoding="utf-8")
    found = [(m.group(1).strip().split(), m.group(2), m.start(), m.end()) for m in FENCE.finditer(text)]
    out = []
    for i, (info, body, start, end) in enumerate(found):
        if not info or info[0] != "sh":
            continue
        kind = info[1] if len(info) > 1 else "sh"
        shown = None
        if i + 1 < len(found) and found[i + 1][0][:1] == ["text"] and not text[end:found[i + 1][2]].strip():
            shown = [line.rstrip() for line in found[i + 1][1].rstrip("\n").split("\n")]
        out.append(Block(kind, body, shown, text.count("\n", 0, start) + 1))
    return out


def mismatch(shown: list[str], printed: str) -> str | None:
    """None when `printed` is what `shown` shows (with its ``…`` trims), else a description of the first
    difference."""
    lines = [line.rstrip() for line in printed.rstrip("\n").split("\n")] if printed.strip() else []

    def match(i: int, j: int) -> bool:
        while i < len(shown):
            want = shown[i]
            if want == ELLIPSIS:
                return any(match(i + 1, k) for k in range(j, len(lines) + 1))
            if j >= len(lines):
                return False
            got = lines[j]
            if want.endswith(" " + ELLIPSIS):
                if not got.startswith(want[:-len(ELLIPSIS)].rstrip()):
                    return False
            elif got != want:
                return False
            i, j = i + 1, j + 1
        return j == len(lines)

    if match(0, 0):
        return None
    return "shown:\n" + "\n".join(shown) + "\n--- printed:\n" + "\n".join(lines)


class Ran(NamedTuple):
    block: Block
    script: str
    code: int
    output: str


def run(found: list[Block], cwd: Path, env: dict, scripted: dict[str, str], timeout: float = 600) -> list[Ran]:
    """Run the blocks in order in `cwd`: ``sh`` as written, ``long`` and ``server`` through `scripted` (the
    block's script → the script to run instead), ``setup`` not at all."""
    results = []
    for b in found:
        if b.kind == "setup":
            continue
        script = b.script if b.kind == "sh" else scripted[b.script]
        done = subprocess.run(["bash", "-euo", "pipefail", "-c", "exec 2>&1\n" + script], cwd=cwd, env=env,
                              stdout=subprocess.PIPE, text=True, timeout=timeout)
        results.append(Ran(b, script, done.returncode, done.stdout))
    return results


def environment(venv_bin: Path) -> dict:
    """The environment a reader has after ``source .venv/bin/activate`` (wide, plain terminal)."""
    return dict(os.environ, PATH=f"{venv_bin}{os.pathsep}{os.environ.get('PATH', '')}", COLUMNS="120",
                NO_COLOR="1", TERM="dumb")
