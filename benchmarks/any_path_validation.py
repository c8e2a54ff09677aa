"""Choose between general trackers without looking at the held-out suite: validation paths and the paper's path.

    python benchmarks/any_path_validation.py RUN [RUN ...] [--distribution any_path_v1] [--paths 12] [--start 0] [--json out.json]

Each RUN is a run directory of ``train_any_path.py`` (``best_actor.npz`` + ``config.yaml``) or a
shipped tracker's name. Every tracker is scored on the *same* validation paths: ``--paths`` draws of
``--distribution`` at seeds 10 000 000 + i from the home pose (the paths ``train_any_path.py``
validates on, never the held-out suite), and on the paper's own path for the arm
(``default_path``: the UR5's RRT path, 1.10 m, at full speed from step 0). A choice made from these
numbers has not seen the held-out suite, which stays for judging the chosen tracker
(``pathtrack benchmark``).

``train_any_path.py`` keeps the checkpoint with the best median on its first ``--validation-paths``
draws, so on those draws each run's score is the best of its evaluations, an optimistic number (the
UR5 default's p95 was 1.66 mm there and 5.31 mm on the next 72 draws). ``--start K`` scores on draws K, K + 1, ...
instead: with K at least the runs' ``--validation-paths``, paths no checkpoint was chosen on.

``--ik-trackable 0.005`` keeps only the draws the Jacobian IK follows within 5 mm (average error and final
distance), the held-out suite's own check: for distributions whose scenes can jam any tracker, such as
``rrt_touch_v1`` (a link touching an obstacle), so that the remaining error is the tracker's and not the scene's.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from pathtrack.baselines import JacobianIKTracker
from pathtrack.config import ConfigError
from pathtrack.envs.sampled_path import VALIDATION_SEED, benchmark_env, validation_paths
from pathtrack.evaluation import run_episode
from pathtrack.evaluation.benchmark import track_paths
from pathtrack.paths import default_path
from pathtrack.paths.distributions import make_path_distribution
from pathtrack.pretrained import ActorTracker, load_tracker

def score(env, tracker, paths) -> dict:
    return summarize(track_paths(env, {"tracker": tracker}, paths)["tracker"])


def summarize(metrics: list[dict]) -> dict:
    errors = np.array([m["mean_tracking_error"] for m in metrics])
    finals = np.array([m["final_distance"] for m in metrics])
    return {"median_error": float(np.median(errors)), "mean_error": float(np.mean(errors)),
            "p95_error": float(np.percentile(errors, 95)),
            "max_error": float(errors.max()), "median_final": float(np.median(finals))}


def table_row(name: str, val: dict, on_paper: dict) -> str:
    return (f"| {name} | {1e3 * val['median_error']:.2f} | {1e3 * val['p95_error']:.2f} | {1e3 * val['max_error']:.2f} "
            f"| {1e3 * val['median_final']:.2f} | {1e3 * on_paper['mean_tracking_error']:.2f} "
            f"| {1e3 * on_paper['final_distance']:.2f} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--distribution", default="any_path_v1")
    ap.add_argument("--paths", type=int, default=12)
    ap.add_argument("--start", type=int, default=0, help="the first validation draw (default 0; past the runs' "
                    "--validation-paths: paths no checkpoint was chosen on)")
    ap.add_argument("--ik-trackable", type=float, metavar="METRES",
                    help="keep only the draws the Jacobian IK follows within this average error and final distance")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    try:
        trackers = [load_tracker(run) for run in args.runs]
        make_path_distribution(args.distribution)
    except (ConfigError, KeyError, ValueError) as err:
        ap.error(str(err))
    if args.start < 0 or args.paths < 1:
        ap.error(f"--start must be >= 0 and --paths >= 1, not --start {args.start} --paths {args.paths}")
    if args.ik_trackable is not None and not args.ik_trackable > 0:
        ap.error(f"--ik-trackable must be a positive distance in metres, not {args.ik_trackable}")
    robots = {t.env_config.robot for t in trackers}
    if len(robots) != 1:
        ap.error(f"the trackers are for different arms ({', '.join(sorted(map(str, robots)))}); compare one arm at a time")
    config = trackers[0].env_config
    paths = validation_paths(config, args.distribution, args.paths, start=args.start)
    draws = list(range(args.start, args.start + args.paths))
    kept_note = ""
    if args.ik_trackable is not None:
        ik_env = benchmark_env(config)
        ik = track_paths(ik_env, {"jacobian_ik": JacobianIKTracker()}, paths)["jacobian_ik"]
        kept = [i for i, m in enumerate(ik) if max(m["mean_tracking_error"], m["final_distance"]) <= args.ik_trackable]
        if not kept:
            ap.error(f"the Jacobian IK follows none of the {args.paths} draws within {args.ik_trackable} m")
        paths, draws, ik = [paths[i] for i in kept], [draws[i] for i in kept], [ik[i] for i in kept]
        kept_note = f", {len(kept)} of them followed by the Jacobian IK within {1e3 * args.ik_trackable:g} mm"
    paper = default_path(config.robot)
    first = VALIDATION_SEED + args.start
    print(f"{config.robot}: {args.paths} validation paths of {args.distribution} (seeds {first}..{first + args.paths - 1}, from home"
          f"{kept_note}) and the paper's path ({paper.n_points} points); errors in mm")
    print("| tracker | validation median | p95 | max | final median | paper path: avg error | final |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    out = {}
    for run, tracker in zip(args.runs, trackers):
        env = benchmark_env(tracker.env_config)
        val = score(env, ActorTracker(tracker.actor), paths)
        on_paper = run_episode(env, ActorTracker(tracker.actor), seed=0, options={"path": paper}).metrics()
        out[run] = {"validation": val, "paper_path": {"mean_tracking_error": on_paper["mean_tracking_error"],
                                                      "final_distance": on_paper["final_distance"]}}
        print(table_row(run, val, on_paper))
    if args.ik_trackable is not None:  # the baseline on the draws it was kept for, beside the trackers
        val = summarize(ik)
        on_paper = run_episode(ik_env, JacobianIKTracker(), seed=0, options={"path": paper}).metrics()
        out["jacobian_ik"] = {"validation": val, "paper_path": {"mean_tracking_error": on_paper["mean_tracking_error"],
                                                                "final_distance": on_paper["final_distance"]}}
        print(table_row("jacobian_ik", val, on_paper))
    if args.json:
        from pathtrack.storage import write_json

        write_json(args.json, {"distribution": args.distribution, "paths": args.paths, "start": args.start,
                               "ik_trackable_m": args.ik_trackable, "draws": draws, "results": out})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
