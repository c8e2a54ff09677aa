"""Path distributions: shapes, timing, a reachability walk, samplers and their registry.

A sampler is a :class:`~pathtrack.paths.sources.PathSource`: ``path_for_episode(rng, context)``
returns a new path starting at the end point, which the arm can follow (checked by an IK walk).
"""

from pathtrack.paths.distributions.feasibility import Feasibility, FeasibilityLimits, ik_walk
from pathtrack.paths.distributions.registry import PATH_DISTRIBUTIONS, make_path_distribution
from pathtrack.paths.distributions.samplers import (
    MixtureSampler,
    NearAxisSampler,
    PathSamplingError,
    RRTSampler,
    SamplerStats,
    ShapeSampler,
    place_along,
)
from pathtrack.paths.distributions.shapes import SHAPES
from pathtrack.paths.distributions.timing import TIMINGS, min_jerk, progress_profile

__all__ = [
    "PATH_DISTRIBUTIONS",
    "SHAPES",
    "TIMINGS",
    "Feasibility",
    "FeasibilityLimits",
    "MixtureSampler",
    "NearAxisSampler",
    "PathSamplingError",
    "RRTSampler",
    "SamplerStats",
    "ShapeSampler",
    "ik_walk",
    "make_path_distribution",
    "min_jerk",
    "place_along",
    "progress_profile",
]
