"""Ship a trained general tracker in the package: its actor, its config and the held-out results it shipped with.

    python benchmarks/ship_tracker.py runs/ur5_any_path --name ur5_any_path [--actor best_actor.npz]

Benchmarks the run's actor and Jacobian IK on the held-out suite of its arm (the suite is only
ever used here and in `pathtrack benchmark`, never to choose a model during training), then writes
``src/pathtrack/pretrained/NAME/{actor.npz, config.yaml, benchmark.json}``.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

from pathtrack.evaluation.any_path import benchmark_policy
from pathtrack.pretrained import PRETRAINED_DIR
from pathtrack.storage import write_json


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--name", required=True)
    ap.add_argument("--actor", default="best_actor.npz")
    ap.add_argument("--suite", default="v1")
    args = ap.parse_args()
    run = Path(args.run)
    staging = run / f"ship_{args.name}"
    staging.mkdir(exist_ok=True)
    shutil.copyfile(run / args.actor, staging / "actor.npz")
    shutil.copyfile(run / "config.yaml", staging / "config.yaml")
    result = benchmark_policy(staging, suite=args.suite)
    training = json.loads((run / "summary.json").read_text()) if (run / "summary.json").is_file() else {}
    shipped = {
        "tracker": args.name,
        "actor_file": args.actor,
        "suite": args.suite,
        "robot": result["robot"],
        "summary": result["summary"],
        "per_path": result["per_path"],
        "training": {**{k: training.get(k) for k in (
            "steps", "wall_time_s", "distribution", "curriculum_steps", "num_envs", "gradient_steps", "continued_from")},
            "total_wall_time_s": total_wall_time(training)},
        "command": f"pathtrack benchmark {args.name} --suite {args.suite}",
    }
    write_json(staging / "benchmark.json", shipped)
    target = PRETRAINED_DIR / args.name
    target.mkdir(exist_ok=True)
    for name in ("actor.npz", "config.yaml", "benchmark.json"):
        shutil.copyfile(staging / name, target / name)
        (target / name).chmod(0o644)
    print(result["table"])
    print(f"shipped to {target}")


def total_wall_time(summary: dict) -> float | None:
    """Training time of the run and of every run it continued (``train_any_path.py --init-from``), in s."""
    total, leg = 0.0, summary
    while leg:
        if leg.get("wall_time_s") is None:
            return None
        total += leg["wall_time_s"]
        leg = leg.get("continued_from")
    return total if summary else None


if __name__ == "__main__":
    main()
