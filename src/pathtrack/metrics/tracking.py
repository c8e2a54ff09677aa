"""Path-tracking metrics as pure functions of recorded arrays (no simulator, no environment).

Each function states exactly what it measures, because the paper names its quantities
("average error between tracks", "distance between end-point", "smoothness", "energy
consumption") without always defining them; where a reading was chosen, the docstring says so.
Units: positions in metres, angles in radians, torques in N m, velocities in rad/s, time in s.
"""

from __future__ import annotations

import numpy as np

# Bound on the (T, N-1, d) temporaries in path_deviation (elements per chunk).
_CHUNK_ELEMENTS = 4_000_000


def _track(values: np.ndarray, name: str, min_rows: int = 1) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 2 or array.shape[1] < 1:
        raise ValueError(f"{name} must be a (T, d) array of points, got shape {array.shape}")
    if array.shape[0] < min_rows:
        raise ValueError(f"{name} needs at least {min_rows} point(s), got {array.shape[0]}")
    if not np.all(np.isfinite(array)):
        k = int(np.flatnonzero(~np.all(np.isfinite(array), axis=1))[0])
        raise ValueError(f"{name}: row {k} is not finite: {array[k].tolist()}")
    return array


def tracking_errors(achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """Euclidean distance (T,) between the achieved end point and the desired point at each control step.

    ``achieved[t]`` is the end point after control step t, ``desired[t]`` the desired point due
    at that step (e.g. ``DesiredPath.targets_at(steps)``); both (T, d) with the same shape.
    """
    a = _track(achieved, "achieved")
    b = _track(desired, "desired")
    if a.shape != b.shape:
        raise ValueError(
            f"achieved has shape {a.shape} but desired has shape {b.shape}; they must match "
            "(one desired point per recorded control step, same dimension)"
        )
    return np.linalg.norm(a - b, axis=1)


def mean_tracking_error(achieved: np.ndarray, desired: np.ndarray) -> float:
    """The paper's "average error between tracks" (Tables 1-4), in m.

    Read as: the mean over control steps t of ||achieved[t] - desired[t]||, the distance from
    the end point to the desired point due at that step (time-indexed, as in the Eq. 15 reward).
    For the time-free geometric reading see :func:`mean_path_deviation`.
    """
    return float(tracking_errors(achieved, desired).mean())


def max_tracking_error(achieved: np.ndarray, desired: np.ndarray) -> float:
    """Largest per-step distance max_t ||achieved[t] - desired[t]|| (m)."""
    return float(tracking_errors(achieved, desired).max())


def along_across_errors(achieved: np.ndarray, desired: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each step's tracking error split along the desired path's direction of motion and across it.

    Returns ``(along, across)``, both (T,), m: ``along[t]`` is the signed component of
    ``achieved[t] - desired[t]`` on the path's local direction (positive: ahead of the desired
    point, negative: behind it, a lag), ``across[t]`` the length of the rest (off to the side).
    The direction at t is the central difference of ``desired`` (one-sided at the ends); where the
    desired point does not move (a path that has ended) it is zero and the whole error is across.
    ``along**2 + across**2`` is the tracking error squared.
    """
    a = _track(achieved, "achieved", min_rows=2)
    b = _track(desired, "desired", min_rows=2)
    if a.shape != b.shape:
        raise ValueError(f"achieved has shape {a.shape} but desired has shape {b.shape}; they must match")
    direction = np.gradient(b, axis=0)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True) + 1e-12
    error = a - b
    along = np.sum(error * direction, axis=1)
    across = np.linalg.norm(error - along[:, None] * direction, axis=1)
    return along, across


def path_deviation(achieved: np.ndarray, path_points: np.ndarray) -> np.ndarray:
    """Distance (T,) from each achieved point to the nearest point of the desired polyline.

    Geometric and time-free: it ignores when each path point is due, so a tracker that lags
    but stays on the curve scores 0. ``path_points`` (N, d) are the polyline's vertices, joined
    by straight segments; a single point is treated as a degenerate polyline (a point).
    """
    a = _track(achieved, "achieved")
    p = _track(path_points, "path_points")
    if a.shape[1] != p.shape[1]:
        raise ValueError(f"achieved points are {a.shape[1]}-D but path_points are {p.shape[1]}-D; they must match")
    if p.shape[0] == 1:
        return np.linalg.norm(a - p[0], axis=1)
    seg_start = p[:-1]
    seg_vec = p[1:] - p[:-1]
    seg_len2 = np.einsum("ij,ij->i", seg_vec, seg_vec)
    safe_len2 = np.where(seg_len2 > 0.0, seg_len2, 1.0)
    rows_per_chunk = max(1, _CHUNK_ELEMENTS // (seg_vec.shape[0] * seg_vec.shape[1]))
    nearest = np.empty(a.shape[0])
    for begin in range(0, a.shape[0], rows_per_chunk):
        chunk = a[begin : begin + rows_per_chunk]
        rel = chunk[:, None, :] - seg_start[None, :, :]  # (t, s, d)
        u = np.clip(np.einsum("tsd,sd->ts", rel, seg_vec) / safe_len2, 0.0, 1.0)
        u = np.where(seg_len2 > 0.0, u, 0.0)
        offset = rel - u[:, :, None] * seg_vec[None, :, :]
        nearest[begin : begin + rows_per_chunk] = np.sqrt(np.einsum("tsd,tsd->ts", offset, offset).min(axis=1))
    return nearest


def mean_path_deviation(achieved: np.ndarray, path_points: np.ndarray) -> float:
    """Mean over recorded steps of :func:`path_deviation` (m)."""
    return float(path_deviation(achieved, path_points).mean())


def final_distance(achieved: np.ndarray, goal: np.ndarray) -> float:
    """The paper's "distance between end-point": ||achieved[-1] - goal|| at the last recorded step (m)."""
    a = _track(achieved, "achieved")
    g = np.asarray(goal, dtype=float)
    if g.shape != (a.shape[1],):
        raise ValueError(f"goal must have shape ({a.shape[1]},) to match the achieved points, got {g.shape}")
    if not np.all(np.isfinite(g)):
        raise ValueError(f"goal is not finite: {g.tolist()}")
    return float(np.linalg.norm(a[-1] - g))


def smoothness(track: np.ndarray, min_segment: float = 1e-9) -> float:
    """Mean turning angle (rad) of a track, the paper's Table 5 measure (lower = smoother).

    Tangents v_k = p_{k+1} - p_k; segments shorter than ``min_segment`` (the end point at rest)
    are dropped, since their direction is noise; the turning angle between consecutive
    remaining tangents is angle(v_k, v_{k+1}) in [0, pi], and the result is their mean.
    Fewer than two remaining segments give 0.0. A straight track gives 0, an L-shaped track
    with segments (x, x, y, y) gives mean(0, pi/2, 0) = pi/6.
    """
    p = _track(track, "track")
    if not min_segment >= 0:
        raise ValueError(f"min_segment must be >= 0, got {min_segment!r}")
    tangents = np.diff(p, axis=0)
    lengths = np.linalg.norm(tangents, axis=1)
    keep = lengths >= min_segment if min_segment > 0 else lengths > 0
    unit = tangents[keep] / lengths[keep][:, None]
    if unit.shape[0] < 2:
        return 0.0
    a, b = unit[:-1], unit[1:]
    # 2 atan2(|a - b|, |a + b|): the angle between unit vectors, accurate near 0 and pi (arccos is not).
    angles = 2.0 * np.arctan2(np.linalg.norm(a - b, axis=1), np.linalg.norm(a + b, axis=1))
    return float(angles.mean())


def mechanical_energy(torques: np.ndarray, joint_velocities: np.ndarray, dt: float) -> tuple[float, float]:
    """Joint-space mechanical energy (J) over a run, Eq. 16-18, as (net, absolute).

    net = sum_k sum_i tau_ik * dq_ik * dt: the paper's E = sum_k P(k) dt with
    P(k) = sum_i tau_i(k) * dtheta_i(k); negative power (joints braking) cancels positive.
    absolute = sum_k sum_i |tau_ik * dq_ik| * dt: every joint's work counted as spent.
    ``torques`` and ``joint_velocities`` are (K, n) samples taken every ``dt`` seconds; the
    paper writes dt as "the distance between the path-points", here the samples are meant to
    be physics steps, so the sum approximates the integral of Eq. 16.
    """
    tau = _track(torques, "torques")
    dq = _track(joint_velocities, "joint_velocities")
    if tau.shape != dq.shape:
        raise ValueError(
            f"torques have shape {tau.shape} but joint_velocities have shape {dq.shape}; "
            "they must match (one sample per physics step, one column per joint)"
        )
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive time step in seconds, got {dt!r}")
    return energy_sums(tau, dq, dt)


def energy_sums(torques: np.ndarray, joint_velocities: np.ndarray, dt: float) -> tuple[float, float]:
    """The sums of :func:`mechanical_energy` without its input checks: (net, absolute) in J.

    The environment adds this up over each control step's physics substeps (its hot path).
    """
    power = torques * joint_velocities
    net = float(power.sum()) * dt
    return net, float(np.abs(power, out=power).sum()) * dt


def contact_steps(contact_counts: np.ndarray) -> int:
    """Number of recorded steps with at least one contact (e.g. arm against an obstacle)."""
    counts = np.asarray(contact_counts)
    if counts.ndim != 1:
        raise ValueError(f"contact_counts must be a 1-D array (one count per step), got shape {counts.shape}")
    if counts.size and (not np.all(np.isfinite(counts)) or np.any(counts < 0)):
        raise ValueError("contact_counts must be finite, non-negative counts")
    return int(np.count_nonzero(counts > 0))
