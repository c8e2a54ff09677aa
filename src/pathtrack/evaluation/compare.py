"""Side-by-side evaluation: several trackers on the same environment, path, PID layer and metrics."""

from __future__ import annotations

from typing import Mapping

import numpy as np

from pathtrack.evaluation.episode import Episode, Tracker, run_episode


def compare(env, trackers: Mapping[str, Tracker], episodes: int = 1, seed: int = 0, options: dict | None = None):
    """Run each tracker for ``episodes`` seeded episodes on ``env``.

    Returns ``(summary, first_episodes)``: per tracker, each metric's mean and std, and the first
    recorded episode (for plots).
    """
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    summary: dict[str, dict] = {}
    first: dict[str, Episode] = {}
    for name, tracker in trackers.items():
        runs = [run_episode(env, tracker, seed=seed + i, options=options) for i in range(episodes)]
        first[name] = runs[0]
        rows = [r.metrics() for r in runs]
        summary[name] = {
            k: {"mean": float(np.mean([r[k] for r in rows])), "std": float(np.std([r[k] for r in rows]))} for k in rows[0]
        }
    return summary, first


def evaluate(env, tracker: Tracker, episodes: int = 1, seed: int = 0, options: dict | None = None) -> dict[str, dict]:
    """Mean and standard deviation of each metric over ``episodes`` seeded episodes of one tracker."""
    summary, _ = compare(env, {"tracker": tracker}, episodes=episodes, seed=seed, options=options)
    return summary["tracker"]
