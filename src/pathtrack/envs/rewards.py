"""Rewards of the path-tracking MDP and the look-ahead index of Eq. 15."""

from __future__ import annotations

import math

import numpy as np


def lookahead_step(t: int, n: int) -> int:
    """tau(t, n) of Eq. 15: the control step whose path point the reward at step ``t`` compares against.

    n = 1 gives t (the point due now); n > 1 gives the next multiple of n after t,
    n * (floor(t / n) + 1), so the target jumps ahead in strides of n points.
    """
    if n < 1:
        raise ValueError(f"interval n must be >= 1, got {n}")
    if n == 1:
        return t
    return n * (t // n + 1)


def negative_distance(target: np.ndarray, position: np.ndarray) -> float:
    """Eq. 15: r = -||p* - p||."""
    return -float(math.dist(target, position))


def exp_negative_distance(target: np.ndarray, position: np.ndarray) -> float:
    """Section 4.1 (two-link arm): r = exp(-||p* - p||)."""
    return math.exp(-math.dist(target, position))


def log_distance(target: np.ndarray, position: np.ndarray, epsilon: float = 0.001) -> float:
    """Not in the paper: r = -ln(1 + ||p* - p|| / epsilon). About -d/epsilon below epsilon, logarithmic
    above: going from 12 mm to 3 mm pays as much as from 120 to 30 mm. Eq. 15's -d pays 0.009 a step
    for the first, which a residual penalty or the terminal bonus outweighs, so millimetres go unlearned."""
    return -math.log1p(math.dist(target, position) / epsilon)


def log_linear_distance(target: np.ndarray, position: np.ndarray, epsilon: float = 0.001, weight: float = 20.0) -> float:
    """Not in the paper: r = -weight * ||p* - p|| - ln(1 + ||p* - p|| / epsilon). The log term pays for the last
    millimetres (its slope 1 / (epsilon + d) is 1000 per m at 0 against the linear 20); the linear term keeps
    paying for large errors, where the log term flattens (at 0.1 m its slope is 10 per m, the linear term's 20),
    so a policy that has lost the path still gains by coming back."""
    d = math.dist(target, position)
    return -weight * d - math.log1p(d / epsilon)


REWARDS = {"negative_distance": negative_distance, "exp_negative_distance": exp_negative_distance,
           "log_distance": log_distance, "log_linear_distance": log_linear_distance}


def terminal_bonus(config, goal_distance: float) -> float:
    """The bonus for reaching the goal (paper: "a larger reward"; its size and shape are not given).

    ``constant``: ``terminal_bonus`` anywhere inside ``goal_tolerance``. ``proximity``:
    ``terminal_bonus * (1 - d / goal_tolerance)``, which keeps paying for precision inside the
    tolerance (a constant bonus gives no reason to end at 0.01 m rather than 0.049 m).
    """
    if config.terminal_bonus_shape == "constant":
        return config.terminal_bonus
    return config.terminal_bonus * max(0.0, 1.0 - goal_distance / config.goal_tolerance)


def effort_penalty(config, action_change: np.ndarray, torques: np.ndarray, dt: float, step_abs_work: float) -> float:
    """The optional effort terms subtracted from the reward (all weights 0 by default: the paper's reward).

    * ``reward_action_rate_weight * ||a_t - a_(t-1)||^2`` on the normalised actions (smooth commands);
    * ``reward_torque_weight * sum_k ||tau_k||^2 dt`` over the step's physics steps (N^2 m^2 s);
    * ``reward_power_weight * sum_k sum_i |tau_ik dq_ik| dt``, the step's absolute mechanical work
      (J, the figure Table 6 reports, under ``env.energy_rule``).
    """
    penalty = 0.0
    if config.reward_action_rate_weight:
        penalty += config.reward_action_rate_weight * float(np.dot(action_change, action_change))
    if config.reward_torque_weight:
        penalty += config.reward_torque_weight * float(np.einsum("ij,ij->", torques, torques)) * dt
    if config.reward_power_weight:
        penalty += config.reward_power_weight * step_abs_work
    return penalty
