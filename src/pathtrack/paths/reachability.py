"""Is a desired path reachable by a given arm? Walk it with the arm's IK solver before using it.

A planner in the end point's R^3 knows nothing of the arm, so a path can leave the workspace.
Checking it up front turns "the agent never gets there" into a clear error naming the point.
The IK solver is passed in (this module does not import any robot), so any arm's solver fits.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from pathtrack.paths.path import DesiredPath

#: solve(target point (d,), initial joint guess (n,)) -> (joint solution (n,), converged, residual error).
IKSolver = Callable[[np.ndarray, np.ndarray], "tuple[np.ndarray, bool, float]"]


class UnreachablePointError(ValueError):
    """A path point the IK solver could not reach; ``index`` and ``point`` say which one."""

    def __init__(self, message: str, index: int, point: np.ndarray, error: float) -> None:
        super().__init__(message)
        self.index = index
        self.point = np.array(point, dtype=float)
        self.error = error


def check_reachable(path: DesiredPath, solve: IKSolver, q0: np.ndarray) -> np.ndarray:
    """Solve IK for every path point in order and return the joint solutions (N, n).

    Each solve is warm-started from the previous point's solution (neighbouring points have
    neighbouring solutions, and this keeps the arm on one IK branch); if that fails it is
    retried once from ``q0``. A point that fails both raises :class:`UnreachablePointError`
    naming its index, its coordinates and the solver's residual error.
    """
    q_home = np.array(q0, dtype=float)
    solutions = []
    q_guess = q_home
    for index, target in enumerate(path.points):
        q, converged, error = solve(target, q_guess)
        if not converged:
            q, converged, error = solve(target, q_home)
        if not converged:
            raise UnreachablePointError(
                f"path {path.name!r}: point {index} of {path.n_points} at {np.round(target, 4).tolist()} is unreachable: "
                f"IK did not converge from the previous solution nor from q0 (residual error {float(error):.4g})",
                index=index,
                point=target,
                error=float(error),
            )
        q_guess = np.array(q, dtype=float)
        solutions.append(q_guess)
    return np.array(solutions)
