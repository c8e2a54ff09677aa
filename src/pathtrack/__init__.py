"""pathtrack: manipulator path tracking by deep reinforcement learning, side by side with Jacobian IK."""

__version__ = "0.1.0"
