"""Curve shapes for the path distributions: dense polylines that start at the origin, in a random plane.

Each generator draws its size from ``rng`` and returns an (M, 3) polyline (M in the hundreds, so
arc-length resampling is exact to well below a millimetre) whose first point is (0, 0, 0); the
sampler translates it to the end point at reset. Orientation comes from a uniformly random
rotation (``scipy.spatial.transform.Rotation.random``), so every shape appears in every plane.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

DENSE = 400


def random_frame(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix (3, 3); its columns are the shape's local axes."""
    return Rotation.random(random_state=rng).as_matrix()


def _in_frame(local: np.ndarray, frame: np.ndarray) -> np.ndarray:
    out = local @ frame.T
    out -= out[0]
    return out


def line(rng: np.random.Generator, length: float) -> np.ndarray:
    """A straight segment of ``length`` m in a random direction."""
    s = np.linspace(0.0, length, DENSE)[:, None]
    return _in_frame(np.hstack([s, np.zeros((DENSE, 2))]), random_frame(rng))


def arc(rng: np.random.Generator, length: float, angle: float | None = None) -> np.ndarray:
    """A circular arc of ``length`` m turning by ``angle`` rad (drawn in [pi/3, 3 pi/2] if None)."""
    angle = rng.uniform(math.pi / 3, 1.5 * math.pi) if angle is None else angle
    radius = length / angle
    phi = np.linspace(0.0, angle, DENSE)
    local = np.column_stack([radius * (np.cos(phi) - 1.0), radius * np.sin(phi), np.zeros(DENSE)])
    return _in_frame(local, random_frame(rng))


def circle(rng: np.random.Generator, length: float) -> np.ndarray:
    """A full circle of circumference ``length`` m through the start, in a random plane."""
    return arc(rng, length, angle=2.0 * math.pi)


def helix(rng: np.random.Generator, length: float) -> np.ndarray:
    """A helix of 1-2 turns whose rise per turn is 0.2-0.6 of its radius; ``length`` m along the curve."""
    turns = rng.uniform(1.0, 2.0)
    rise_ratio = rng.uniform(0.2, 0.6)
    # Length of one turn of radius r with rise h: sqrt((2 pi r)^2 + h^2) = r sqrt(4 pi^2 + rise_ratio^2).
    radius = length / (turns * math.sqrt(4 * math.pi**2 + rise_ratio**2))
    phi = np.linspace(0.0, 2 * math.pi * turns, DENSE)
    local = np.column_stack(
        [radius * (np.cos(phi) - 1.0), radius * np.sin(phi), radius * rise_ratio * phi / (2 * math.pi)]
    )
    return _in_frame(local, random_frame(rng))


def figure_eight(rng: np.random.Generator, length: float) -> np.ndarray:
    """A lemniscate of Gerono (x = a sin t, y = a sin t cos t), one full loop from its crossing point."""
    t = np.linspace(0.0, 2 * math.pi, DENSE)
    unit = np.column_stack([np.sin(t), np.sin(t) * np.cos(t), np.zeros(DENSE)])
    unit_length = float(np.linalg.norm(np.diff(unit, axis=0), axis=1).sum())
    return _in_frame(unit * (length / unit_length), random_frame(rng))


def spline_through(waypoints: np.ndarray, samples: int = DENSE) -> np.ndarray:
    """A natural cubic spline through ``waypoints`` (K, 3), parametrised by chord length, at ``samples`` points."""
    chord = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))))
    return CubicSpline(chord, waypoints, bc_type="natural")(np.linspace(0.0, chord[-1], samples))


def spline(rng: np.random.Generator, length: float) -> np.ndarray:
    """A cubic spline through 3-5 random waypoints (each turn at most 100 degrees), scaled to ``length`` m."""
    n = int(rng.integers(3, 6))
    direction = rng.standard_normal(3)
    direction /= np.linalg.norm(direction)
    points = [np.zeros(3)]
    for _ in range(n):
        # Turn the heading by a random rotation of at most 100 degrees about a random axis.
        axis = rng.standard_normal(3)
        axis /= np.linalg.norm(axis)
        direction = Rotation.from_rotvec(axis * rng.uniform(0.0, math.radians(100))).apply(direction)
        points.append(points[-1] + direction * rng.uniform(0.5, 1.5))
    dense = spline_through(np.array(points))
    dense_length = float(np.linalg.norm(np.diff(dense, axis=0), axis=1).sum())
    return dense * (length / dense_length)


def wavy_line(rng: np.random.Generator, length: float) -> np.ndarray:
    """A sine wave about a straight line: 1-3 periods, amplitude 5-15 % of the line (``length`` m along the curve)."""
    periods = rng.uniform(1.0, 3.0)
    amplitude_ratio = rng.uniform(0.05, 0.15)
    x = np.linspace(0.0, 1.0, DENSE)
    unit = np.column_stack([x, amplitude_ratio * np.sin(2 * math.pi * periods * x), np.zeros(DENSE)])
    unit_length = float(np.linalg.norm(np.diff(unit, axis=0), axis=1).sum())
    return _in_frame(unit * (length / unit_length), random_frame(rng))


SHAPES: dict[str, Callable[[np.random.Generator, float], np.ndarray]] = {
    "line": line,
    "arc": arc,
    "circle": circle,
    "helix": helix,
    "figure_eight": figure_eight,
    "spline": spline,
    "wavy_line": wavy_line,
}
