"""Path-tracking metrics: pure functions over recorded arrays (see :mod:`pathtrack.metrics.tracking`)."""

from __future__ import annotations

from pathtrack.metrics.tracking import (
    along_across_errors,
    contact_steps,
    energy_sums,
    final_distance,
    max_tracking_error,
    mean_path_deviation,
    mean_tracking_error,
    mechanical_energy,
    path_deviation,
    smoothness,
    tracking_errors,
)

__all__ = [
    "along_across_errors",
    "contact_steps",
    "final_distance",
    "max_tracking_error",
    "mean_path_deviation",
    "mean_tracking_error",
    "energy_sums",
    "mechanical_energy",
    "path_deviation",
    "smoothness",
    "tracking_errors",
]
