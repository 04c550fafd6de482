"""`mgc learn --rgbd`: seed 001 Sections IV and V together — recordings → symbols → the Fig. 11 DFA."""
from __future__ import annotations

import io
import json
from contextlib import redirect_stdout

import pytest

vision = pytest.importorskip("vision")

from mgc.cli import main  # noqa: E402
from seed_fig8 import FAST_SCRIPT, FIG8  # noqa: E402

import grammars  # noqa: E402
from dsl.assembly import load_kit  # noqa: E402

KIT = load_kit(grammars.path("kit.json"))

FAST = FAST_SCRIPT


@pytest.fixture(scope="module")
def fig8_recordings(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fig8")
    paths = []
    for i, seq in enumerate(FIG8):
        path = folder / f"demo{i}.npz"
        vision.synthesize(seq, path, seed=i, noise=vision.NoiseModel.none(),
                          options=vision.ScriptOptions(seed=i, **FAST), kit=KIT)
        paths.append(str(path))
    return paths


def test_section_IV_V_fig8_recordings_learn_the_fig11_dfa(tmp_path, fig8_recordings):
    paths = fig8_recordings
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


def test_rgbd_on_a_dask_cluster_with_a_progress_bar(tmp_path, fig8_recordings, monkeypatch, capsys):
    """`--cluster ADDRESS` sends the recordings to Dask workers; a terminal sees one bar step per recording."""
    import sys

    distributed = pytest.importorskip("distributed")

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        code = main(["learn", "--rgbd", *fig8_recordings, "--cluster", cluster.scheduler_address,
                     "-o", str(tmp_path / "fig8.mg"), "--format", "json"])
    assert code == 0
    assert json.loads(capsys.readouterr().out)["states"] == 11
    drawn = terminal.getvalue()  # the finished bar is erased: the command prints its own result
    assert "recordings [" in drawn and "2/3 demo1.npz" in drawn and drawn.endswith("\r\x1b[K")
