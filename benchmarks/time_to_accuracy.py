"""Time to accuracy: wall-clock until UR5 velocity SAC tracks the Table 2 cell to the paper's error, and stays there.

    python benchmarks/time_to_accuracy.py [--configs sb3-paper fast-ln-n8] [--seeds 0 1 2] [--sb3-seeds 0]
                                          [--max-steps 100000] [--sb3-max-steps 30000] [--eval-every 2000]
                                          [--target 0.0283] [--stay 3] [--workers 1] [--json out.json]

The cell: velocity control, n = 1, terminal reward (``ur5_velocity`` with ``env.terminal_reward=true``;
the paper's Table 2 error there is 0.0283 m). Each (configuration, seed) is a real training run in a
temporary run directory, one after the other. Its periodic deterministic evaluation (every
``--eval-every`` steps, on the paper's environment: the Python PID, whatever the training env
runs) gives the average tracking error. **Time to accuracy** is the training wall-clock (the
learning curve's ``wall_time_s``: training plus evaluations) at the first evaluation of the first
``--stay`` consecutive evaluations at or below ``--target``; the run stops when the streak is
complete, or at its step cap ("not reached", with the best error seen). Configurations:

* ``sb3-paper``: Stable-Baselines3 SAC with the paper's settings, one env, the Python PID;
* ``fast-ln``: the fast backend with LayerNorm critics, one env, the Python PID;
* ``fast-ln-n8``: the fast backend with LayerNorm critics and 8 batched envs (``env.controller=mujoco``,
  ``sac.gradient_steps=8``: one update per transition, as the paper's UTD 1).

``--workers 2`` runs two trainings at a time (one torch thread each), so that SB3 and the fast
backend train side by side under the same load instead of one after the other under whatever
load each meets.

Ratios are taken within the run, on the median over **all** seeds of each configuration. A seed
that does not reach the target within its cap is a censored time: for SB3 (the numerator) it
counts as its run's wall-clock, a lower bound on its time; for the faster configuration (the
denominator) as never, an upper bound. The ratio is exact only when every seed of both reached
the target; otherwise it is a lower bound, and there is none when more than half the faster
configuration's seeds did not reach it. The machine's load average is printed: on a shared
machine it moves every figure.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import math
import multiprocessing
import json
import os
import statistics
import tempfile
from pathlib import Path

from pathtrack.config import load_run_config
from pathtrack.envs import PathTrackingEnv
from pathtrack.training import Trainer, TrainingInterrupted

CONFIGS = {
    "sb3-paper": ["train.backend=sb3"],
    "fast-ln": ["train.backend=fast", "sac.critic_layer_norm=true"],
    "fast-ln-n8": [
        "train.backend=fast",
        "sac.critic_layer_norm=true",
        "train.num_envs=8",
        "env.controller=mujoco",
        "sac.gradient_steps=8",
    ],
}


def streak_start(rows: list[dict], target: float, stay: int) -> dict | None:
    """The first evaluation row that begins ``stay`` consecutive evaluations at or below ``target``."""
    run = 0
    for i, row in enumerate(rows):
        run = run + 1 if row["mean_tracking_error"] <= target else 0
        if run == stay:
            return rows[i - stay + 1]
    return None


class _StopWhenAccurate(Trainer):
    target = 0.0
    stay = 3

    def evaluate_now(self, steps: int) -> None:
        if self.eval_env is not None and self.eval_env.config.controller != "python":
            # Accuracy is judged on the paper's environment, whichever controller the training env runs.
            self.eval_env = PathTrackingEnv(self.config.env.model_copy(update={"controller": "python"}))
        super().evaluate_now(steps)
        if streak_start(self.rows, self.target, self.stay) is not None:
            self.stop_requested = True


def run(name: str, seed: int, max_steps: int, eval_every: int, target: float, stay: int, root: Path) -> dict:
    config = load_run_config(
        "ur5_velocity",
        [
            "env.terminal_reward=true",  # Table 2's cell of the 0.0283 m target: n = 1, terminal reward
            *CONFIGS[name],
            f"train.seed={seed}",
            f"train.total_steps={max_steps}",
            f"train.eval_every={eval_every}",
            f"train.checkpoint_every={max_steps}",
            "train.save_replay_buffer=false",
        ],
    )
    trainer = _StopWhenAccurate(config, root / f"{name}-seed{seed}", show_progress=False)
    trainer.target, trainer.stay = target, stay
    try:
        trainer.train()
    except TrainingInterrupted:
        pass
    hit = streak_start(trainer.rows, target, stay)
    return {
        "config": name,
        "seed": seed,
        "reached": hit is not None,
        "steps": int(hit["steps"]) if hit else None,
        "wall_time_s": hit["wall_time_s"] if hit else None,
        "best_error": min(r["mean_tracking_error"] for r in trainer.rows),
        "steps_run": int(trainer.rows[-1]["steps"]),
        "wall_time_run_s": trainer.rows[-1]["wall_time_s"],
        "max_steps": max_steps,
        "load_average_after": os.getloadavg()[0],
    }


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None  # JSON has no infinity: "never" is null


def summarise(rows: list[dict], configs: list[str]) -> dict:
    """Per configuration: seeds reached, the median time over all seeds, and its bounds when some are censored."""
    summary = {}
    for name in configs:
        mine = [r for r in rows if r["config"] == name]
        if not mine:
            continue
        done = [r["wall_time_s"] for r in mine if r["reached"]]
        summary[name] = {
            "reached": f"{len(done)}/{len(mine)}",
            "median_wall_time_s": statistics.median(done) if len(done) == len(mine) else None,
            # A censored seed is at least its run's wall-clock, and at most never.
            "median_lower_bound_s": statistics.median(r["wall_time_s"] if r["reached"] else r["wall_time_run_s"] for r in mine),
            "median_upper_bound_s": _finite(statistics.median(r["wall_time_s"] if r["reached"] else math.inf for r in mine)),
            "steps_per_s": sum(r["steps_run"] for r in mine) / sum(r["wall_time_run_s"] for r in mine),
        }
    return summary


def ratios_against_sb3(summary: dict) -> dict:
    """SB3's median time over each other configuration's: exact, or the bound the censored seeds allow."""
    reference = summary.get("sb3-paper")
    ratios = {}
    if reference is None:
        return ratios
    for name, s in summary.items():
        if name == "sb3-paper" or s["median_upper_bound_s"] is None:
            continue  # more than half its seeds never reached the target: no bound
        exact = reference["median_wall_time_s"] is not None and s["median_wall_time_s"] is not None
        ratios[name] = {
            "x_faster_than_sb3": reference["median_lower_bound_s"] / s["median_upper_bound_s"],
            "bound": "exact" if exact else "lower (a seed did not reach the target within its cap)",
        }
    return ratios


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", nargs="+", default=["sb3-paper", "fast-ln-n8"], choices=list(CONFIGS))
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--sb3-seeds", type=int, nargs="*", default=None, help="seeds for sb3-paper (default: --seeds)")
    parser.add_argument("--max-steps", type=int, default=100_000)
    parser.add_argument("--sb3-max-steps", type=int, default=None, help="step cap for sb3-paper (default: --max-steps)")
    parser.add_argument("--eval-every", type=int, default=2000)
    parser.add_argument("--target", type=float, default=0.0283)
    parser.add_argument("--stay", type=int, default=3, help="consecutive evaluations at or below the target")
    parser.add_argument("--workers", type=int, default=1, choices=[1, 2, 3, 4], help="trainings at a time")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    load_before = os.getloadavg()
    rows = []
    plan = []
    for name in args.configs:
        sb3 = name.startswith("sb3")
        seeds = args.sb3_seeds if sb3 and args.sb3_seeds is not None else args.seeds
        cap = args.sb3_max_steps if sb3 and args.sb3_max_steps else args.max_steps
        plan += [(i, name, seed, cap) for i, seed in enumerate(seeds)]
    plan.sort(key=lambda p: p[0])  # seed by seed, so that a cut-short run still holds every configuration
    with tempfile.TemporaryDirectory() as tmp:
        if args.workers == 1:
            for _, name, seed, cap in plan:
                rows.append(run(name, seed, cap, args.eval_every, args.target, args.stay, Path(tmp)))
                print(json.dumps(rows[-1]), flush=True)
        else:
            # spawn: each worker imports torch afresh (no forked thread pools).
            context = multiprocessing.get_context("spawn")
            with concurrent.futures.ProcessPoolExecutor(args.workers, mp_context=context) as pool:
                futures = [pool.submit(run, name, seed, cap, args.eval_every, args.target, args.stay, Path(tmp))
                           for _, name, seed, cap in plan]  # fmt: skip
                for future in concurrent.futures.as_completed(futures):
                    rows.append(future.result())
                    print(json.dumps(rows[-1]), flush=True)
            rows.sort(key=lambda r: (args.configs.index(r["config"]), r["seed"]))
    load_after = os.getloadavg()
    print(f"\ntarget: mean tracking error <= {args.target} m at {args.stay} consecutive evaluations (every {args.eval_every} "
          f"steps); load average {load_before[0]:.1f} at the start, {load_after[0]:.1f} at the end ({os.cpu_count()} cores)")
    print("| config | seed | steps to accuracy | wall-clock to accuracy (s) | best error (m) | steps run | wall-clock run (s) | step cap |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        reached = (f"{r['steps']}", f"{r['wall_time_s']:.0f}") if r["reached"] else ("not reached", "–")
        print(f"| {r['config']} | {r['seed']} | {reached[0]} | {reached[1]} | {r['best_error']:.4f} | {r['steps_run']} "
              f"| {r['wall_time_run_s']:.0f} | {r['max_steps']} |")
    summary = summarise(rows, args.configs)
    for name, s in summary.items():
        if s["median_wall_time_s"] is not None:
            median = f"{s['median_wall_time_s']:.0f} s"
        elif s["median_upper_bound_s"] is not None:
            median = f"{s['median_lower_bound_s']:.0f}–{s['median_upper_bound_s']:.0f} s"
        else:
            median = f"> {s['median_lower_bound_s']:.0f} s"
        print(f"{name}: reached {s['reached']}, median time to accuracy {median}, {s['steps_per_s']:.0f} steps/s incl. evaluations")
    ratios = ratios_against_sb3(summary)
    for name, r in ratios.items():
        prefix = "" if r["bound"] == "exact" else "> "
        print(f"{name} vs sb3-paper: {prefix}{r['x_faster_than_sb3']:.1f}x shorter time to accuracy ({r['bound']})")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"args": vars(args), "load_average": [load_before, load_after], "rows": rows, "summary": summary,
                       "ratios": ratios}, fh, indent=2)  # fmt: skip


if __name__ == "__main__":
    main()
