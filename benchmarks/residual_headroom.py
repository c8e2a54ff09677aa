"""What a bounded residual could do at best: hand-written residuals under the model-mismatch conditions.

    python benchmarks/residual_headroom.py [--config ur5_velocity_residual_mixture] [--scales 0.5 1.0]
        [--rewards negative_distance log_distance] [--unload-step 0.03] [--unload-margin 12] [--json out.json]

A learned residual sends ``clip(a_ik + scale * r, -1, 1)`` with ``r`` in [-1, 1]. Before asking why
training does not find a correction, check that one exists within that bound. Hand-written
residuals (one combining two others), each run on the config's environment (randomisation off) under every condition of
``pathtrack robustness`` on the paper's path, one deterministic episode each:

* ``zero``: r = 0, the Jacobian IK itself (a check: equals the IK column of ``pathtrack robustness``);
* ``measured point``: r = (a_ik_measured - a_ik) / scale, clipped, where a_ik_measured is the IK
  closing its loop on the measured end point: what a residual that had learned to correct the
  model's end point would send;
* ``cancel in-flight``: r = -a_sent_prev / scale, clipped, from the observation's command history:
  under one step of actuation delay the previous command is still on its way, and the IK, which
  does not know it, adds its correction again.
* ``detect + both``: the two above, the in-flight cancel only once the velocity reference's
  change between steps has matched the command sent two steps ago (a delayed arm) rather than the
  last one (a prompt arm), as an exponential vote over the steps: the information
  ``env.residual_observe_reference_history`` puts in the observation.

* ``unload elbow``: the measured-point IK plus a step of ``--unload-step`` rad per control step
  in the Jacobian's null space, down the gradient of ``max(0, g² − m²)``, ``g`` the elbow's gravity
  torque (MuJoCo's ``qfrc_bias`` at zero velocity on the simulated arm's model, by finite
  differences) and ``m`` = ``--unload-margin`` N m: a posture that holds the same end point with
  the elbow's load kept under ``m``. The elbow is the joint the weak-joint condition weakens, and
  before its command reaches the weak motor's limit nothing in any observation tells a weak motor
  from a rated one, so the unloading has to happen on every arm (session 11 found the trained
  residuals that survive the weak joint doing this). ``m`` = 0 unloads as far as the posture allows.
* ``detect + both + unload``: ``detect + both`` with the unloading step added.

Neither is a tracker to ship: each knows which fault it is meant for. They bound what the residual
structure (its scale, its observation) allows, condition by condition. The second table is each
one's episode return (residual penalty included) under each reward: a correction the return does
not prefer to the zero residual is one training has no reason to find.
"""

from __future__ import annotations

import argparse
import json

import mujoco
import numpy as np

from pathtrack.baselines import JacobianIKTracker
from pathtrack.config import load_run_config
from pathtrack.envs import make_env
from pathtrack.envs.mismatch import CONDITIONS
from pathtrack.envs.residual import delay_vote_step
from pathtrack.deploy.contract import observation_layout, observation_terms_and_sizes
from pathtrack.evaluation import run_episode
from pathtrack.robots.kinematics import damped_least_squares


class ZeroResidual:
    name = "zero"

    def reset(self, env) -> None:
        pass

    def act(self, obs, env):
        return np.zeros(env.action_space.shape, dtype=np.float32)


class MeasuredPointResidual(ZeroResidual):
    name = "measured point"

    def __init__(self) -> None:
        self.measured = JacobianIKTracker(feedback="measured")

    def act(self, obs, env):
        a_ik = _term(obs, env, "ik_action")
        a_measured = np.asarray(self.measured.act(obs, env), dtype=np.float32)
        return np.clip((a_measured - a_ik) / env.get_wrapper_attr("scale"), -1.0, 1.0).astype(np.float32)


class CancelInFlightResidual(ZeroResidual):
    name = "cancel in-flight"

    def act(self, obs, env):
        dof = env.action_space.shape[0]
        previous = _term(obs, env, "command_history")[:dof]  # newest first
        return np.clip(-previous / env.get_wrapper_attr("scale"), -1.0, 1.0).astype(np.float32)


class DetectingResidual(ZeroResidual):
    name = "detect + both"

    def __init__(self) -> None:
        self.measured = MeasuredPointResidual()

    def reset(self, env) -> None:
        self.previous_reference, self.delay_vote = None, 0.0

    def act(self, obs, env):
        dof = env.action_space.shape[0]
        sent = _term(obs, env, "command_history").reshape(-1, dof)  # newest first
        reference = env.unwrapped.reference
        if self.previous_reference is not None and len(sent) > 1:
            applied = (reference.dq_ref - self.previous_reference) / reference.max_increment
            self.delay_vote = delay_vote_step(self.delay_vote, applied, sent[0], sent[1])
        self.previous_reference = reference.dq_ref.copy()
        residual = self.measured.act(obs, env)
        if self.delay_vote > 0.5:
            residual = residual - sent[0] / env.get_wrapper_attr("scale")
        return np.clip(residual, -1.0, 1.0).astype(np.float32)


