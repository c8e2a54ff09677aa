"""Path distributions: a :class:`~pathtrack.paths.sources.PathSource` that draws a new, followable path each episode.

Every draw starts at the end point at reset (``context.ee_start``), takes its shape, size and
peak speed from the environment's seeded generator (so ``reset(seed=s)`` gives the same path
every time), is timed by :mod:`.timing`, and is accepted only after the IK walk of
:mod:`.feasibility` found a joint path for it within the joints' limits, speeds and away from
singularities. A rejected draw is redrawn (the second half of the tries at half the length);
a sampler that cannot find a followable path raises :class:`PathSamplingError`.

After the motion the path holds its last point for ``hold_steps`` control steps, so an episode
also judges how well the tracker settles (the final distance).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from pathtrack.paths.distributions import shapes as shape_library
from pathtrack.paths.distributions.feasibility import FeasibilityLimits, arm_obstacle_clearance, ik_walk
from pathtrack.paths.distributions.timing import KNOWN_TIMINGS, TIMINGS, progress_profile
from pathtrack.paths.path import DesiredPath
from pathtrack.paths.resample import cumulative_arc_length
from pathtrack.paths.sources import PathContext


class PathSamplingError(RuntimeError):
    """No followable path was found within the sampler's tries (the start pose may be cornered)."""


def place_along(polyline: np.ndarray, progress: np.ndarray) -> np.ndarray:
    """Points at the given fractions (0..1) of a polyline's arc length, by linear interpolation."""
    arc = cumulative_arc_length(polyline)
    wanted = np.clip(progress, 0.0, 1.0) * arc[-1]
    return np.column_stack([np.interp(wanted, arc, polyline[:, axis]) for axis in range(polyline.shape[1])])


@dataclass
class SamplerStats:
    """Draws and rejections (by reason) since the sampler was made: what reachability costs."""

    accepted: int = 0
    rejected: Counter = field(default_factory=Counter)
    obstacles_removed: int = 0  # with an arm margin: obstacles left out of the scene because a link would touch them

    @property
    def acceptance_rate(self) -> float:
        total = self.accepted + sum(self.rejected.values())
        return self.accepted / total if total else float("nan")


