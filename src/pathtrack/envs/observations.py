"""Observation terms: the paper's observations are concatenations of these named pieces.

A term reads the environment's current state and returns a flat float vector of a fixed size.
Adding a term (say, several look-ahead path points) is adding one function here and naming it
in ``EnvConfig``-driven term lists; nothing else changes. Each arm's default terms are data on
its spec (``RobotSpec.observation_terms``; the paper's: two-link ``[q, dq, x, y, x*, y*]``,
UR5 / iiwa ``[q, dq, Delta x, Delta y, Delta z]``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np

if TYPE_CHECKING:
    from pathtrack.envs.tracking_env import PathTrackingEnv

TermFn = Callable[["PathTrackingEnv"], np.ndarray]


def joint_pos(env: PathTrackingEnv) -> np.ndarray:
    return env.joint_positions()


def joint_vel(env: PathTrackingEnv) -> np.ndarray:
    return env.joint_velocities()


def sin_cos(q: np.ndarray) -> np.ndarray:
    """[sin q, cos q] along the last axis: angles 2 pi apart look the same, as they are to the arm's kinematics
    and gravity, and every input stays in [-1, 1] however far a joint turns (a wrist at -5.1 rad reads as 1.2 rad)."""
    return np.concatenate([np.sin(q), np.cos(q)], axis=-1)


def joint_pos_sincos(env: PathTrackingEnv) -> np.ndarray:
    return sin_cos(env.joint_positions())


def ee_pos(env: PathTrackingEnv) -> np.ndarray:
    return env.config.target_scale * env.end_point()


def target_pos(env: PathTrackingEnv) -> np.ndarray:
    """The path point the next reward will be judged against."""
    return env.config.target_scale * env.next_target()


def _target_delta(env: PathTrackingEnv) -> np.ndarray:
    return env.next_target() - env.end_point()


def target_delta(env: PathTrackingEnv) -> np.ndarray:
    """p* - p: the displacement from the end point to the next judged path point (the paper's Delta x, y, z)."""
    return env.config.target_scale * _target_delta(env)


def model_error(env: PathTrackingEnv) -> np.ndarray:
    """p - f(q): the measured end point minus where the kinematic model (the Jacobian IK's) puts it at the
    measured angles. Zero on the nominal arm; a calibration error shows here, which ``target_delta`` alone
    mixes with the tracking error. Needs no sensor beyond the paper's: its Delta already uses the measured p."""
    return env.config.target_scale * (env.end_point() - env.kinematics.position(env.joint_positions()))


def joint_pos_ref(env: PathTrackingEnv) -> np.ndarray:
    """The joint position reference the PID tracks (not in the paper's observation)."""
    return env.reference.q_ref.copy()


def joint_pos_ref_delta(env: PathTrackingEnv) -> np.ndarray:
    """q_ref - q: how far the PID's position set-point leads the measured angles. Position mode's counterpart of
    ``joint_vel_ref`` for a general tracker: the increments accumulate into q_ref, and the lag is what the PID is
    still turning; small and bounded where q_ref itself wanders over several radians."""
    return env.reference.q_ref - env.joint_positions()


def joint_vel_ref(env: PathTrackingEnv) -> np.ndarray:
    """The joint velocity reference the policy's increments accumulate into (not in the paper's observation)."""
    return env.reference.dq_ref.copy()


# --- terms for general tracking (any path): what is coming, not only the next point -------------
#: Control steps ahead of now whose path points form the look-ahead window: dense near, sparse far,
#: 0.8 s of path at the UR5's and iiwa's 0.05 s step (a corner is seen 16 steps before it arrives).
PATH_WINDOW_OFFSETS = (1, 2, 4, 8, 16)


# Pure functions of (path, step, state): the single env's terms below and the batched env's rows
# (pathtrack.envs.vector_env) both call them, so the two stay the same operations.
def window_points(path, step: int, end_point: np.ndarray) -> np.ndarray:
    """P*[t + k] - p for k in :data:`PATH_WINDOW_OFFSETS` (past the path's end: its last point), (K, d)."""
    steps = step + np.asarray(PATH_WINDOW_OFFSETS, dtype=float)
    return path.targets_at(steps) - end_point


def path_velocity_at(path, step: int, control_dt: float) -> np.ndarray:
    """(P*[t + 1] - P*[t]) / control_dt: how fast the desired point moves over the coming step (m/s)."""
    return (path.target_at(step + 1) - path.target_at(step)) / control_dt


def in_frame(site_xmat: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """World-frame vectors (..., d) expressed in a site's frame (its ``site_xmat``; planar arms: its xy-rotation)."""
    rotation = site_xmat.reshape(3, 3)
    d = vectors.shape[-1]
    return vectors @ rotation[:d, :d]  # row vectors: v @ R = (R^T v^T)^T


def _window_points(env: PathTrackingEnv) -> np.ndarray:
    return window_points(env.path, env.step_count, env.end_point())


def _path_velocity(env: PathTrackingEnv) -> np.ndarray:
    return path_velocity_at(env.path, env.step_count, env.control_dt)


def _to_ee_frame(env: PathTrackingEnv, vectors: np.ndarray) -> np.ndarray:
    """World-frame vectors (..., d) expressed in the end-effector site's frame."""
    return in_frame(env.data.site_xmat[env.readout.site_id], vectors)


def path_window(env: PathTrackingEnv) -> np.ndarray:
    """The look-ahead window relative to the end point, base frame (the arms' bases sit at the world origin)."""
    return env.config.target_scale * _window_points(env).ravel()


def path_window_ee(env: PathTrackingEnv) -> np.ndarray:
    """The look-ahead window relative to the end point, in the end-effector frame."""
    return env.config.target_scale * _to_ee_frame(env, _window_points(env)).ravel()


def path_velocity(env: PathTrackingEnv) -> np.ndarray:
    """The desired point's velocity over the coming step, base frame (scaled like the path terms)."""
    return env.config.target_scale * _path_velocity(env)


def path_velocity_ee(env: PathTrackingEnv) -> np.ndarray:
    return env.config.target_scale * _to_ee_frame(env, _path_velocity(env))


def target_delta_ee(env: PathTrackingEnv) -> np.ndarray:
    """``target_delta`` (p* - p) in the end-effector site's frame; with ``path_velocity_ee``, the path seen from the tool."""
    return env.config.target_scale * _to_ee_frame(env, _target_delta(env))


def prev_action(env: PathTrackingEnv) -> np.ndarray:
    """The previous step's normalised action in [-1, 1] (zeros right after reset)."""
    return env.last_action.copy()


TERMS: dict[str, tuple[TermFn, Callable[[int, int], int]]] = {
    # name: (function, size given (dof, task_dim))
    "joint_pos": (joint_pos, lambda dof, d: dof),
    "joint_vel": (joint_vel, lambda dof, d: dof),
    "joint_pos_sincos": (joint_pos_sincos, lambda dof, d: 2 * dof),
    "ee_pos": (ee_pos, lambda dof, d: d),
    "target_pos": (target_pos, lambda dof, d: d),
    "target_delta": (target_delta, lambda dof, d: d),
    "target_delta_ee": (target_delta_ee, lambda dof, d: d),
    "model_error": (model_error, lambda dof, d: d),
    "joint_pos_ref": (joint_pos_ref, lambda dof, d: dof),
    "joint_pos_ref_delta": (joint_pos_ref_delta, lambda dof, d: dof),
    "joint_vel_ref": (joint_vel_ref, lambda dof, d: dof),
    "path_window": (path_window, lambda dof, d: len(PATH_WINDOW_OFFSETS) * d),
    "path_window_ee": (path_window_ee, lambda dof, d: len(PATH_WINDOW_OFFSETS) * d),
    "path_velocity": (path_velocity, lambda dof, d: d),
    "path_velocity_ee": (path_velocity_ee, lambda dof, d: d),
    "prev_action": (prev_action, lambda dof, d: dof),
}

#: The observation of the general (any-path) trackers: the paper's terms plus the velocity
#: reference the actions accumulate into, the look-ahead window, the path's velocity and the
#: previous action.
ANY_PATH_TERMS = (
    "joint_pos",
    "joint_vel",
    "joint_vel_ref",
    "target_delta",
    "path_window",
    "path_velocity",
    "prev_action",
)


def observation_size(terms: tuple[str, ...], dof: int, task_dim: int) -> int:
    unknown = [t for t in terms if t not in TERMS]
    if unknown:
        raise ValueError(f"unknown observation term(s) {unknown}; valid: {sorted(TERMS)}")
    return sum(TERMS[t][1](dof, task_dim) for t in terms)


def build_observation(env: PathTrackingEnv, terms: tuple[str, ...]) -> np.ndarray:
    return np.concatenate([TERMS[t][0](env) for t in terms])
