"""Vision benchmark (issues 8 and 18): accuracy of RGBD → symbols, and per-stage speed at 640×480 on one core.

Accuracy: the three Fig. 8 demonstrations (default scene), then `--random N` random assemblies from `--seed S`
(`vision.evaluate`: 2–6 bars, screws at any hole, parts a few millimetres apart in half of them, random table
colours, camera heights and lighting within the documented ranges), each recorded once with the `--noise`
preset (default `kinect-v1`) and once without noise, the strings compared with the ground truth: the
exact-string rate with the breakdown (missed, extra, misordered symbols). Goals: ≥ 98 % exact with kinect-v1,
100 % without noise. Mismatches are listed with their conditions.

Speed: every frame of one noisy Fig. 8 recording through the pipeline, per stage, on one core (OpenCV and
OpenMP limited to one thread), next to Open3D doing the same jobs on the same frames: `segment_plane`
(RANSAC table plane) and `cluster_dbscan` (Euclidean clustering of the points off the plane).

    .venv/bin/python benchmarks/bench_vision.py [--random 100] [--seed 0] [--noise kinect-v1] [--fast]
                                                [--json OUT.json]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import cv2  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import grammars  # noqa: E402
from dsl.assembly import load_kit  # noqa: E402
from vision import (PRESETS, NoiseModel, ScriptOptions, evaluate, evaluation_summary,  # noqa: E402
                    open_recording, symbols_from_recording, synthesize)
from vision.pipeline import STAGES, Processor  # noqa: E402
from vision.plane import grid_points  # noqa: E402

KIT = load_kit(grammars.path("kit.json"))

FIG8 = [
    "1.0-0→0.0-0 1.0-0→0.1-0 1.1-0→0.0-1 1.2-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split(),
    "1.0-0→0.0-0 1.1-0→0.0-1 1.2-0→0.1-0 1.0-0→0.1-1 1.1-0→0.2-0 1.2-0→0.2-1".split(),
    "1.0-0→0.0-0 1.1-0→0.0-1 1.0-0→0.1-0 1.1-0→0.2-0 1.2-0→0.1-1 1.2-0→0.2-1".split(),
]


FAST = ScriptOptions(start_frames=2, approach_frames=1, carry_frames=2, retract_frames=1, idle_frames=3)


def accuracy(sequences, noise: NoiseModel, folder: Path, label: str, timing: ScriptOptions | None = None
             ) -> dict:
    exact, frames, busy, mismatches = 0, 0, 0.0, []
    for i, seq in enumerate(sequences):
        path = folder / f"{label}{i}.npz"
        opts = ScriptOptions(**{**(timing or ScriptOptions()).__dict__, "seed": i})
        truth = synthesize(seq, path, seed=i, noise=noise, options=opts, kit=KIT).symbols
        result = symbols_from_recording(path, kit=KIT)
        frames += result.frames
        busy += result.seconds
        if result.symbols == truth:
            exact += 1
        else:
            mismatches.append({"recording": i, "truth": list(truth), "found": list(result.symbols)})
        path.unlink()
        print(f"  {label} {i + 1}/{len(sequences)}: {'exact' if result.symbols == truth else 'MISMATCH'}",
              file=sys.stderr)
    return {"recordings": len(sequences), "exact": exact, "rate": exact / len(sequences), "frames": frames,
            "pipeline_fps": frames / busy, "mismatches": mismatches}


def speed(path: Path) -> dict:
    kit = load_kit(grammars.path("kit.json"))
    with open_recording(path) as rec:
        frames = [rec.frame(i) for i in range(rec.frames)]
        header = rec.header
    n = len(frames)
    ours = {"frames": n}
    for name, clock in (("wall", time.perf_counter), ("cpu", time.thread_time)):
        best = None
        for _ in range(2):                                # the better of two passes (the machine is shared)
            proc = Processor(header, kit, clock=clock)
            start = clock()
            for d, c in frames:
                proc.process(d, c)
            total = clock() - start
            if best is None or total < best[0]:
                best = (total, dict(proc.stages))
        total, stages = best
        ours[name] = {"fps": n / total, "ms_per_frame": 1000 * total / n,
                      "stages_ms": {s: 1000 * stages[s] / n for s in STAGES}}
    return {"ours": ours, "open3d": _open3d(frames, header, proc)}


def _open3d(frames, header, proc: Processor) -> dict:
    try:
        import open3d as o3d
    except Exception as exc:  # the bench extra is missing, or a system library of it is
        return {"error": f"open3d unavailable: {exc}"}
    intr = header["intrinsics"]
    rays = proc.rays
    t_plane = t_plane_grid = t_dbscan = t_convert = 0.0
    sample = frames[:: max(1, len(frames) // 12)]
    clock = time.thread_time                              # CPU time of this thread: OpenMP is held to one
    for d, _ in sample:
        depth = d.astype(np.float32) / 1000
        t0 = clock()
        ok = depth > 0
        pts = rays[ok] * depth[ok][:, None]
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
        t1 = clock()
        model, inliers = cloud.segment_plane(distance_threshold=0.008, ransac_n=3, num_iterations=64)
        t2 = clock()
        grid = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(grid_points(depth, rays)))
        t3 = clock()
        grid.segment_plane(distance_threshold=0.008, ransac_n=3, num_iterations=64)
        t4 = clock()
        a, b, c, e = model
        n = np.array([a, b, c])
        height = np.abs(pts @ n + e) / np.linalg.norm(n)
        off = cloud.select_by_index(np.nonzero(height > 0.004)[0].tolist())
        t5 = clock()
        off.cluster_dbscan(eps=0.01, min_points=8)
        t6 = clock()
        t_convert += t1 - t0
        t_plane += t2 - t1
        t_plane_grid += t4 - t3
        t_dbscan += t6 - t5
    k = len(sample)
    return {"frames": k, "clock": "cpu", "off_plane_points": len(off.points),
            "points_to_cloud_ms": 1000 * t_convert / k, "segment_plane_full_ms": 1000 * t_plane / k,
            "segment_plane_grid_ms": 1000 * t_plane_grid / k, "cluster_dbscan_ms": 1000 * t_dbscan / k,
            "version": o3d.__version__}


def random_accuracy(count: int, seed: int, noise: NoiseModel, label: str, timing: ScriptOptions) -> dict:
    def report(outcome, done, total):
        print(f"  {label} {done}/{total}: {'exact' if outcome.exact else 'MISMATCH'}", file=sys.stderr)

    outcomes = evaluate(count, seed, kit=KIT, noise=noise, timing=timing, progress=report)
    return evaluation_summary(outcomes, KIT)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=100, help="random assemblies (default 100)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise", choices=PRESETS, default="kinect-v1", help="noise preset of the random "
                        "recordings (default kinect-v1); each is also recorded without noise")
    parser.add_argument("--fast", action="store_true", help="short phases (1–2 frames) in the random recordings")
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    timing = FAST if args.fast else ScriptOptions()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        speed_path = folder / "speed.npz"
        synthesize(FIG8[0], speed_path, seed=100, kit=KIT, noise=NoiseModel.preset(args.noise))
        results = {"machine": "2 cores shared, 24 GiB, Python %d.%d" % sys.version_info[:2],
                   "load_average": os.getloadavg(), "noise": args.noise, "seed": args.seed,
                   "speed": speed(speed_path)}
        results["fig8_default_noise"] = accuracy(FIG8, NoiseModel(), folder, "fig8")
        results["random_" + args.noise.replace("-", "_")] = random_accuracy(args.random, args.seed,
                                                                             NoiseModel.preset(args.noise),
                                                                             args.noise, timing)
        results["random_noise_free"] = random_accuracy(args.random, args.seed, NoiseModel.none(), "clean", timing)
    import resource
    results["load_average_end"] = os.getloadavg()
    results["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(results, indent=2, ensure_ascii=False))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2, ensure_ascii=False), encoding="utf-8")
    noisy = results["random_" + args.noise.replace("-", "_")]["rate"]
    ok = results["random_noise_free"]["rate"] == 1.0 and noisy >= 0.98
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
