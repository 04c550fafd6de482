"""`mgc learn --rgbd`: seed 001 Sections IV and V together — recordings → symbols → the Fig. 11 DFA."""
from __future__ import annotations

import io
import json
from contextlib import redirect_stdout

import pytest

vision = pytest.importorskip("vision")

from mgc.cli import main  # noqa: E402

FIG8 = [
    "1.0-0→0.0-0 1.0-0→0.1-0 1.1-0→0.0-1 1.2-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split(),
    "1.0-0→0.0-0 1.1-0→0.0-1 1.2-0→0.1-0 1.0-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split(),
    "1.0-0→0.0-0 1.1-0→0.0-1 1.0-0→0.1-0 1.1-0→0.2-0 1.2-0→0.1-1 1.2-0→0.2-1".split(),
]
FAST = dict(start_frames=2, approach_frames=1, carry_frames=1, retract_frames=1, idle_frames=2)


def test_section_IV_V_fig8_recordings_learn_the_fig11_dfa(tmp_path):
    paths = []
    for i, seq in enumerate(FIG8):
        path = tmp_path / f"demo{i}.npz"
        vision.synthesize(seq, path, seed=i, noise=vision.NoiseModel.none(),
                          options=vision.ScriptOptions(seed=i, **FAST))
        paths.append(str(path))
    out = io.StringIO()
    with redirect_stdout(out):
        code = main(["learn", "--rgbd", *paths, "--jobs", "1", "-o", str(tmp_path / "fig8.mg"), "--format", "json"])
    assert code == 0
    result = json.loads(out.getvalue())
    assert (result["states"], result["transitions"], result["demonstrations"]) == (11, 12, 3)
    assert "automaton fig8 strings" in (tmp_path / "fig8.mg").read_text(encoding="utf-8")


def test_learn_needs_demonstrations_or_recordings(capsys):
    assert main(["learn"]) == 1
    assert "E540" in capsys.readouterr().err
