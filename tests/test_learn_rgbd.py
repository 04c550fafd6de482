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
                                  dashboard_address="127.0.0.1:0") as cluster:
        code = main(["learn", "--rgbd", *fig8_recordings, "--cluster", cluster.scheduler_address,
                     "-o", str(tmp_path / "fig8.mg")])       # text: with --format json no bar is drawn
    assert code == 0
    assert "minimum DFA: 11 states" in capsys.readouterr().out
    drawn = terminal.getvalue()  # the finished bar is erased: the command prints its own result
    assert "recordings [" in drawn and "2/3 demo1.npz" in drawn and drawn.endswith("\r\x1b[K")


def test_rgbd_results_file_resumes_and_retries_only_what_failed(tmp_path, fig8_recordings, monkeypatch, capsys):
    """`--results FILE.jsonl` records each recording's symbols as it is read; a re-run reads none of the
    recordings done, and reads again the one that failed (here: not a recording until it is replaced)."""
    import shutil

    import vision as vision_package

    results = tmp_path / "symbols.jsonl"
    late = tmp_path / "late.npz"
    late.write_bytes(b"not a recording yet")
    args = ["learn", "--rgbd", *fig8_recordings, str(late), "--workers", "1", "--results", str(results),
            "--format", "json"]
    assert main(args) == 1
    assert "late.npz" in capsys.readouterr().out
    lines = [json.loads(line) for line in results.read_text(encoding="utf-8").splitlines()]
    assert [line["outcome"] for line in lines] == ["done", "done", "done", "error"]
    assert lines[0]["symbols"] and lines[0]["frames"] > 0

    shutil.copy(fig8_recordings[0], late)       # replaced: now a recording (the first demonstration again)
    read = []
    original = vision_package.symbols_from_recording
    monkeypatch.setattr(vision_package, "symbols_from_recording",
                        lambda path, **kw: read.append(path) or original(path, **kw))
    assert main(args) == 0
    assert read == [str(late)]                   # the three done are not read again
    assert json.loads(capsys.readouterr().out)["demonstrations"] == 4
    assert len(results.read_text(encoding="utf-8").splitlines()) == 5      # the retry's line appended
