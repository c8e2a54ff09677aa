"""Environment step throughput per arm, against the raw mj_step rate of the same model in the same run.

    python benchmarks/env_throughput.py [--steps 3000] [--json out.json]

For each arm and command mode: control steps per second of PathTrackingEnv.step (PID at the
physics rate, ``substeps`` MuJoCo steps, observation, reward), and the ratio of its cost to
``substeps`` bare ``mujoco.mj_step`` calls on the same model (1.0 would be no overhead at all).
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import mujoco
import numpy as np

from pathtrack.envs import PathTrackingEnv


def measure(robot: str, mode: str, steps: int, seed: int = 0) -> dict:
    env = PathTrackingEnv(robot=robot, control_mode=mode)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-0.2, 0.2, size=(steps, env.robot.dof)).astype(np.float32)
    env.reset(seed=seed)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    env_time = time.perf_counter() - start

    data = mujoco.MjData(env.model)
    data.qpos[:] = env.data.qpos
    n_physics = steps * env.substeps
    start = time.perf_counter()
    for _ in range(n_physics):
        mujoco.mj_step(env.model, data)
    physics_time = time.perf_counter() - start
    return {
        "robot": robot,
        "mode": mode,
        "substeps": env.substeps,
        "env_steps_per_s": steps / env_time,
        "env_step_us": 1e6 * env_time / steps,
        "physics_only_us": 1e6 * physics_time / steps,
        "overhead_ratio": env_time / physics_time,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = [measure(r, m, args.steps) for r in ("two_link", "ur5", "iiwa7") for m in ("position", "velocity")]
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}, mujoco {mujoco.__version__}")
    print("| arm | mode | substeps | env steps/s | env step (us) | substeps of mj_step alone (us) | ratio |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['robot']} | {r['mode']} | {r['substeps']} | {r['env_steps_per_s']:.0f} | {r['env_step_us']:.0f} "
            f"| {r['physics_only_us']:.0f} | {r['overhead_ratio']:.2f} |"
        )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
