"""The hand-written residual teachers on many paths: what a clone of them could reach, scale by scale.

    python benchmarks/residual_teacher_paths.py [--paths validation:any_path_v1[:N] | suite:v1[:N]] [--scales 0.5 1 2]
        [--deadband 0.2] [--floors 0 0.05] [--conditions nominal calibration_1cm_1deg delay_1_step] [--json out.json]

``benchmarks/residual_headroom.py`` runs the teachers on the paper's path; this runs the zero residual
(the Jacobian IK itself), "measured point" and "detect + both + unload" on each path of the spec, from
home, under each condition, through the dead band as ``residual_imitation.py --deadband`` trains its
clones, in the clones' environment (``ur5_velocity_residual_mixture`` with the observation
``residual_imitation.py --teacher detect-unload`` uses, randomisation off), and reports the median,
95th percentile and maximum average error and the failures (> 2 cm) per residual scale. A clone
cannot beat its teacher: a teacher held back by the residual's bound says the bound, not the
learning, is what to change. ``--floors`` also runs the teachers with their action components below
each floor sent as zero (``residual_imitation.py --teacher-floor``): what a clone labelled that way
could reach. Choose on ``validation:`` paths; the held-out suite is for judging.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from pathtrack.config import load_run_config
from pathtrack.envs import make_env
from pathtrack.envs.mismatch import CONDITIONS
from pathtrack.envs.sampled_path import benchmark_config
from pathtrack.evaluation import run_episode
from pathtrack.paths.sources import FixedPath
from pathtrack.robustness import FAILURE_M, home_paths
from residual_headroom import DetectingUnloadingResidual, MeasuredPointResidual, ZeroResidual  # sibling scripts
from residual_imitation import DEFAULT_TERMS, WidenedTeacher

#: The observation of ``residual_imitation.py --teacher detect-unload``: the teachers read their terms from it.
TERMS = [f"env.observation_terms=[{DEFAULT_TERMS}]", "env.residual_observe_reference_history=2"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--paths", default="validation:any_path_v1")
    parser.add_argument("--scales", type=float, nargs="+", default=[0.5, 1.0, 2.0])
    parser.add_argument("--deadband", type=float, default=0.2)
    parser.add_argument("--floors", type=float, nargs="+", default=[0.0],
                        help="teacher action components below this are sent as zero (residual_imitation.py --teacher-floor)")
    parser.add_argument("--conditions", nargs="+", default=["nominal", "calibration_1cm_1deg", "delay_1_step"],
                        choices=list(CONDITIONS))
    parser.add_argument("--json", help="write the numbers here")
    args = parser.parse_args()
    if any(not 0.0 <= f < 1.0 for f in args.floors):
        parser.error(f"--floors must be in [0, 1) (shares of the residual's bound), got {args.floors}")
    rows = []
    for scale in args.scales:
        config = load_run_config("ur5_velocity_residual_mixture", [*TERMS, "env.randomization.enabled=false",
                                 "train.eval_dynamics=nominal", "env.observation_noise=false", f"env.residual_scale={scale}",
                                 f"env.residual_deadband={args.deadband}"])  # fmt: skip
        paths = home_paths(args.paths, config.env)
        if paths is None:
            raise SystemExit(f"--paths {args.paths!r}: expected validation:DISTRIBUTION[:N] or suite:VERSION[:N]")
        teachers = {"zero (= IK)": (ZeroResidual, 0.0)}
        for floor in args.floors:
            suffix = f", floor {floor:g}" if floor else ""
            teachers |= {f"measured point{suffix}": (MeasuredPointResidual, floor),
                         f"detect + both + unload{suffix}": (DetectingUnloadingResidual, floor)}
        for name in args.conditions:
            for label, (make, floor) in teachers.items():
                errors = []
                for path in paths:
                    env = make_env(benchmark_config(config.env), perturbation=CONDITIONS[name].perturbation,
                                   path_source=FixedPath(path))  # fmt: skip
                    tracker = make() if label.startswith("zero") else WidenedTeacher(make(), args.deadband, floor)
                    errors.append(run_episode(env, tracker, seed=0).metrics()["mean_tracking_error"])
                e = 1000 * np.array(errors)
                rows.append({"scale": scale, "condition": name, "residual": label, "paths": len(e),
                             "median_mm": float(np.median(e)), "p95_mm": float(np.percentile(e, 95)),
                             "max_mm": float(e.max()), "failures": int((e > 1000 * FAILURE_M).sum())})  # fmt: skip
    print(f"{args.paths} ({rows[0]['paths']} paths), dead band {args.deadband}; average error, mm: median / p95 / max (failures)\n")
    labels = list(dict.fromkeys(r["residual"] for r in rows))
    print("| scale | condition | " + " | ".join(labels) + " |\n|---:|---|" + "---:|" * len(labels))
    for scale in args.scales:
        for name in args.conditions:
            cells = {r["residual"]: r for r in rows if r["scale"] == scale and r["condition"] == name}
            print(f"| {scale:g} | {name} | " + " | ".join(
                f"{c['median_mm']:.2f} / {c['p95_mm']:.2f} / {c['max_mm']:.1f} ({c['failures']})" for c in cells.values()) + " |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"args": vars(args), "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
