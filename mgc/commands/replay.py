"""``mgc replay DIR``: serve the ``replay.html`` that ``mgc run --out DIR`` or ``mgc simulate --out DIR``
wrote, on 127.0.0.1, and open it in a browser (`mgc.replay.serve_replay`).

The page is self-contained and also opens from disk; serving it is for browsers that restrict file:// pages.
Exit 0 when stopped with Ctrl-C, 1 when DIR has no ``replay.html``.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mgc.replay import serve_replay
from mgc.commands._args import port


def register(subparsers) -> None:
    p = subparsers.add_parser("replay", help="serve the 3D replay of a run or simulation on 127.0.0.1",
                              description="Serve DIR/replay.html (written by mgc run/simulate --out DIR) on "
                                          "127.0.0.1 and open it in a browser.")
    p.add_argument("dir", metavar="DIR")
    p.add_argument("--port", type=port, default=0, help="port on 127.0.0.1 (default: any free one)")
    p.add_argument("--no-browser", action="store_true", help="only print the address")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    folder = Path(args.dir)
    if not (folder / "replay.html").is_file():
        print(f"{folder}: no replay.html here (write one with mgc run --out {folder} or mgc simulate --out "
              f"{folder})", file=sys.stderr)
        return 1
    serve_replay(folder, args.port, open_browser=not args.no_browser)
    return 0
