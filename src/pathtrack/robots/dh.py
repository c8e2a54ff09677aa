"""Standard Denavit-Hartenberg forward kinematics in plain numpy.

Independent of MuJoCo on purpose: it is the reference against which the hand-written MJCF
models are checked (the end-effector site must sit exactly on the DH flange frame).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pathtrack.robots.spec import DHRow


def dh_transform(row: DHRow, theta: float) -> np.ndarray:
    """Homogeneous transform of one standard DH row: Rz(theta + offset) Tz(d) Tx(a) Rx(alpha)."""
    th = theta + row.theta_offset
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(row.alpha), np.sin(row.alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, row.a * ct],
            [st, ct * ca, -ct * sa, row.a * st],
            [0.0, sa, ca, row.d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_frames(dh_rows: Sequence[DHRow], q: Sequence[float]) -> np.ndarray:
    """All DH frames {0}..{n} in the base frame, shape (n+1, 4, 4); frame {n} is the flange."""
    q = np.asarray(q, dtype=float)
    if q.shape != (len(dh_rows),):
        raise ValueError(f"dh_frames: got {q.size} joint values for {len(dh_rows)} DH rows")
    frames = np.empty((len(dh_rows) + 1, 4, 4))
    frames[0] = np.eye(4)
    for i, (row, theta) in enumerate(zip(dh_rows, q)):
        frames[i + 1] = frames[i] @ dh_transform(row, theta)
    return frames
