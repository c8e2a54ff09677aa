"""Low-level control: the PID torque controller and the policy-driven joint references."""

from pathtrack.control.pid import PIDController
from pathtrack.control.references import PAPER_MAX_INCREMENT, ControlMode, IncrementalReference

__all__ = ["PIDController", "IncrementalReference", "ControlMode", "PAPER_MAX_INCREMENT"]
