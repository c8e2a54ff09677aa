"""Polyline geometry shared by the path generators: arc length and equal-arc-length resampling.

A planner's waypoints are unevenly spaced (RRT edges are at most ``step_size`` long, the last
one is usually shorter); a tracking task wants one desired point per control step at a steady
pace, so the generators resample their polylines to points equally spaced along the curve.
"""

from __future__ import annotations

import numpy as np


def as_polyline(points: np.ndarray, name: str = "points") -> np.ndarray:
    """``points`` as a finite float array of shape (M, d) with M >= 1, or a ValueError saying what is wrong."""
    array = np.asarray(points, dtype=float)
    if array.ndim != 2 or array.shape[0] < 1 or array.shape[1] < 1:
        raise ValueError(f"{name} must have shape (M, d) with M >= 1, got shape {array.shape}")
    bad_rows = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
    if bad_rows.size:
        k = int(bad_rows[0])
        raise ValueError(f"{name}: point {k} is not finite: {array[k]}")
    return array


def segment_lengths(points: np.ndarray) -> np.ndarray:
    """Lengths (M-1,) of the segments between consecutive points of an (M, d) polyline."""
    polyline = as_polyline(points)
    return np.linalg.norm(np.diff(polyline, axis=0), axis=1)


def cumulative_arc_length(points: np.ndarray) -> np.ndarray:
    """Arc length (M,) from the first point to each point of an (M, d) polyline; starts at 0."""
    return np.concatenate(([0.0], np.cumsum(segment_lengths(points))))


def polyline_length(points: np.ndarray) -> float:
    """Total length of an (M, d) polyline (0.0 for a single point)."""
    return float(segment_lengths(points).sum())


def resample_polyline(points: np.ndarray, n: int) -> np.ndarray:
    """``n`` points equally spaced in arc length along the polyline, first and last points kept exactly.

    The new points lie on the original polyline (linear interpolation inside each segment), so
    anything true of the polyline's segments (e.g. obstacle clearance) stays true of them.
    Consecutive new points are ``length / (n - 1)`` apart *along the curve*; their straight-line
    distance is shorter where the polyline turns. Zero-length segments (repeated points) are
    harmless. A polyline of zero total length yields ``n`` copies of its first point.
    """
    polyline = as_polyline(points)
    if isinstance(n, bool) or int(n) != n or n < 2:
        raise ValueError(f"resample_polyline needs n >= 2 points (start and end), got {n!r}")
    n = int(n)
    if polyline.shape[0] == 1:
        return np.repeat(polyline, n, axis=0)
    arc = cumulative_arc_length(polyline)
    total = arc[-1]
    if total == 0.0:
        return np.repeat(polyline[:1], n, axis=0)
    wanted = np.linspace(0.0, total, n)
    # Segment j holds arc lengths in [arc[j], arc[j+1]]; side="right" skips zero-length segments.
    seg = np.clip(np.searchsorted(arc, wanted, side="right") - 1, 0, polyline.shape[0] - 2)
    seg_len = arc[seg + 1] - arc[seg]
    safe_len = np.where(seg_len > 0.0, seg_len, 1.0)
    frac = np.clip(np.where(seg_len > 0.0, (wanted - arc[seg]) / safe_len, 0.0), 0.0, 1.0)[:, None]
    # (1 - f) a + f b reproduces a and b exactly at f = 0 and f = 1.
    resampled = (1.0 - frac) * polyline[seg] + frac * polyline[seg + 1]
    resampled[0] = polyline[0]
    resampled[-1] = polyline[-1]
    return resampled
