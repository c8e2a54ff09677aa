"""Results table for the README: each paper experiment trained from scratch, then compared with Jacobian IK.

    python benchmarks/learned_trackers.py [--steps-scale 1.0] [--only NAME ...] [--out benchmarks/results]

For each experiment: SAC/DQN with the paper's hyperparameters on this machine, the deterministic
policy's average tracking error and final end-point distance on the default path, the wall-clock
time and environment steps the training took, and the Jacobian baseline on the same path. Writes
``results.json`` and ``results.md`` into ``--out`` and prints the table. Long: run it by hand,
not in CI.
"""

from __future__ import annotations

import argparse
import json
import platform
from pathlib import Path

from pathtrack.config import load_run_config
from pathtrack.training import evaluate_run, train

#: name: (shipped config, overrides, the paper's figures (average error, final distance) or None)
EXPERIMENTS = {
    "ur5_velocity_tr": ("ur5_velocity", ["env.terminal_reward=true"], (0.0283, 0.0083), "Table 2, n=1, terminal reward"),
    "ur5_position_tr": ("ur5_position", ["env.terminal_reward=true"], (0.0335, 0.0316), "Table 1, n=1, terminal reward"),
    "two_link_dqn": ("two_link_dqn", [], None, "Figure 3"),
    "iiwa7_velocity": ("iiwa7_velocity", [], None, "Figure 9"),
}


def run(name: str, out: Path, steps_scale: float) -> dict:
    config_name, overrides, paper, where = EXPERIMENTS[name]
    base = load_run_config(config_name)
    steps = max(1000, int(base.train.total_steps * steps_scale))
    config = load_run_config(config_name, overrides + [f"train.total_steps={steps}", f"name={name}"])
    run_dir = out / name
    result = train(config, run_dir, show_progress=True)
    evaluation = evaluate_run(run_dir)
    m = evaluation["metrics"]
    return {
        "name": name,
        "paper_cell": where,
        "paper": paper,
        "steps": result.steps,
        "wall_time_s": result.wall_time_s,
        "policy": {k: m["policy"][k]["mean"] for k in ("mean_tracking_error", "final_distance", "smoothness", "energy_abs")},
        "jacobian_ik": {k: m["jacobian_ik"][k]["mean"] for k in ("mean_tracking_error", "final_distance", "smoothness", "energy_abs")},
    }


def table(rows: list[dict]) -> str:
    lines = [
        "| experiment | paper (avg error / final distance, m) | policy avg error (m) | policy final distance (m) "
        "| Jacobian IK avg error / final (m) | env steps | wall-clock |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        paper = f"{r['paper'][0]:.4f} / {r['paper'][1]:.4f}" if r["paper"] else "–"
        p, j = r["policy"], r["jacobian_ik"]
        lines.append(
            f"| {r['name']} ({r['paper_cell']}) | {paper} | {p['mean_tracking_error']:.4f} | {p['final_distance']:.4f} "
            f"| {j['mean_tracking_error']:.4f} / {j['final_distance']:.4f} | {r['steps']} | {r['wall_time_s'] / 60:.1f} min |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", choices=sorted(EXPERIMENTS), default=None)
    parser.add_argument("--steps-scale", type=float, default=1.0, help="multiply each config's total_steps")
    parser.add_argument("--out", default="benchmarks/results")
    args = parser.parse_args()
    out = Path(args.out)
    rows = [run(name, out, args.steps_scale) for name in (args.only or EXPERIMENTS)]
    text = f"machine: {platform.machine()}, {platform.python_version()}\n\n" + table(rows)
    print(text)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(rows, indent=2))
    (out / "results.md").write_text(text + "\n")


if __name__ == "__main__":
    main()
