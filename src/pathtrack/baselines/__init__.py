"""Classic baselines run through the same environment and metrics as the learned trackers."""

from pathtrack.baselines.jacobian_ik import JacobianIKTracker, damped_least_squares

__all__ = ["JacobianIKTracker", "damped_least_squares"]
