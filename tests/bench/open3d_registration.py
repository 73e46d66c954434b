#!/usr/bin/python3
"""Open3D's side of registration_bench (see the header of registration_bench.cpp).

Runs with Debian's python3-open3d (Open3D 0.16): /usr/bin/python3 open3d_registration.py --pair DIR.
DIR holds what registration_bench wrote: source.ply (the side view's 2 mm grid), target.ply (the frontal
view's 2 mm grid with normals), source_raw.ply and target_raw.ply (the views' points with colours) and
pair.json (initial transform and the project's parameters). The same two stages as the project's
reconstruction, with the same parameters:
  1. registration_icp, TransformationEstimationPointToPlane, on the 2 mm grids;
  2. per colored level (voxel v): voxel_down_sample of both raw clouds, normals from the neighbours within
     2 v turned towards the same viewpoint the project uses, points with fewer than 3 points within 2 v
     dropped (as the project's normal step does), then registration_colored_icp with 1.5 v.
Timed (time.perf_counter, median of --reps): stage 1 and stage 2 as listed; file loading is not.
An untimed first run (also the warm-up) logs at Debug level to count the ICP iterations.
With --same-iterations P2P,L1,L2,... (the project's iteration counts, stage 1 then per colored level) a
second timed set runs exactly those iterations: thresholds 0, so Open3D's rule never stops it early.
Prints one JSON object on stdout; metres, 4x4 row-major transforms.
"""
import argparse
import copy
import json
import os
import statistics
import sys
import tempfile
import time

import numpy as np
import open3d as o3d

reg = o3d.pipelines.registration


def load(path):
    cloud = o3d.io.read_point_cloud(path)
    if cloud.is_empty():
        sys.exit(f"open3d_registration.py: {path} is empty or unreadable")
    return cloud


def criteria(relative_fitness, relative_rmse, max_iterations):
    return reg.ICPConvergenceCriteria(relative_fitness=relative_fitness, relative_rmse=relative_rmse,
                                      max_iteration=max_iterations)


def prepare_level(raw, voxel, viewpoint, colored):
    """The level's cloud: voxel grid, normals facing `viewpoint`, isolated points dropped."""
    down = raw.voxel_down_sample(voxel)
    radius = colored["normal_radius_factor"] * voxel
    down.estimate_normals(o3d.geometry.KDTreeSearchParamRadius(radius))
    down.orient_normals_towards_camera_location(viewpoint)
    # remove_radius_outlier keeps points with more than nb_points within the radius (the point included).
    kept, _ = down.remove_radius_outlier(nb_points=colored["normal_min_neighbours"] - 1, radius=radius)
    return kept


def facing_viewpoint(raw, colored):
    """The project's: the raw cloud's centroid plus an offset along +z of B (the raw clouds have no normals)."""
    return np.asarray(raw.points).mean(axis=0) + np.array([0.0, 0.0, colored["viewpoint_offset"]])


def register(clouds, params, initial, between_stages=lambda: None):
    """Both stages once; returns (results per stage, seconds per stage)."""
    p2p = params["point_to_plane"]
    colored = params["colored"]
    t0 = time.perf_counter()
    geometric = reg.registration_icp(
        clouds["source"], clouds["target"], p2p["max_correspondence"], initial,
        reg.TransformationEstimationPointToPlane(),
        criteria(p2p["relative_fitness"], p2p["relative_rmse"], p2p["max_iterations"]))
    t1 = time.perf_counter()
    between_stages()
    t1b = time.perf_counter()
    source_view = facing_viewpoint(clouds["source_raw"], colored)
    target_view = facing_viewpoint(clouds["target_raw"], colored)
    T = geometric.transformation
    result = None
    for level in colored["levels"]:
        voxel = level["voxel"]
        source = prepare_level(clouds["source_raw"], voxel, source_view, colored)
        target = prepare_level(clouds["target_raw"], voxel, target_view, colored)
        result = reg.registration_colored_icp(
            source, target, colored["correspondence_factor"] * voxel, T,
            reg.TransformationEstimationForColoredICP(lambda_geometric=colored["lambda_geometric"]),
            criteria(colored["relative_fitness"], colored["relative_rmse"], level["max_iterations"]))
        T = result.transformation
    t2 = time.perf_counter()
    return (geometric, result), (t1 - t0, t2 - t1b)


