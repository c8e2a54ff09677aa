"""Wall-clock time until UR5 velocity-control SAC first reaches a tracking error, fast backend vs SB3.

    python benchmarks/time_to_accuracy.py [--seeds 0 1 2] [--max-steps 60000] [--eval-every 2000]
                                          [--target 0.0283] [--json out.json]

Each (backend, seed) is a real training run of the shipped ``ur5_velocity`` config (paper SAC,
UTD 1) in a temporary run directory. Its periodic deterministic evaluation gives the average
tracking error; the run stops at the first evaluation at or below ``--target`` m (0.0283 m is the
paper's Table 2 UR5 velocity-control error) or at ``--max-steps``. Reported: steps and wall-clock
seconds (training plus evaluations, as the learning curve's ``wall_time_s``) to the target, or
"not reached" with the best error seen. The full version takes hours; try
``--seeds 0 --max-steps 6000 --eval-every 1000`` for a check that it runs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from pathlib import Path

from pathtrack.config import load_run_config
from pathtrack.training import Trainer, TrainingInterrupted


class _StopAtTarget(Trainer):
    target = 0.0

    def evaluate_now(self, steps: int, train_return: float) -> None:
        super().evaluate_now(steps, train_return)
        if self.rows[-1]["mean_tracking_error"] <= self.target:
            self.stop_requested = True


def run(backend: str, seed: int, max_steps: int, eval_every: int, target: float, root: Path) -> dict:
    config = load_run_config(
        "ur5_velocity",
        [
            "env.terminal_reward=true",  # Table 2's cell of the 0.0283 m target: n = 1, terminal reward
            f"train.backend={backend}",
            f"train.seed={seed}",
            f"train.total_steps={max_steps}",
            f"train.eval_every={eval_every}",
            f"train.checkpoint_every={max_steps}",
            "train.save_replay_buffer=false",
        ],
    )
    trainer = _StopAtTarget(config, root / f"{backend}-seed{seed}", show_progress=False)
    trainer.target = target
    try:
        trainer.train()
    except TrainingInterrupted:
        pass
    hit = next((r for r in trainer.rows if r["mean_tracking_error"] <= target), None)
    return {
        "backend": backend,
        "seed": seed,
        "reached": hit is not None,
        "steps": int(hit["steps"]) if hit else None,
        "wall_time_s": hit["wall_time_s"] if hit else None,
        "best_error": min(r["mean_tracking_error"] for r in trainer.rows),
        "steps_run": int(trainer.rows[-1]["steps"]),
        "wall_time_run_s": trainer.rows[-1]["wall_time_s"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--max-steps", type=int, default=60_000)
    parser.add_argument("--eval-every", type=int, default=2000)
    parser.add_argument("--target", type=float, default=0.0283)
    parser.add_argument("--backends", nargs="+", default=["fast", "sb3"], choices=["fast", "sb3"])
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            for backend in args.backends:
                rows.append(run(backend, seed, args.max_steps, args.eval_every, args.target, Path(tmp)))
    print(f"target: mean tracking error <= {args.target} m; at most {args.max_steps} steps, evaluated every {args.eval_every}")
    print("| backend | seed | steps to target | wall-clock to target (s) | best error (m) | steps run | wall-clock run (s) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        reached = (f"{r['steps']}", f"{r['wall_time_s']:.0f}") if r["reached"] else ("not reached", "–")
        print(f"| {r['backend']} | {r['seed']} | {reached[0]} | {reached[1]} | {r['best_error']:.4f} | {r['steps_run']} | {r['wall_time_run_s']:.0f} |")
    summary = {}
    for backend in args.backends:
        mine = [r for r in rows if r["backend"] == backend]
        done = [r["wall_time_s"] for r in mine if r["reached"]]
        summary[backend] = {
            "reached": f"{len(done)}/{len(mine)}",
            "median_wall_time_s": statistics.median(done) if done else None,
            "steps_per_s": sum(r["steps_run"] for r in mine) / sum(r["wall_time_run_s"] for r in mine),
        }
        print(f"{backend}: reached {summary[backend]['reached']}, median time to target "
              f"{summary[backend]['median_wall_time_s']}, {summary[backend]['steps_per_s']:.0f} steps/s incl. evaluations")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"args": vars(args), "rows": rows, "summary": summary}, fh, indent=2)


if __name__ == "__main__":
    main()
