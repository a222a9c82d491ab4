"""rtaccel's Python module against Open3D's RaycastingScene (Debian's
python3-open3d) and against the C++ batch it wraps.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/against_open3d.py MESH RAYS [--threads 2]

MESH: a mesh file; RAYS: a .rays file over it (rtaccel rays diffuse --mesh MESH
--width 1024 --height 1024 --out RAYS). Prints, for compute_distance and
compute_closest_points on a million points in the mesh's box, both libraries'
rates and their agreement; cast_rays on the rays; and the Python layer's
time over the C++ batch's (rtaccel trace on the same rays, read after it
exits). Medians of --repeat runs, interleaved."""
import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np

import rtaccel


def median_seconds(function, repeat):
    return interleaved_medians([function], repeat)[0]


def interleaved_medians(functions, repeat):
    """Median seconds of each function over `repeat` rounds, each round
    running every function once in turn, so that a slow spell of the
    machine falls on all of them alike."""
    times = [[] for _ in functions]
    for _ in range(repeat):
        for function, spent in zip(functions, times):
            start = time.perf_counter()
            function()
            spent.append(time.perf_counter() - start)
    return [statistics.median(spent) for spent in times]


def read_rays(path):
    data = np.fromfile(path, dtype=np.uint8)
    if data[:4].tobytes() != b"RAYS":
        sys.exit(f"{path}: not a .rays file")
    count = int(data[8:16].view(np.uint64)[0])
    return data[16:16 + 32 * count].view(np.float32).reshape(count, 8)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("mesh")
    parser.add_argument("rays")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--points", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cli", default="build/tools/rtaccel/rtaccel")
    args = parser.parse_args()

    mesh = rtaccel.Mesh.load(args.mesh)
    vertices, triangles = mesh.vertices, mesh.triangles
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    points = np.random.default_rng(1).uniform(lo, hi, size=(args.points, 3)).astype(np.float32)
    rays8 = read_rays(args.rays)
    rays6 = np.ascontiguousarray(rays8[:, [0, 1, 2, 4, 5, 6]])
    report = {"mesh": args.mesh, "triangles": int(mesh.triangle_count), "points": args.points,
              "rays": int(len(rays8)), "threads": args.threads}

    ours = rtaccel.RaycastingScene(nthreads=args.threads)
    ours.add_triangles(vertices, triangles)
    ours.compute_distance(points[:10])  # built before timing, as Open3D's at its first query
    ours.cast_rays(rays6[:10])
    try:
        import open3d as o3d
        theirs = o3d.t.geometry.RaycastingScene(nthreads=args.threads)
        theirs.add_triangles(o3d.core.Tensor(vertices), o3d.core.Tensor(triangles))
        theirs_points, theirs_rays = o3d.core.Tensor(points), o3d.core.Tensor(rays6)
        theirs.compute_distance(o3d.core.Tensor(points[:10]))
    except ImportError:
        theirs = None
        report["open3d"] = "not installed"

    for name in ("compute_distance", "compute_closest_points"):
        mine = getattr(ours, name)
        if theirs is None:
            ours_s = median_seconds(lambda: mine(points), args.repeat)
        else:
            other = getattr(theirs, name)
            ours_s, theirs_s = interleaved_medians([lambda: mine(points), lambda: other(theirs_points)], args.repeat)
        row = {"rtaccel_mpoints_per_s": args.points / ours_s / 1e6}
        if theirs is not None:
            row["open3d_mpoints_per_s"] = args.points / theirs_s / 1e6
            row["x_open3d"] = theirs_s / ours_s
            a = ours.compute_distance(points)
            b = theirs.compute_distance(theirs_points).numpy()
            row["max_distance_difference"] = float(np.max(np.abs(a - b)))
        report[name] = row

    if theirs is None:
        cast = {"rtaccel_mrays_per_s": len(rays6) / median_seconds(lambda: ours.cast_rays(rays6), args.repeat) / 1e6}
    else:
        ours_s, theirs_s = interleaved_medians([lambda: ours.cast_rays(rays6), lambda: theirs.cast_rays(theirs_rays)],
                                               args.repeat)
        cast = {"rtaccel_mrays_per_s": len(rays6) / ours_s / 1e6, "open3d_mrays_per_s": len(rays6) / theirs_s / 1e6}
        t_ours = ours.cast_rays(rays6)["t_hit"]
        t_theirs = theirs.cast_rays(theirs_rays)["t_hit"].numpy()
        cast["rtaccel_hits"] = int(np.isfinite(t_ours).sum())
        cast["open3d_hits"] = int(np.isfinite(t_theirs).sum())
    report["cast_rays"] = cast

    # The Python layer over the C++ batch: Accelerator.intersect on the
    # (N, 8) rays (read in place) against `rtaccel trace` of the same file.
    accel = rtaccel.Accelerator(mesh, threads=args.threads)
    python_s = median_seconds(lambda: accel.intersect(rays8), max(args.repeat, 5))
    trace = subprocess.run([args.cli, "trace", "--mesh", args.mesh, "--rays", args.rays, "--threads",
                            str(args.threads), "--repeat", str(max(args.repeat, 5))],
                           capture_output=True, text=True, check=True)
    cpp = json.loads(trace.stdout.strip().splitlines()[-1])
    cpp_s = cpp["trace_ms_median"] / 1e3
    report["python_layer"] = {"python_ms": python_s * 1e3, "cpp_ms": cpp_s * 1e3, "overhead": python_s / cpp_s - 1}
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
