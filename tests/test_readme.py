"""README.md's tour runs as written: its ```sh blocks run in order at the root of a fresh checkout (a folder
holding the checkout's `grammars/` and `tests/`, writing only its own files), and each prints what the
```text block after it shows (tests/docsrun.py: `…` marks trimmed output). A ``sh long`` block runs with fewer
video frames, the ``sh server`` blocks on a log that ends or as the REPL on a script, the ``sh setup`` block as ``make -n``."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import docsrun

ROOT = Path(__file__).resolve().parent.parent

# The tour runs once, in the first test's set-up: 76 s on a quiet 2-core machine, over 300 s (the suite's
# per-test timeout) at a load of 8; its own subprocess limit (600 s) should be what stops a tour that hangs.
pytestmark = pytest.mark.timeout(900)
README = ROOT / "README.md"
FEW_FRAMES = "--start-frames 1 --approach-frames 1 --carry-frames 1 --retract-frames 1 --idle-frames 1"

if shutil.which("bash") is None:  # pragma: no cover
    pytest.skip("the README's blocks are bash", allow_module_level=True)


def scripted(block: docsrun.Block) -> str:
    """The shortened or scripted form of a ``long`` or ``server`` block."""
    if block.kind == "long":
        return block.script.replace(" -o demo.npz", f" -o demo.npz {FEW_FRAMES}") \
            .replace(' -o "demo$i.npz"', f' -o "demo$i.npz" {FEW_FRAMES}')
    if block.script.startswith("mgc teleop "):  # the console, as the REPL on the same engine, on a script
        command = block.script.split("#", 1)[0].strip()
        return f"printf 'pick up the block\\n' | {command} --repl --format json | grep -c '\"event\": \"action\"'"
    assert block.script.startswith("tail -f actions.log | ")
    return block.script.replace("tail -f actions.log | ", "printf 'GO_TO\\nSEARCH\\nMOVE_HAND_TO\\n' | ")


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    work = tmp_path_factory.mktemp("clone")
    for name in ("grammars", "tests"):
        (work / name).symlink_to(ROOT / name, target_is_directory=True)
    found = docsrun.blocks(README)
    forms = {b.script: scripted(b) for b in found if b.kind in ("long", "server")}
    return work, docsrun.run(found, work, docsrun.environment(Path(sys.executable).parent), forms, timeout=600)


def test_readme_blocks_are_marked():
    found = docsrun.blocks(README)
    assert {b.kind for b in found} <= {"sh", "long", "server", "setup"}
    assert [b.kind for b in found].count("setup") == 1
    assert all(scripted(b) != b.script for b in found if b.kind in ("long", "server"))


@pytest.mark.slow
def test_readme_tour_runs_in_order_and_prints_what_it_shows(ran):
    work, results = ran
    for r in results:
        assert r.code == 0, (r.block.line, r.script, r.output[-3000:])
        if r.block.shown is not None:
            problem = docsrun.mismatch(r.block.shown, r.output)
            assert problem is None, f"README.md:{r.block.line}\n{problem}"
    for made in ("pick_up.json", "run1/summary.json", "verify.html", "fig8.mg", "demo.npz", "fig8_rgbd.mg",
                 "sim1/summary.json", "lights.mg", "plan.ipc", "pick_up.hddl"):
        assert (work / made).is_file(), made
    assert "automaton fig8_rgbd" in (work / "fig8_rgbd.mg").read_text("utf-8")


def test_readme_setup_block_names_real_make_targets():
    [setup] = [b for b in docsrun.blocks(README) if b.kind == "setup"]
    targets = [line.split()[1] for line in setup.script.splitlines() if line.startswith("make ")]
    assert targets == ["demo", "test"]
    done = subprocess.run(["make", "-n", *targets], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0 and "mgc demo" in done.stdout and "pytest" in done.stdout
