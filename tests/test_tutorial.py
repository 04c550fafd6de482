"""docs/tutorial.md cannot rot: its ```sh blocks run in order, in a fresh `tutorial/` folder beside a
`grammars/` folder (as at the root of a checkout), and the ```text block after a block lists lines its output
must contain; the domain it builds is the shipped grammars/put_on_table.mg."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import grammars

TUTORIAL = Path(__file__).resolve().parent.parent / "docs" / "tutorial.md"
BLOCK = re.compile(r"^```(\w*)\n(.*?)^```\n", re.S | re.M)

if shutil.which("bash") is None:  # pragma: no cover
    pytest.skip("the tutorial's blocks are bash", allow_module_level=True)


def blocks() -> list[tuple[str, list[str]]]:
    """(script, expected lines) for every ```sh block, with the ```text block right after it if any."""
    text = TUTORIAL.read_text(encoding="utf-8")
    found = [(m.group(1), m.group(2), m.start(), m.end()) for m in BLOCK.finditer(text)]
    out = []
    for i, (kind, body, _, end) in enumerate(found):
        if kind != "sh":
            continue
        expected: list[str] = []
        if i + 1 < len(found) and found[i + 1][0] == "text" and not text[end:found[i + 1][2]].strip():
            expected = [line.strip() for line in found[i + 1][1].splitlines() if line.strip()]
        out.append((body, expected))
    return out


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    root = tmp_path_factory.mktemp("checkout")
    (root / "grammars").symlink_to(grammars.path(), target_is_directory=True)
    work = root / "tutorial"
    work.mkdir()
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
               COLUMNS="120")
    results = []
    for script, expected in blocks():
        done = subprocess.run(["bash", "-euo", "pipefail", "-c", script], cwd=work, env=env, capture_output=True,
                              text=True, timeout=240)
        results.append((script, expected, done))
    return work, results


def test_tutorial_has_the_steps():
    found = blocks()
    assert len(found) >= 10
    assert all(expected for _, expected in found)  # every block shows its output
    commands = " ".join(script for script, _ in found)
    for command in ("mgc check", "mgc plan", "mgc parse", "mgc verify", "mgc run", "mgc recognize", "mgc fmt"):
        assert command in commands


def test_tutorial_blocks_run_and_print_what_it_shows(ran):
    _, results = ran
    for script, expected, done in results:
        assert done.returncode == 0, (script, done.stdout, done.stderr)
        output = done.stdout + done.stderr
        for line in expected:
            assert line in output, (line, script, output)


def test_tutorial_builds_the_shipped_domain_and_scene(ran):
    work, _ = ran
    assert (work / "put_on_table.mg").read_bytes() == grammars.path("put_on_table.mg").read_bytes()
    mine = json.loads((work / "scenes" / "put_on_table.json").read_text("utf-8"))
    shipped = json.loads(grammars.path("scenes", "put_on_table.json").read_text("utf-8"))
    assert mine.pop("robot") == "../../grammars/robots/lwa3.urdf" and shipped.pop("robot") == "../robots/lwa3.urdf"
    assert mine == shipped
    summary = json.loads((work / "run1" / "summary.json").read_text("utf-8"))
    assert summary["completed"] is True and summary["collisions"] == []
    assert [a["action"] for a in summary["executed"]][-1] == "PLACE"
