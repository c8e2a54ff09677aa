"""The planar two-link arm's desired path: the paper's Eq. 14 curve, sampled once per control step.

Eq. 14 is the two-link forward kinematics with both joints turning at constant rates
(theta1 = omega1 t, theta2 = omega2 t), so the curve is reachable by construction and its ideal
joint trajectory is linear in time. With omega1 = omega2 = 1 rad/s it starts at (l1 + l2, 0) =
(1.8, 0), the arm fully stretched (outer workspace boundary), and at t = pi reaches
(l2 - l1, 0) = (-0.2, 0), the arm fully folded (inner boundary): both are kinematic singularities.
"""

from __future__ import annotations

import math

import numpy as np

from pathtrack.paths.path import DesiredPath

#: One lap of the curve at omega1 = 1 rad/s (the paper gives no duration).
DEFAULT_DURATION = 2.0 * math.pi
#: Control period (s) at which a new desired point falls due (the paper does not state it).
DEFAULT_CONTROL_DT = 0.02


def two_link_curve(
    l1: float = 1.0,
    l2: float = 0.8,
    omega1: float = 1.0,
    omega2: float = 1.0,
    duration: float = DEFAULT_DURATION,
    control_dt: float = DEFAULT_CONTROL_DT,
) -> DesiredPath:
    """Eq. 14 sampled at t_k = k * control_dt, k = 0 .. floor(duration / control_dt) (t = 0 included).

    x*(t) = l2 cos(omega1 t + omega2 t) + l1 cos(omega1 t),
    y*(t) = l2 sin(omega1 t + omega2 t) + l1 sin(omega1 t).
    Point k is due at control step k. Defaults: the paper's l1 = 1.0 m, l2 = 0.8 m,
    omega1 = omega2 = 1 rad/s; one lap (2 pi s) at 0.02 s per step gives 315 points.
    """
    for label, value in (("l1", l1), ("l2", l2), ("duration", duration), ("control_dt", control_dt)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"two_link_curve: {label} must be a positive number, got {value!r}")
    for label, value in (("omega1", omega1), ("omega2", omega2)):
        if not math.isfinite(value):
            raise ValueError(f"two_link_curve: {label} must be finite, got {value!r}")
    # The small tolerance keeps e.g. duration = 1.0, dt = 0.1 at 11 samples despite 1.0 / 0.1 = 9.999...
    last_k = int(math.floor(duration / control_dt + 1e-9))
    t = np.arange(last_k + 1) * control_dt
    theta1 = omega1 * t
    theta12 = (omega1 + omega2) * t
    points = np.column_stack((l2 * np.cos(theta12) + l1 * np.cos(theta1), l2 * np.sin(theta12) + l1 * np.sin(theta1)))
    return DesiredPath.one_point_per_step(points, name="two_link_eq14")
