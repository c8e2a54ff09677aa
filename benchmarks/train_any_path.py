"""Train a general (any-path) tracker with the fast SAC on a path distribution, within a wall-clock budget.

    nice -n 10 python benchmarks/train_any_path.py --config ur5_any_path --minutes 55 --out runs/ur5_any_path

    nice -n 5 python benchmarks/train_any_path.py --config ur5_any_path --minutes 70 --num-envs 8 --out runs/ur5_any_path_n8

``pathtrack train ur5_any_path`` trains the same configuration with the project's trainer (step
budget, checkpoints, resume). With ``--num-envs N`` (> 1) the experience comes from N environments
stepped together (:func:`~pathtrack.envs.vector_env.make_vector_env`, batched physics) and each vector
step does ``--gradient-steps`` updates (default N: one update per environment step, as with one env). This script drives :class:`~pathtrack.training.fast_sac.FastSAC`
directly under a *wall-clock* budget, with a curriculum and a larger validation set: every ``--eval-every`` steps the deterministic actor is scored on a fixed validation set
drawn from the *training* distribution (seeds 10_000_000 + i; never the held-out suite), the best
actor is kept (``best_actor.npz``), and ``curve.csv`` records the progress.

``--init-from RUN`` continues a finished run's SAC (its ``model.zip``: actor, critics, optimiser state and
step count) on this run's configuration and distribution, for another ``--steps`` / ``--minutes``. The replay
buffer is not saved with a run, so the first ``--refill-steps`` transitions come from the loaded policy with
no updates; the curriculum is off (the loaded run has finished its own). Step counts in ``curve.csv`` continue
the loaded run's, and ``summary.json`` names the run it continued and that run's wall time, so the total
training a tracker cost is on record. ``--reseed N`` restarts the continued run's random streams (episodes,
exploration, minibatches) from seed N: the same continuation repeated independently, to see what a seed moves.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import time
from pathlib import Path

import numpy as np
import torch

from pathtrack.config import ConfigError, dump_config, load_run_config
from pathtrack.envs import PathTrackingEnv
from pathtrack.envs.sampled_path import benchmark_env
from pathtrack.envs.vector_env import make_vector_env
from pathtrack.pretrained import ActorTracker
from pathtrack.storage import write_json, write_text
from pathtrack.training.fast_sac import FastSAC
from pathtrack.training.numpy_policy import actor_from_model

from any_path_validation import score, validation_paths  # benchmarks/, the script's own folder

def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default="ur5_any_path")
    ap.add_argument("--out", required=True)
    ap.add_argument("--minutes", type=float, default=55.0)
    ap.add_argument("--steps", type=int, default=2_000_000)
    ap.add_argument("--eval-every", type=int, default=10_000)
    ap.add_argument("--validation-paths", type=int, default=12)
    ap.add_argument("--curriculum-steps", type=int, default=50_000)
    ap.add_argument("--distribution", default="any_path_v1")
    ap.add_argument("--num-envs", type=int, default=1, help="environments stepped together (batched physics)")
    ap.add_argument("--gradient-steps", type=int, default=None, help="updates per vector step (default: num-envs)")
    ap.add_argument("--physics-threads", type=int, default=1, help="threads of the batched physics")
    ap.add_argument("--init-from", metavar="RUN", help="continue this run's model.zip (a train_any_path.py run directory)")
    ap.add_argument("--refill-steps", type=int, default=10_000,
                    help="with --init-from: transitions collected by the loaded policy before updates resume")
    ap.add_argument("--reseed", type=int, default=None, metavar="N",
                    help="with --init-from: restart the random streams from seed N (an independent repeat of the leg)")
    ap.add_argument("overrides", nargs="*", metavar="KEY=VALUE",
                    help="config overrides, e.g. 'env.observation_terms=[joint_pos,joint_vel,target_delta]' (an ablation)")
    args = ap.parse_args(argv)
    if args.num_envs < 1:
        ap.error(f"--num-envs must be >= 1, got {args.num_envs}")
    if args.reseed is not None and (not args.init_from or args.reseed < 0):
        ap.error(f"--reseed takes a seed >= 0 and needs --init-from (a new run's seed is train.seed), got {args.reseed}")

    try:
        config = load_run_config(args.config, args.overrides)
    except ConfigError as err:
        ap.error(str(err))
    # The saved config names the distribution trained on (and the update count), so the run says what it was.
    path = config.env.path.model_copy(update={"kind": "sampler", "sampler": args.distribution})
    config = config.model_copy(update={"env": config.env.model_copy(update={"path": path})})
    if args.num_envs > 1:
        grad_steps = args.num_envs if args.gradient_steps is None else args.gradient_steps
        config = config.model_copy(update={"sac": config.sac.model_copy(update={"gradient_steps": grad_steps})})
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "config.yaml", dump_config(config))
    torch.set_num_threads(1)
    if args.num_envs > 1:
        env = make_vector_env(config.env, args.num_envs, nthread=args.physics_threads)
        sources = [e.path_source for e in env.envs]
    else:
        env = PathTrackingEnv(config.env)  # config.env.path names the distribution
        sources = [env.path_source]
    # Validation paths: the training distribution at seeds no training episode uses, from the home pose.
    eval_env = benchmark_env(config.env)
    val_paths = validation_paths(config.env, args.distribution, args.validation_paths)
    if args.init_from:
        model, previous = continued_model(Path(args.init_from), env, args.refill_steps, ap.error)
        if args.reseed is not None:
            model.reseed(args.reseed)
        args.curriculum_steps = 0
    else:
        model, previous = FastSAC.from_config(config.sac, env, seed=config.train.seed), None
    first_step = model.num_timesteps
    began = time.perf_counter()
    deadline = began + 60.0 * args.minutes
    rows, best, next_eval = [], None, first_step + args.eval_every

    def callback(steps: int) -> bool:
        nonlocal best, next_eval
        if args.curriculum_steps:
            for source in sources:
                source.set_progress(steps / args.curriculum_steps)
        if steps >= next_eval or time.perf_counter() > deadline:
            next_eval += args.eval_every
            actor = actor_from_model(model)
            m = score(eval_env, ActorTracker(actor), val_paths)
            row = {"steps": steps, "wall_time_s": round(time.perf_counter() - began, 1),
                   "train_return": float(np.mean(model.episode_returns[-20:])) if model.episode_returns else float("nan"), **m}
            rows.append(row)
            table = io.StringIO()
            writer = csv.DictWriter(table, fieldnames=list(row), lineterminator="\n")
            writer.writeheader()
            writer.writerows(rows)
            write_text(out / "curve.csv", table.getvalue())  # atomic: a killed run keeps its last curve
            print(json.dumps(row), flush=True)
            if best is None or m["median_error"] < best:
                best = m["median_error"]
                actor.save(out / "best_actor.npz")
            if time.perf_counter() > deadline:
                return False
        return True

    model.learn(env, first_step + args.steps, callback=callback)
    actor_from_model(model).save(out / "final_actor.npz")
    model.save(out / "model.zip")
    stats: dict[str, dict] = {}
    for source in sources:
        for name, st in source.stats.items():
            entry = stats.setdefault(name, {"accepted": 0, "rejected": {}, "obstacles_removed": 0})
            entry["accepted"] += st.accepted
            entry["obstacles_removed"] += st.obstacles_removed
            for reason, count in st.rejected.items():
                entry["rejected"][reason] = entry["rejected"].get(reason, 0) + count
    write_json(out / "summary.json", {"steps": model.num_timesteps, "wall_time_s": time.perf_counter() - began,
                                      "best_median_error": best, "sampler_stats": stats, "num_envs": args.num_envs,
                                      "gradient_steps": config.sac.gradient_steps,
                                      "distribution": args.distribution, "curriculum_steps": args.curriculum_steps,
                                      "reseed": args.reseed,
                                      "continued_from": previous})


def continued_model(run: Path, env, refill_steps: int, error) -> tuple[FastSAC, dict]:
    """The SAC of ``run`` (``model.zip``) ready to continue on ``env``: dimensions checked, updates held back for
    ``refill_steps`` transitions of the loaded policy (the replay buffer starts empty)."""
    file = run / "model.zip" if run.is_dir() else run
    if not FastSAC.is_fast_model(file):
        error(f"--init-from {run}: no fast-SAC model.zip there (give a train_any_path.py run directory)")
    model = FastSAC.load(file)
    obs_dim, act_dim = env.observation_space.shape[-1], env.action_space.shape[-1]
    if (model.obs_dim, model.act_dim) != (obs_dim, act_dim):
        error(f"--init-from {run}: its model observes {model.obs_dim} and acts in {model.act_dim} dimensions, this "
              f"configuration {obs_dim} and {act_dim}; continue a run with the observation terms and arm it was trained with")
    if refill_steps < model.hyper["batch_size"]:
        error(f"--refill-steps must be at least the batch size ({model.hyper['batch_size']}), got {refill_steps}")
    model.hyper["learning_starts"] = model.num_timesteps + refill_steps
    model.hyper["warmup_actions"] = "policy"
    summary = run / "summary.json" if run.is_dir() else run.parent / "summary.json"
    earlier = json.loads(summary.read_text()) if summary.is_file() else {}
    return model, {"run": str(run), "steps": model.num_timesteps, "wall_time_s": earlier.get("wall_time_s"),
                   "distribution": earlier.get("distribution"), "continued_from": earlier.get("continued_from")}


if __name__ == "__main__":
    main()
