"""One episode loop for every tracker, learned or classic, and the record it leaves.

A tracker is anything with ``reset(env)`` and ``act(obs, env) -> action``: a trained policy
(which reads only the observation) or the Jacobian baseline (which reads the model). Both run
through the same environment, the same PID layer and the same metrics.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from pathtrack import metrics


class Tracker(Protocol):
    name: str

    def reset(self, env) -> None: ...

    def act(self, obs: np.ndarray, env) -> Any: ...


@dataclass
class Episode:
    """What happened in one episode. Row 0 of ``achieved``/``desired`` is the state at reset."""

    achieved: np.ndarray  # (T+1, d) end point after each control step
    desired: np.ndarray  # (T+1, d) path point due at each control step
    path_points: np.ndarray  # (N, d) the whole desired path
    rewards: np.ndarray  # (T,)
    torques: np.ndarray  # (T, dof) last physics step of each control step
    contacts: np.ndarray  # (T,) robot-obstacle contacts per control step
    energy: float  # J, net, at the physics rate
    energy_abs: float  # J, sum of |power|
    terminated: bool
    truncated: bool
    diverged: bool
    success: bool
    tracker: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def steps(self) -> int:
        return len(self.rewards)

    def metrics(self) -> dict[str, float]:
        """The paper's figures of merit for this episode (see :mod:`pathtrack.metrics`)."""
        achieved, desired = self.achieved[1:], self.desired[1:]
        return {
            "mean_tracking_error": metrics.mean_tracking_error(achieved, desired),
            "max_tracking_error": metrics.max_tracking_error(achieved, desired),
            "mean_path_deviation": metrics.mean_path_deviation(achieved, self.path_points),
            "final_distance": metrics.final_distance(self.achieved, self.path_points[-1]),
            "smoothness": metrics.smoothness(self.achieved),
            "energy": self.energy,
            "energy_abs": self.energy_abs,
            "contact_steps": float(metrics.contact_steps(self.contacts)),
            "return": float(self.rewards.sum()),
            "steps": float(self.steps),
            "success": float(self.success),
            "diverged": float(self.diverged),
        }


def run_episode(env, tracker: Tracker, seed: int | None = None, options: dict | None = None) -> Episode:
    """Roll out one episode of ``tracker`` on ``env`` and record it."""
    base = env.unwrapped
    obs, info = env.reset(seed=seed, options=options)
    tracker.reset(env)
    achieved, desired = [info["ee_pos"]], [info["target_pos"]]
    rewards, torques, contacts = [], [], []
    terminated = truncated = False
    while not (terminated or truncated):
        action = tracker.act(obs, env)
        obs, reward, terminated, truncated, info = env.step(action)
        achieved.append(info["ee_pos"])
        desired.append(info["target_pos"])
        rewards.append(reward)
        torques.append(info["torque"])
        contacts.append(info["contacts"])
    return Episode(
        achieved=np.array(achieved),
        desired=np.array(desired),
        path_points=np.array(base.path.points),
        rewards=np.array(rewards, dtype=float),
        torques=np.array(torques),
        contacts=np.array(contacts),
        energy=float(info["energy"]),
        energy_abs=float(info["energy_abs"]),
        terminated=bool(terminated),
        truncated=bool(truncated),
        diverged=bool(info["diverged"]),
        success=bool(info["is_success"]),
        tracker=getattr(tracker, "name", type(tracker).__name__),
    )