class UnloadingResidual(ZeroResidual):
    name = "unload elbow"
    ELBOW = 2

    def __init__(self, step: float = 0.03, margin_nm: float = 12.0, fd_eps: float = 1e-4) -> None:
        self.step, self.margin_squared, self.fd_eps = step, margin_nm**2, fd_eps

    def reset(self, env) -> None:
        self.scratch = mujoco.MjData(env.unwrapped.model)

    def _excess_load(self, base, q: np.ndarray) -> float:
        d = self.scratch
        d.qpos[:] = base.data.qpos
        d.qpos[base.kinematics.qpos_adr] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(base.model, d)
        return max(0.0, float(d.qfrc_bias[base.kinematics.dof_adr[self.ELBOW]] ** 2) - self.margin_squared)

    def act(self, obs, env):
        base, ref = env.unwrapped, env.unwrapped.reference
        q = base.joint_positions()
        jacobian = base.kinematics.jacobian(q)
        dq = damped_least_squares(jacobian, base.path.target_at(base.step_count + 1) - base.end_point(), 0.01)
        load = self._excess_load(base, q)
        grad = np.array([(self._excess_load(base, q + self.fd_eps * e) - load) / self.fd_eps for e in np.eye(len(q))])
        null_step = -(np.eye(len(q)) - np.linalg.pinv(jacobian) @ jacobian) @ grad
        norm = float(np.linalg.norm(null_step))
        if norm > 0.0:  # under the margin the gradient is zero: the IK's own posture
            dq = dq + self.step * null_step / norm
        action = np.clip((dq / base.control_dt - ref.dq_ref) / ref.max_increment, -1.0, 1.0)
        return np.clip((action - _term(obs, env, "ik_action")) / env.get_wrapper_attr("scale"), -1.0, 1.0).astype(np.float32)


class DetectingUnloadingResidual(DetectingResidual):
    name = "detect + both + unload"

    def __init__(self, step: float = 0.03, margin_nm: float = 12.0) -> None:
        super().__init__()
        self.measured = UnloadingResidual(step, margin_nm)  # the measured-point IK with the unloading step

    def reset(self, env) -> None:
        super().reset(env)
        self.measured.reset(env)


def _term(obs: np.ndarray, env, name: str) -> np.ndarray:
    """One named term of the residual's observation, located as the export contract locates it."""
    terms, sizes = observation_terms_and_sizes(env)
    for entry in observation_layout(terms, sizes, target_scale=1.0):
        if entry["term"] == name:
            return np.asarray(obs[entry["start"]:entry["stop"]], dtype=np.float32)
    raise SystemExit(f"the residual observation has no {name!r} term (terms: {list(terms)})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--config", default="ur5_velocity_residual_mixture")
    parser.add_argument("--scales", type=float, nargs="+", default=[0.5, 1.0])
    parser.add_argument("--rewards", nargs="+", default=["negative_distance", "log_distance"],
                        help="env.reward values to score the returns under (the first also gives the error table)")
    parser.add_argument("--unload-step", type=float, default=0.03, help="the unload elbow residual's null-space step (rad per control step)")
    parser.add_argument("--unload-margin", type=float, default=12.0, help="the elbow gravity torque (N m) it unloads down to")
    parser.add_argument("--json", help="write the numbers here")
    args = parser.parse_args()

    rows = []
    for scale in args.scales:
        for reward in args.rewards:
            config = load_run_config(args.config, ["env.randomization.enabled=false", "train.eval_dynamics=nominal",
                                                   "env.observation_noise=false", f"env.residual_scale={scale}",
                                                   f"env.reward={reward}"])
            if config.env.action_mode != "residual" or config.env.residual_observe_history < 1 or not config.env.residual_observe_ik:
                raise SystemExit(f"{args.config}: needs env.action_mode residual with residual_observe_ik and residual_observe_history >= 1")
            for name, condition in CONDITIONS.items():
                for tracker in (ZeroResidual(), MeasuredPointResidual(), CancelInFlightResidual(), DetectingResidual(),
                                UnloadingResidual(args.unload_step, args.unload_margin),
                                DetectingUnloadingResidual(args.unload_step, args.unload_margin)):
                    env = make_env(config.env, perturbation=condition.perturbation)
                    episode = run_episode(env, tracker, seed=0)
                    m = episode.metrics()
                    rows.append({"scale": scale, "reward": reward, "condition": name, "residual": tracker.name,
                                 "mean_tracking_error_mm": 1000 * m["mean_tracking_error"],
                                 "final_distance_mm": 1000 * m["final_distance"],
                                 "return": float(episode.rewards.sum())})

    trackers = ("zero", "measured point", "cancel in-flight", "detect + both", "unload elbow", "detect + both + unload")
    print(f"{args.config}, the paper's path; average error / final distance in mm\n")
    print("| scale | condition | " + " | ".join(trackers) + " |")
    print("|---:|---|" + "---:|" * len(trackers))
    for scale in args.scales:
        for name in CONDITIONS:
            cells = {r["residual"]: r for r in rows if r["scale"] == scale and r["condition"] == name and r["reward"] == args.rewards[0]}
            print(f"| {scale:g} | {name} | " + " | ".join(
                f"{cells[t]['mean_tracking_error_mm']:.1f} / {cells[t]['final_distance_mm']:.1f}" for t in trackers) + " |")
    print("\nepisode return (residual penalty included); bold: above the zero residual's\n")
    print("| scale | reward | condition | " + " | ".join(trackers) + " |")
    print("|---:|---|---|" + "---:|" * len(trackers))
    for scale in args.scales:
        for reward in args.rewards:
            for name in CONDITIONS:
                cells = {r["residual"]: r["return"] for r in rows if r["scale"] == scale and r["condition"] == name and r["reward"] == reward}
                print(f"| {scale:g} | {reward} | {name} | " + " | ".join(
                    (f"**{cells[t]:.1f}**" if cells[t] > cells["zero"] else f"{cells[t]:.1f}") for t in trackers) + " |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"config": args.config, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    main()
