"""``mgc vision REC.npz`` (RGBD recording → connection symbols) and ``mgc vision synth SEQ.txt -o REC.npz``.

``mgc vision REC.npz [--format json] [--debug DIR]`` prints the demonstration's symbols; JSON:
``{"symbols": [...], "frames": N, "fps": F, "path", "seconds", "stages", "plane_fits", "events"}``.
``mgc vision synth SEQUENCE.txt -o REC.npz [--seed N] [noise, occlusion, lighting, camera options]`` writes a
synthetic recording of one scripted demonstration; JSON: ``{"path", "frames", "symbols"}`` (docs/cli.md).
The first word after ``vision`` selects the action: ``synth``, or the path of a recording.
"""
from __future__ import annotations

import argparse
import dataclasses
import math

from dsl.core import MgError, Span

from mgc.output import emit_json
from mgc.commands._args import non_negative_int, output_path

USAGE = ("mgc vision REC.npz [--format {text,json}] [--debug DIR] [--no-progress]\n"
         "       mgc vision synth SEQUENCE.txt -o REC.npz [--seed N] [--noise PRESET] [options]\n"
         "       mgc vision import SRC -o REC.npz [--intrinsics FX,FY,CX,CY] [--topics RGB,DEPTH[,INFO]]")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "vision", help="RGBD recording → connection symbols; `synth` writes synthetic recordings",
        usage=USAGE,
        description="Read a recording of an assembly demonstration and print its connection symbols "
                    "(seed 001, Section IV), or, with `synth`, write a synthetic recording with ground truth. "
                    "See `mgc vision synth --help` for the generator's options.")
    p.add_argument("--format", choices=("text", "json"), default=None, help=argparse.SUPPRESS)
    p.add_argument("--debug", type=output_path, metavar="DIR", default=None, help=argparse.SUPPRESS)
    p.add_argument("target", metavar="REC.npz|synth|import", help="a recording, `synth` or `import`")
    p.add_argument("rest", nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def _analyse_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mgc vision REC.npz", description="Connection symbols of a recording.")
    p.add_argument("--format", choices=("text", "json"), default=None)
    p.add_argument("--debug", type=output_path, metavar="DIR", help="write per-stage PNGs (docs/cli.md)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    return p


def _import_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mgc vision import",
                                description="Convert a real RGBD recording — a TUM RGB-D folder, a folder of "
                                            "PNG pairs with a camera JSON, a ROS 1 .bag or a ROS 2 bag — into "
                                            "the recording format (docs/recordings.md).")
    p.add_argument("source", metavar="SRC")
    p.add_argument("-o", "--output", type=output_path, required=True, metavar="REC.npz")
    p.add_argument("--intrinsics", metavar="FX,FY,CX,CY", help="pinhole intrinsics in pixels (override the "
                   "source's camera.json or CameraInfo)")
    p.add_argument("--topics", metavar="RGB,DEPTH[,INFO]", help="bag topics of colour, registered depth and "
                   "(optional) camera info (default: picked from the bag)")
    p.add_argument("--max-dt", type=float, default=None, metavar="S",
                   help="largest time between paired colour and depth images (default 0.02 s)")
    p.add_argument("--format", choices=("text", "json"), default=None)
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    return p


def _synth_parser() -> argparse.ArgumentParser:
    from vision import PRESETS, NoiseModel, ScriptOptions

    noise, script = NoiseModel(), ScriptOptions()
    p = argparse.ArgumentParser(prog="mgc vision synth",
                                description="Write a synthetic Kinect-like recording of one scripted "
                                            "demonstration (docs/recordings.md describes the noise model).")
    p.add_argument("sequence", metavar="SEQUENCE.txt", help="one line of symbols in the Fig. 8 format")
    p.add_argument("-o", "--output", type=output_path, required=True, metavar="REC.npz")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of placements and noise (default 0)")
    p.add_argument("--format", choices=("text", "json"), default=None)
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    g = p.add_argument_group("noise (defaults: the `default` preset; options given override the preset's values)")
    g.add_argument("--noise", choices=PRESETS, default="default",
                   help="noise preset: default (the documented model), kinect-v1 (the fuller Kinect v1 model), "
                        "none (default %(default)s)")
    g.add_argument("--no-noise", action="store_true", help="exact depth and colour (= --noise none)")
    g.add_argument("--depth-sigma", type=float, default=None,
                   help="depth noise σ at 1 m in metres; grows with range² (default 0.0015)")
    g.add_argument("--disparity-subpixel", type=float, default=None,
                   help="disparity quantization steps per pixel, 0 for none (default 8)")
    g.add_argument("--edge-threshold", type=float, default=None,
                   help="depth jump (m) in a 3×3 window that counts as an edge (default 0.005)")
    g.add_argument("--edge-dropout", type=float, default=None,
                   help="probability that an edge pixel has no depth (default 0.6)")
    g.add_argument("--dropout", type=float, default=None,
                   help="probability that any pixel has no depth (default 0.002)")
    g.add_argument("--colour-sigma", type=float, default=None,
                   help="colour noise σ on the 0–255 scale (default 3)")
    g.add_argument("--correlation-window", type=int, default=None, metavar="PX",
                   help="depth noise correlated over PX × PX pixels, the block-matching window (default 1; "
                        "kinect-v1 9)")
    g.add_argument("--lateral-sigma", type=float, default=None, metavar="PX",
                   help="lateral depth noise σ in pixels (default 0; kinect-v1 0.8)")
    g.add_argument("--shadows", action=argparse.BooleanOptionalAction, default=None,
                   help="one-sided projector shadows beside raised edges (default off; kinect-v1 on)")
    g.add_argument("--min-range", type=float, default=None, metavar="M",
                   help="no depth nearer than M metres (default 0: none; kinect-v1 0.8)")
    g.add_argument("--max-range", type=float, default=None, metavar="M",
                   help="no depth farther than M metres (default 0: none; kinect-v1 4.0)")
    g.add_argument("--registration", default=None, metavar="DX,DY",
                   help="colour shifted DX,DY pixels against depth (default 0,0; kinect-v1 3,2)")
    g.add_argument("--colour-lag", type=int, default=None, metavar="N",
                   help="colour N frames behind depth (default 0; kinect-v1 1)")
    g = p.add_argument_group("lighting")
    g.add_argument("--lighting", type=float, default=None,
                   help="amplitude of the brightness change over the recording (default 0.15)")
    g.add_argument("--lighting-gradient", type=float, default=None,
                   help="brightness gradient across the image (default 0.1)")
    g.add_argument("--lighting-period", type=float, default=None,
                   help="frames per brightness cycle (default 90)")
    g = p.add_argument_group("occlusion and timing")
    g.add_argument("--no-hand", action="store_true", help="leave the hand and arm out (parts still move)")
    g.add_argument("--parts-gap", type=float, default=None, metavar="M",
                   help="lay the parts side by side M metres apart (default: spread out)")
    for name in ("start", "approach", "carry", "retract", "idle"):
        g.add_argument(f"--{name}-frames", type=int, default=getattr(script, f"{name}_frames"),
                       help=f"frames per {name} phase (default %(default)s)")
    g = p.add_argument_group("camera")
    g.add_argument("--camera-height", type=float, default=1.0, help="metres above the table (default 1.0)")
    g.add_argument("--camera-tilt", type=float, default=3.0, help="tilt in degrees (default 3.0)")
    g = p.add_argument_group("scene")
    g.add_argument("--table-colour", default="188,196,204", metavar="R,G,B",
                   help="the table's colour (default 188,196,204, grey-blue)")
    return p


def run(args) -> int:
    """Dispatch on the first word; options may come before or after it."""
    parser = {"synth": _synth_parser, "import": _import_parser}.get(args.target, _analyse_parser)()
    opts = parser.parse_args(args.rest)
    opts.format = opts.format or args.format or "text"
    args.format = opts.format          # so that mgc.cli renders diagnostics in the same format
    if args.target in ("synth", "import"):
        if args.debug:
            parser.error("--debug belongs to `mgc vision REC.npz`")
        return _synth(opts) if args.target == "synth" else _import(opts)
    opts.debug = opts.debug or args.debug
    return _analyse(args.target, opts)


def _analyse(path: str, opts) -> int:
    from vision import DebugWriter, open_recording, symbols_from_recording

    from mgc import shipped

    kit = shipped.kit()
    debug = None
    try:
        if opts.debug:
            with open_recording(path) as rec:
                debug = DebugWriter(opts.debug, kit, rec.header["intrinsics"])
        result = symbols_from_recording(path, kit=kit, debug=debug, progress=_progress(opts, "vision"))
    except OSError as exc:
        raise MgError(f"cannot write debug images: {exc.strerror or exc}", Span.unknown(opts.debug or path),
                      code="E816") from None
    if opts.format == "json":
        out = result.to_json()
        emit_json({"symbols": out["symbols"], "frames": out["frames"], "fps": out["fps"],
                   **{k: v for k, v in out.items() if k not in ("symbols", "frames", "fps")},
                   **({"debug": [f"{opts.debug}/{n}" for n in debug.written]} if debug else {})})
    else:
        print(" ".join(f'"{s}"' for s in result.symbols))
        print(f"{result.frames} frames, {result.fps:.1f} frames/s", end="")
        print(f"; debug images in {opts.debug}" if debug else "")
    return 0


def _progress(opts, label: str):
    """A progress update ``(done, total)`` on stderr (on a terminal, never with --format json or --no-progress),
    as `mgc learn`'s."""
    import sys

    from mgc.progress import command_progress

    bar = command_progress(opts.format, opts.no_progress, sys.stderr).bar(label)
    return lambda done, total: bar(done, total, "frames")


def _import(opts) -> int:
    from vision import import_recording, parse_intrinsics

    intrinsics = None
    if opts.intrinsics is not None:
        try:
            intrinsics = parse_intrinsics(opts.intrinsics)
        except ValueError as exc:
            raise MgError(f"--intrinsics {opts.intrinsics!r}: {exc}", Span.unknown("<command line>"),
                          code="E819") from None
    topics = None
    if opts.topics is not None:
        topics = tuple(t.strip() for t in opts.topics.split(",") if t.strip())
        if len(topics) not in (2, 3):
            raise MgError(f"--topics {opts.topics!r}: expected RGB,DEPTH or RGB,DEPTH,INFO",
                          Span.unknown("<command line>"), code="E819")
    extra = {} if opts.max_dt is None else {"max_dt": opts.max_dt}
    if opts.max_dt is not None and not (0 < opts.max_dt < 10):
        raise MgError("--max-dt must be between 0 and 10 seconds", Span.unknown("<command line>"), code="E819")
    try:
        summary = import_recording(opts.source, opts.output, intrinsics=intrinsics, topics=topics,
                                   progress=_progress(opts, "import"), **extra)
    except OSError as exc:
        raise MgError(f"cannot write the recording: {exc.strerror or exc}", Span.unknown(opts.output),
                      code="E816") from None
    if opts.format == "json":
        emit_json(summary.to_json())
    else:
        k = summary.intrinsics
        print(f"wrote {summary.path}: {summary.frames} frames ({summary.width}×{summary.height}, "
              f"{summary.duration:.2f} s) from {summary.kind} {summary.source}"
              + (f" [{', '.join(summary.topics)}]" if summary.topics else "")
              + f"; fx={k['fx']:g} fy={k['fy']:g} cx={k['cx']:g} cy={k['cy']:g}"
              + (f"; {summary.dropped} depth images without a colour partner dropped" if summary.dropped else ""))
    return 0


def _synth(opts) -> int:
    from vision import CameraPose, NoiseModel, ScriptOptions, read_sequence, synthesize

    from mgc import shipped

    noise = NoiseModel.preset("none" if opts.no_noise else opts.noise)
    given = {f: getattr(opts, f) for f in ("depth_sigma", "disparity_subpixel", "edge_threshold", "edge_dropout",
                                           "dropout", "lighting", "lighting_gradient", "lighting_period",
                                           "colour_sigma", "correlation_window", "lateral_sigma", "shadows",
                                           "min_range", "max_range", "colour_lag")
             if getattr(opts, f) is not None}
    if opts.registration is not None:
        try:
            dx, dy = (float(v) for v in opts.registration.split(","))
        except ValueError:
            raise MgError(f"--registration {opts.registration!r}: expected DX,DY in pixels",
                          Span.unknown("<command line>"), code="E814") from None
        given["registration"] = (dx, dy)
    noise = dataclasses.replace(noise, **given)
    script = ScriptOptions(opts.seed, opts.start_frames, opts.approach_frames, opts.carry_frames,
                           opts.retract_frames, opts.idle_frames, not opts.no_hand, opts.parts_gap)
    camera = CameraPose(opts.camera_height, math.radians(opts.camera_tilt))
    try:
        table = tuple(float(v) for v in opts.table_colour.split(","))
    except ValueError:
        table = ()
    if len(table) != 3:
        raise MgError(f"--table-colour {opts.table_colour!r}: expected R,G,B (0–255)", Span.unknown("<command line>"),
                      code="E814")
    try:
        summary = synthesize(read_sequence(opts.sequence), opts.output, seed=opts.seed, noise=noise,
                             camera=camera, options=script, kit=shipped.kit(), table_colour=table,
                             progress=_progress(opts, "synth"))
    except OSError as exc:
        raise MgError(f"cannot write the recording: {exc.strerror or exc}", Span.unknown(opts.output),
                      code="E816") from None
    if opts.format == "json":
        emit_json(summary.to_json())
    else:
        print(f"wrote {summary.path}: {summary.frames} frames of " + " ".join(f'"{s}"' for s in summary.symbols))
    return 0
