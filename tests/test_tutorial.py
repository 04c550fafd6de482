"""docs/tutorial.md cannot rot: its ```sh blocks run in order, in a fresh `tutorial/` folder beside a
`grammars/` folder (as at the root of a checkout), and what each prints is compared line by line with the
```text block after it (tests/docsrun.py: `…` marks trimmed output); the domain it builds is the shipped
grammars/put_on_table.mg."""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

import grammars
import docsrun

TUTORIAL = Path(__file__).resolve().parent.parent / "docs" / "tutorial.md"

if shutil.which("bash") is None:  # pragma: no cover
    pytest.skip("the tutorial's blocks are bash", allow_module_level=True)


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    root = tmp_path_factory.mktemp("checkout")
    (root / "grammars").symlink_to(grammars.path(), target_is_directory=True)
    work = root / "tutorial"
    work.mkdir()
    env = docsrun.environment(Path(sys.executable).parent)
    return work, docsrun.run(docsrun.blocks(TUTORIAL), work, env, {}, timeout=240)


def test_tutorial_has_the_steps():
    found = docsrun.blocks(TUTORIAL)
    assert len(found) >= 10
    assert all(b.kind == "sh" for b in found)  # nothing long or scripted: every block runs as written
    assert all(b.shown for b in found)  # every block shows its output
    commands = " ".join(b.script for b in found)
    for command in ("mgc check", "mgc plan", "mgc parse", "mgc verify", "mgc run", "mgc recognize", "mgc fmt"):
        assert command in commands


def test_tutorial_blocks_run_and_print_what_it_shows(ran):
    _, results = ran
    for r in results:
        assert r.code == 0, (r.block.line, r.script, r.output)
        problem = docsrun.mismatch(r.block.shown, r.output)
        assert problem is None, f"docs/tutorial.md:{r.block.line}\n{problem}"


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