class ShapeSampler:
    """One curve shape (see :data:`shapes.SHAPES`) with a range of lengths (m) and peak speeds (m/s)."""

    def __init__(
        self,
        shape: str,
        length: tuple[float, float] = (0.1, 0.5),
        speed: tuple[float, float] = (0.05, 0.3),
        timings: tuple[str, ...] = TIMINGS,
        hold_steps: int = 10,
        max_tries: int = 40,
        limits: FeasibilityLimits = FeasibilityLimits(),
        arm_margin: float | None = None,
        touch_depth: float | None = None,
    ) -> None:
        if shape not in shape_library.SHAPES:
            raise ValueError(f"unknown path shape {shape!r}; valid: {sorted(shape_library.SHAPES)}")
        for label, (lo, hi) in (("length", length), ("speed", speed)):
            if not 0 < lo <= hi:
                raise ValueError(f"{shape} sampler: {label} range must be 0 < low <= high, got {(lo, hi)}")
        unknown = sorted(set(timings) - set(KNOWN_TIMINGS))
        if unknown or not timings:
            raise ValueError(f"{shape} sampler: unknown timing(s) {unknown}; valid: {list(KNOWN_TIMINGS)}")
        self.shape = shape
        self.length = (float(length[0]), float(length[1]))
        self.speed = (float(speed[0]), float(speed[1]))
        self.timings = tuple(timings)
        self.hold_steps = int(hold_steps)
        self.max_tries = int(max_tries)
        self.limits = limits
        if arm_margin is not None and not arm_margin >= 0:
            raise ValueError(f"{shape} sampler: arm_margin must be None (links unchecked) or >= 0 m, got {arm_margin}")
        self.arm_margin = arm_margin  # obstacles nearer (m) a link along the IK walk are left out of the scene
        if touch_depth is not None and not (0 < touch_depth <= 0.1 and arm_margin is None):
            raise ValueError(f"{shape} sampler: touch_depth must be None or in (0, 0.1] m, without arm_margin; "
                             f"got touch_depth={touch_depth}, arm_margin={arm_margin}")
        # Light-touch scenes: obstacles a link overlaps by more than touch_depth (m) along the IK walk leave the
        # scene, and a draw is kept only if a link still touches one that stays (clearance < 0).
        self.touch_depth = touch_depth
        self.speed_scale = 1.0  # a curriculum lowers the top of the speed range (see MixtureSampler.set_progress)
        self.stats = SamplerStats()

    def _geometry(self, rng: np.random.Generator, length: float, context: PathContext) -> tuple[np.ndarray, tuple]:
        """A dense polyline (M, 3) from the origin, and the obstacles it was planned around."""
        return shape_library.SHAPES[self.shape](rng, length), ()

    def draw(self, rng: np.random.Generator, context: PathContext, length_scale: float = 1.0) -> DesiredPath | None:
        """One candidate path; None (and a counted rejection) if the arm cannot follow it."""
        length = length_scale * rng.uniform(*self.length)
        top = self.speed[0] + self.speed_scale * (self.speed[1] - self.speed[0])
        speed = rng.uniform(self.speed[0], top)
        timing = self.timings[int(rng.integers(len(self.timings)))]
        try:
            polyline, obstacles = self._geometry(rng, length, context)
        except PathSamplingError as err:
            self.stats.rejected["planning"] += 1
            return None
        polyline = polyline[:, : context.ee_start.shape[0]]
        progress = progress_profile(timing, float(cumulative_arc_length(polyline)[-1]), speed, context.control_dt)
        points = np.asarray(context.ee_start, dtype=float) + place_along(polyline, progress)
        points[0] = context.ee_start
        points = np.vstack([points, np.repeat(points[-1:], self.hold_steps, axis=0)])
        walk = ik_walk(context.kinematics, points, context.q_start, context.control_dt, self.limits)
        if not walk.ok:
            self.stats.rejected[walk.kind] += 1
            return None
        if obstacles and self.arm_margin is not None:
            # The end point's path stays as planned; an obstacle a link would have to pass through leaves the scene.
            clearance = arm_obstacle_clearance(context.kinematics, walk.joint_path, obstacles)
            kept = tuple(o for o, c in zip(obstacles, clearance) if c >= self.arm_margin)
            self.stats.obstacles_removed += len(obstacles) - len(kept)
            obstacles = kept
        if self.touch_depth is not None:
            clearance = arm_obstacle_clearance(context.kinematics, walk.joint_path, obstacles)
            light = clearance >= -self.touch_depth
            if not np.any(light & (clearance < 0)):
                self.stats.rejected["no_light_touch"] += 1
                return None
            self.stats.obstacles_removed += int(np.sum(~light))
            obstacles = tuple(o for o, keep in zip(obstacles, light) if keep)
        self.stats.accepted += 1
        name = f"{self.shape}_{timing}_{length:.2f}m_{speed:.2f}mps"
        return DesiredPath.one_point_per_step(points, name=name, obstacles=obstacles)

    def path_for_episode(self, rng: np.random.Generator, context: PathContext) -> DesiredPath:
        for attempt in range(self.max_tries):
            path = self.draw(rng, context, length_scale=1.0 if attempt < self.max_tries // 2 else 0.5)
            if path is not None:
                return path
        raise PathSamplingError(
            f"no followable {self.shape} path from end point {np.round(context.ee_start, 3).tolist()} in "
            f"{self.max_tries} tries (rejections: {dict(self.stats.rejected)})"
        )


class RRTSampler(ShapeSampler):
    """OMPL RRT paths to a random goal around 1-3 random spheres placed across the straight line.

    The obstacles travel with the path (``DesiredPath.obstacles``) so the scene can place them.
    Half the plans are shortcut and smoothed by OMPL, half kept jagged like the paper's path.
    """

    #: The most obstacles one path carries (the scene's obstacle slots, see pathtrack.paths.registry).
    max_obstacles = 3

    def __init__(self, length: tuple[float, float] = (0.25, 0.5), speed: tuple[float, float] = (0.05, 0.15), **kwargs) -> None:
        super().__init__("line", length=length, speed=speed, **kwargs)
        self.shape = "rrt"

    def _geometry(self, rng: np.random.Generator, length: float, context: PathContext) -> tuple[np.ndarray, tuple]:
        from pathtrack.paths.rrt import PlanningError, padded_bounds, plan_rrt, random_obstacles

        direction = rng.standard_normal(3)
        direction /= np.linalg.norm(direction)
        start = np.zeros(3)
        goal = start + direction * length
        obstacles = random_obstacles(rng, start, goal, count=int(rng.integers(1, self.max_obstacles + 1)))
        try:
            plan = plan_rrt(
                start=start, goal=goal, obstacles=obstacles, bounds=padded_bounds(start, goal, 0.12),
                seed=int(rng.integers(0, 2**31)), margin=0.03, time_limit=1.0, simplify=bool(rng.integers(2)),
            )
        except (PlanningError, ValueError) as err:
            raise PathSamplingError(f"rrt planning failed ({type(err).__name__})") from None
        dense = _densify(plan.waypoints, 400)
        offset = np.asarray(context.ee_start, dtype=float)
        moved = tuple(type(o)(shape=o.shape, center=tuple(np.asarray(o.center) + offset), size=o.size, name=o.name)
                      for o in obstacles)
        return dense, moved


class JointSweepSampler(ShapeSampler):
    """End-point paths traced by a smooth sweep of the joints themselves, mapped through forward kinematics.

    The task-space shapes start at the end point and stay within ``length`` of it, so the joint
    states they need stay near the start pose; a long path such as the paper's UR5 RRT path asks
    for a base turn of 2 rad and a wrist far from home. This sampler draws where the *joints*
    go: a quadratic Bezier in joint space from the start pose through a random control pose to a
    random goal pose (each joint moved by U(-sweep_rad, sweep_rad), the control pose by a further
    U(-bend_rad, bend_rad)), maps it through the arm's forward kinematics, and keeps the end-point
    curve up to the drawn length. The result is timed and checked (the IK walk) as any other shape.
    """

    def __init__(self, length: tuple[float, float] = (0.3, 1.1), speed: tuple[float, float] = (0.1, 0.25),
                 sweep_rad: float = 1.6, bend_rad: float = 0.4, **kwargs) -> None:
        super().__init__("line", length=length, speed=speed, **kwargs)
        if not (sweep_rad > 0 and bend_rad >= 0):
            raise ValueError(f"joint_sweep sampler: need sweep_rad > 0 and bend_rad >= 0, got {sweep_rad}, {bend_rad}")
        self.shape = "joint_sweep"
        self.sweep_rad = float(sweep_rad)
        self.bend_rad = float(bend_rad)

    def _geometry(self, rng: np.random.Generator, length: float, context: PathContext) -> tuple[np.ndarray, tuple]:
        spec = context.kinematics.spec
        q0 = np.asarray(context.q_start, dtype=float)
        q2 = np.clip(q0 + rng.uniform(-self.sweep_rad, self.sweep_rad, q0.shape), spec.lower, spec.upper)
        q1 = np.clip(0.5 * (q0 + q2) + rng.uniform(-self.bend_rad, self.bend_rad, q0.shape), spec.lower, spec.upper)
        u = np.linspace(0.0, 1.0, 400)[:, None]
        joints = (1 - u) ** 2 * q0 + 2 * u * (1 - u) * q1 + u**2 * q2
        curve = np.array([context.kinematics.position(q) for q in joints]) - context.kinematics.position(q0)
        if cumulative_arc_length(curve)[-1] < 0.05:
            raise PathSamplingError("joint sweep moves the end point less than 5 cm")
        return _cut_at_length(curve, length), ()


class NearAxisSampler(ShapeSampler):
    """Smooth paths that pass close to the base joint's axis, where the base must turn fastest.

    An end point at distance r from the base axis moving across it at speed v asks the base for about v / r rad/s:
    the paper's UR5 path passes 8-14 cm from the axis at 0.225 m/s and turns the base at 1.6 rad/s, a speed about
    one training step in 600 of ``any_path_v7`` asks for. Each path is a cubic spline from the end point through a
    waypoint ``axis_distance`` from the axis (at a random bearing, its height within ``height`` of the start) to a
    goal beyond it (the heading turned by up to ``turn_deg``), cut at the drawn length; timed and checked by the IK
    walk as every shape. The defaults put about one accepted path in six past 1.2 rad/s on the UR5 (22 of 120 draws; the
    walk rejects most that pass closer or faster as too fast: 6-16 cm at 0.1-0.3 m/s gave one in eight).
    """

    def __init__(self, length: tuple[float, float] = (0.3, 1.0), speed: tuple[float, float] = (0.15, 0.3),
                 axis_distance: tuple[float, float] = (0.1, 0.2), height: tuple[float, float] = (-0.25, 0.1),
                 turn_deg: float = 30.0, **kwargs) -> None:
        super().__init__("line", length=length, speed=speed, **kwargs)
        if not 0 < axis_distance[0] <= axis_distance[1]:
            raise ValueError(f"near_axis sampler: axis_distance must be 0 < low <= high m, got {axis_distance}")
        if not height[0] <= height[1]:
            raise ValueError(f"near_axis sampler: height must be low <= high m, got {height}")
        if not 0 <= turn_deg <= 180:
            raise ValueError(f"near_axis sampler: turn_deg must lie in [0, 180], got {turn_deg}")
        self.shape = "near_axis"
        self.axis_distance = (float(axis_distance[0]), float(axis_distance[1]))
        self.height = (float(height[0]), float(height[1]))
        self.turn_deg = float(turn_deg)

    def _geometry(self, rng: np.random.Generator, length: float, context: PathContext) -> tuple[np.ndarray, tuple]:
        from scipy.spatial.transform import Rotation

        start = np.asarray(context.ee_start, dtype=float)
        anchor, axis = context.kinematics.joint_axis(context.q_start, 0)
        # A frame on the base axis: e1, e2 span the plane normal to it.
        e1 = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(axis, e1)
        bearing = rng.uniform(0.0, 2 * np.pi)
        start_height = float(np.dot(start - anchor, axis))
        near = (anchor + (start_height + rng.uniform(*self.height)) * axis
                + rng.uniform(*self.axis_distance) * (np.cos(bearing) * e1 + np.sin(bearing) * e2))
        leg = near - start
        if np.linalg.norm(leg) < 0.05:
            raise PathSamplingError("near_axis waypoint within 5 cm of the start")
        heading = Rotation.from_rotvec(axis * np.radians(rng.uniform(-self.turn_deg, self.turn_deg))).apply(leg)
        goal = near + heading / np.linalg.norm(heading) * max(length - np.linalg.norm(leg), 0.05)
        return _cut_at_length(shape_library.spline_through(np.array([start, near, goal]) - start), length), ()


def _cut_at_length(curve: np.ndarray, length: float) -> np.ndarray:
    """``curve`` (M, d) up to the first point at least ``length`` m along it (the whole curve if it is shorter)."""
    arc = cumulative_arc_length(curve)
    return curve[: int(np.searchsorted(arc, min(length, arc[-1]))) + 1]


def _densify(waypoints: np.ndarray, n: int) -> np.ndarray:
    from pathtrack.paths.resample import resample_polyline

    return resample_polyline(waypoints, n)


class MixtureSampler:
    """Draws each episode's path from one of several samplers, chosen with the given weights.

    Curriculum: :meth:`set_progress` (0 = start of training, 1 = full distribution) scales the
    weights of the components not marked ``simple`` by ``progress`` and the top of every speed
    range from 30 % of the way up (progress 0) to its top (progress 1). Without a call it is the
    full distribution (progress 1). With ``curriculum_episodes`` > 0 the sampler sets its own
    progress to ``episodes drawn / curriculum_episodes`` before each draw (so a run's paths then
    depend on how many episodes came before, not only on the reset seed).
    """

    def __init__(self, components: dict[str, tuple[float, ShapeSampler]], simple: tuple[str, ...] = ("line", "arc"),
                 curriculum_episodes: int = 0) -> None:
        if not components:
            raise ValueError("a mixture needs at least one component")
        for name, (weight, _) in components.items():
            if not weight >= 0:
                raise ValueError(f"mixture component {name!r}: weight must be >= 0, got {weight}")
        self.components = dict(components)
        self.simple = tuple(simple)
        self.curriculum_episodes = int(curriculum_episodes)
        if self.curriculum_episodes < 0:
            raise ValueError(f"curriculum_episodes must be >= 0, got {curriculum_episodes}")
        self.episodes_drawn = 0
        self.progress = 1.0
        self.set_progress(0.0 if self.curriculum_episodes else 1.0)

    @property
    def max_obstacles(self) -> int:
        return max(int(getattr(sampler, "max_obstacles", 0)) for _, sampler in self.components.values())

    def set_progress(self, progress: float) -> None:
        self.progress = float(min(max(progress, 0.0), 1.0))
        for name, (_, sampler) in self.components.items():
            sampler.speed_scale = 0.3 + 0.7 * self.progress
        weights = np.array([w * (1.0 if n in self.simple else self.progress) for n, (w, _) in self.components.items()])
        if weights.sum() <= 0:  # no simple component: the curriculum only slows things down
            weights = np.array([w for w, _ in self.components.values()])
        self._weights = weights / weights.sum()

    def path_for_episode(self, rng: np.random.Generator, context: PathContext) -> DesiredPath:
        if self.curriculum_episodes:
            self.set_progress(self.episodes_drawn / self.curriculum_episodes)
        self.episodes_drawn += 1
        names = list(self.components)
        last_error = None
        for _ in range(4):
            name = names[int(rng.choice(len(names), p=self._weights))]
            try:
                return self.components[name][1].path_for_episode(rng, context)
            except PathSamplingError as err:
                last_error = err
        raise PathSamplingError(f"mixture: four components in a row found no followable path; last: {last_error}")

    @property
    def stats(self) -> dict[str, SamplerStats]:
        return {name: sampler.stats for name, (_, sampler) in self.components.items()}
