"""Read a robot's MJCF or URDF file into an editable ``mujoco.MjSpec``, with errors that name the file.

MuJoCo's own parse errors say what is wrong but not which file of a project was being read;
everything that loads a robot goes through :func:`load_mjspec` so that a broken or missing
file is reported the same way everywhere.
"""

from __future__ import annotations

from pathlib import Path

import mujoco

from pathtrack.robots.errors import RobotModelError


def load_mjspec(path: str | Path) -> mujoco.MjSpec:
    """Parse ``path`` (MJCF or URDF). URDF keeps its fixed-joint links so they can be named (e.g. as the end effector)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"robot model file not found: {path}")
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise RobotModelError(f"cannot load robot model {path}: {exc}") from exc
    if path.suffix.lower() == ".urdf":
        # MuJoCo fuses links hung on fixed joints into their parents by default for URDF;
        # a flange/tool link then vanishes, so keep them.
        spec.compiler.fusestatic = False
    return spec


def compile_mjspec(spec: mujoco.MjSpec, path: str | Path) -> mujoco.MjModel:
    """Compile ``spec`` (read from ``path``), turning MuJoCo's compile error into a :class:`RobotModelError`."""
    try:
        return spec.compile()
    except ValueError as exc:
        raise RobotModelError(f"robot model {path} fails to compile: {exc}") from exc
