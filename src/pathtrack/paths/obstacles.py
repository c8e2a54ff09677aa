"""Obstacles: geometry shared by the path planner (which avoids them) and the MuJoCo scene (which contains them)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np


@dataclass(frozen=True)
class Obstacle:
    """A sphere (``size`` = (radius,)) or an axis-aligned box (``size`` = half-extents (hx, hy, hz)), world frame, metres."""

    shape: Literal["sphere", "box"]
    center: tuple[float, float, float]
    size: tuple[float, ...]
    name: str = "obstacle"

    def __post_init__(self) -> None:
        if self.shape not in ("sphere", "box"):
            raise ValueError(f"obstacle {self.name!r}: shape must be 'sphere' or 'box', got {self.shape!r}")
        expected = 1 if self.shape == "sphere" else 3
        if len(self.size) != expected or min(self.size) <= 0:
            raise ValueError(f"obstacle {self.name!r}: a {self.shape} needs {expected} positive size value(s), got {self.size}")
        if len(self.center) != 3 or not np.all(np.isfinite(self.center)):
            raise ValueError(f"obstacle {self.name!r}: center must be 3 finite numbers, got {self.center}")

    def distance(self, point: np.ndarray) -> float:
        """Signed distance from ``point`` to the obstacle's surface (negative inside)."""
        p = np.asarray(point, dtype=float) - np.asarray(self.center)
        if self.shape == "sphere":
            return float(np.linalg.norm(p) - self.size[0])
        q = np.abs(p) - np.asarray(self.size)
        return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))

    def contains(self, point: np.ndarray, margin: float = 0.0) -> bool:
        return self.distance(point) < margin