def count_iterations(clouds, params, initial):
    """One untimed run at Debug verbosity: Open3D logs one 'ICP Iteration #' line per iteration to fd 1
    (through std::cout and std::endl, so each line is flushed); the log is split where stage 2 starts."""
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile() as log:
        split = []
        os.dup2(log.fileno(), 1)
        o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Debug)
        try:
            register(clouds, params, initial, lambda: split.append(os.lseek(1, 0, os.SEEK_CUR)))
        finally:
            o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Warning)
            os.dup2(saved, 1)
            os.close(saved)
        log.seek(0)
        text = log.read()
    marker = b"ICP Iteration #"
    return text[:split[0]].count(marker), text[split[0]:].count(marker)


def same_iterations(params, counts):
    """The parameters with the relative thresholds at 0 and each stage's / level's iterations set."""
    fixed = copy.deepcopy(params)
    fixed["point_to_plane"].update(relative_fitness=0.0, relative_rmse=0.0, max_iterations=counts[0])
    fixed["colored"].update(relative_fitness=0.0, relative_rmse=0.0)
    if len(counts) != 1 + len(fixed["colored"]["levels"]):
        sys.exit("open3d_registration.py: --same-iterations needs one count per stage 1 and per colored level")
    for level, count in zip(fixed["colored"]["levels"], counts[1:]):
        level["max_iterations"] = count
    return fixed


def timed(clouds, params, initial, reps):
    """`reps` runs of both stages: the last results and the medians."""
    times_p2p, times_colored, totals = [], [], []
    for _ in range(max(1, reps)):
        (geometric, colored), (s1, s2) = register(clouds, params, initial)
        times_p2p.append(s1)
        times_colored.append(s2)
        totals.append(s1 + s2)
    return {
        "point_to_plane": summary(geometric, times_p2p),
        "colored": summary(colored, times_colored),
        "total_ms": 1e3 * statistics.median(totals),
    }


def summary(result, seconds):
    return {
        "ms": 1e3 * statistics.median(seconds),
        "ms_all": [1e3 * s for s in seconds],
        "T": result.transformation.tolist(),
        "fitness": result.fitness,
        "rmse": result.inlier_rmse,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pair", required=True, help="folder written by registration_bench")
    parser.add_argument("--reps", type=int, default=7)
    parser.add_argument("--same-iterations", help="P2P,L1,L2,...: also run exactly these iteration counts")
    args = parser.parse_args()
    with open(os.path.join(args.pair, "pair.json")) as f:
        pair = json.load(f)
    params = pair["params"]
    initial = np.array(pair["T_initial"], dtype=float)
    clouds = {name: load(os.path.join(args.pair, name + ".ply"))
              for name in ("source", "target", "source_raw", "target_raw")}
    if not clouds["target"].has_normals():
        sys.exit("open3d_registration.py: target.ply has no normals")

    iterations_p2p, iterations_colored = count_iterations(clouds, params, initial)
    out = timed(clouds, params, initial, args.reps)
    out["point_to_plane"]["iterations"] = iterations_p2p
    out["colored"]["iterations"] = iterations_colored
    out["open3d"] = o3d.__version__
    out["points"] = {name: len(cloud.points) for name, cloud in clouds.items()}
    if args.same_iterations:
        counts = [int(n) for n in args.same_iterations.split(",")]
        fixed = same_iterations(params, counts)
        register(clouds, fixed, initial)  # warm-up
        out["same_iterations"] = timed(clouds, fixed, initial, args.reps)
        out["same_iterations"]["point_to_plane"]["iterations"] = counts[0]
        out["same_iterations"]["colored"]["iterations"] = sum(counts[1:])
    json.dump(out, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
