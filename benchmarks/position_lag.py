"""Is the Jacobian IK's position-mode error a lag that a residual could lead away?

    python benchmarks/position_lag.py [--conditions nominal gains_-30%] [--leads 0.5 1 2] [--lag-gains 0.5 1] [--json out.json]

In position mode the paper's IK puts the joint reference on the next path point each control step
and the PID tracks it (UR5, the paper's RRT path: 5.7 mm average error). Issue 15 asks whether a
tracker that anticipates beats it. Before training one, two measurements on ``ur5_position_residual``
(residual scale 1, so each residual below fits the action bound), one deterministic episode each:

* **where the error points**: each step's end-point error split into its component along the
  path's direction (positive: ahead of the desired point) and the rest (across the path);
* **hand-written anticipation**, as residuals on the IK's command: ``lead L`` sends ``L`` times the
  IK's own step on top of it (the reference settles ``L/(1+L)`` of a step ahead along its motion),
  ``lag gain k`` adds ``k`` times the measured joint lag ``q_ref - q`` (the reference pushed ahead by
  what the PID has not yet followed), and ``measured point`` closes the IK's loop on the measured end
  point (as ``benchmarks/residual_headroom.py`` does in velocity mode).

If leading the reference lowered the error, a learned residual would have a correction to find; if
it raises it, the error is not a lag along the path and anticipation is the wrong remedy.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from pathtrack.config import load_run_config
from pathtrack.envs import make_env
from pathtrack.envs.mismatch import CONDITIONS
from pathtrack.evaluation import run_episode
from pathtrack.metrics import along_across_errors
from residual_headroom import MeasuredPointResidual, ZeroResidual, _term  # the sibling script (benchmarks/ is on sys.path)


class LeadResidual(ZeroResidual):
    def __init__(self, lead: float) -> None:
        self.lead, self.name = lead, f"lead {lead:g}"

    def act(self, obs, env):
        scale = env.get_wrapper_attr("scale")
        return np.clip(self.lead * _term(obs, env, "ik_action") / scale, -1.0, 1.0).astype(np.float32)


class LagResidual(ZeroResidual):
    def __init__(self, gain: float) -> None:
        self.gain, self.name = gain, f"lag gain {gain:g}"

    def act(self, obs, env):
        base, scale = env.unwrapped, env.get_wrapper_attr("scale")
        lag = base.reference.q_ref - base.joint_positions()
        return np.clip(self.gain * lag / base.reference.max_increment / scale, -1.0, 1.0).astype(np.float32)


def error_split(episode) -> tuple[float, float]:
    """Mean signed along-path error (m, positive ahead) and mean across-path error (m) of an episode."""
    along, across = along_across_errors(episode.achieved, episode.desired)
    return float(along[1:].mean()), float(across[1:].mean())  # the steps the metrics average over (after each control step)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--conditions", nargs="+", default=["nominal", "gains_-30%"], choices=list(CONDITIONS))
    parser.add_argument("--leads", type=float, nargs="+", default=[0.5, 1.0, 2.0])
    parser.add_argument("--lag-gains", type=float, nargs="+", default=[0.5, 1.0])
    parser.add_argument("--json", help="write the numbers here")
    args = parser.parse_args()
    config = load_run_config("ur5_position_residual", ["env.residual_scale=1.0"])
    trackers = [ZeroResidual(), *(LeadResidual(v) for v in args.leads), *(LagResidual(k) for k in args.lag_gains),
                MeasuredPointResidual()]  # fmt: skip
    rows = []
    for name in args.conditions:
        for tracker in trackers:
            episode = run_episode(make_env(config.env, perturbation=CONDITIONS[name].perturbation), tracker, seed=0)
            m = episode.metrics()
            along, across = error_split(episode)
            rows.append({"condition": name, "residual": "zero (= IK)" if tracker.name == "zero" else tracker.name,
                         "mean_tracking_error_mm": 1000 * m["mean_tracking_error"], "final_distance_mm": 1000 * m["final_distance"],
                         "along_mm": 1000 * along, "across_mm": 1000 * across})  # fmt: skip
    print("ur5_position_residual (scale 1), the paper's path; mm: average error / final distance; "
          "mean error along the path (+ ahead) / across it\n")
    print("| condition | residual | average error | final distance | along | across |\n|---|---|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['condition']} | {r['residual']} | {r['mean_tracking_error_mm']:.2f} | {r['final_distance_mm']:.2f} "
              f"| {r['along_mm']:+.2f} | {r['across_mm']:.2f} |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
