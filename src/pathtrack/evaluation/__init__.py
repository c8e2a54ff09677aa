"""Evaluation: the shared episode loop, its record, and side-by-side comparisons."""

from pathtrack.evaluation.compare import compare, evaluate
from pathtrack.evaluation.episode import Episode, Tracker, run_episode

__all__ = ["Episode", "Tracker", "run_episode", "evaluate", "compare"]
