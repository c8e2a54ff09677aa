"""Desired paths for the end point: the data type, the paper's three generators, and checks.

* :class:`DesiredPath` - points, the control step each is due, obstacles; save/load.
* :func:`two_link_curve` - Eq. 14 for the planar two-link arm (section 4.1).
* :func:`rrt_path` - OMPL RRT around obstacles for the UR5 (section 4.2).
* :func:`arc_path` - a circular arc for the iiwa 7 (section 4.3).
* :func:`check_reachable` - walk a path with an arm's IK solver.
* :func:`default_path` - the paper's path for a robot by name.
"""

from __future__ import annotations

import inspect
from typing import Any, Callable

from pathtrack.paths.arc import DEFAULT_SAGITTA, IIWA_GOAL, IIWA_START, arc_path
from pathtrack.paths.curve import two_link_curve
from pathtrack.paths.obstacles import Obstacle
from pathtrack.paths.path import DesiredPath, PathFileError
from pathtrack.paths.reachability import IKSolver, UnreachablePointError, check_reachable
from pathtrack.paths.resample import cumulative_arc_length, polyline_length, resample_polyline, segment_lengths
from pathtrack.paths.rrt import (
    UR5_BOUNDS,
    UR5_GOAL,
    UR5_OBSTACLES,
    UR5_START,
    PlanningError,
    RRTPlan,
    padded_bounds,
    plan_rrt,
    rrt_path,
)

#: Which generator makes each robot's default (paper) path.
DEFAULT_PATH_BUILDERS: dict[str, Callable[..., DesiredPath]] = {
    "two_link": two_link_curve,
    "ur5": rrt_path,
    "iiwa7": arc_path,
}


def default_path(robot_name: str, **overrides: Any) -> DesiredPath:
    """The paper's desired path for ``robot_name`` ('two_link', 'ur5', 'iiwa7'); keyword overrides go to its generator."""
    try:
        builder = DEFAULT_PATH_BUILDERS[robot_name]
    except (KeyError, TypeError):
        raise ValueError(f"no default path for robot {robot_name!r}; valid names: {sorted(DEFAULT_PATH_BUILDERS)}") from None
    accepted = inspect.signature(builder).parameters
    unknown = sorted(set(overrides) - set(accepted))
    if unknown:
        raise ValueError(
            f"default_path({robot_name!r}): {builder.__name__} takes no parameter(s) {unknown}; it takes {list(accepted)}"
        )
    return builder(**overrides)


__all__ = [
    "DEFAULT_PATH_BUILDERS",
    "DEFAULT_SAGITTA",
    "IIWA_GOAL",
    "IIWA_START",
    "UR5_BOUNDS",
    "UR5_GOAL",
    "UR5_OBSTACLES",
    "UR5_START",
    "DesiredPath",
    "IKSolver",
    "Obstacle",
    "PathFileError",
    "PlanningError",
    "RRTPlan",
    "UnreachablePointError",
    "arc_path",
    "check_reachable",
    "cumulative_arc_length",
    "default_path",
    "padded_bounds",
    "plan_rrt",
    "polyline_length",
    "resample_polyline",
    "rrt_path",
    "segment_lengths",
    "two_link_curve",
]
