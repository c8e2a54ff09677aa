"""Learned trackers ready to use: the shipped general (any-path) trackers, or one from a run directory.

A shipped tracker is a folder beside this file (``ur5_any_path_sincos_utd05/``, ``iiwa7_any_path_sincos/``, ...) holding the
deterministic actor's weights (``actor.npz``, read by :class:`~pathtrack.training.numpy_policy.NumpyActor`,
no torch needed), the run configuration it was trained with (``config.yaml``) and the held-out
benchmark results it was shipped with (``benchmark.json``).

:func:`load_tracker` takes a shipped name, or a run directory: one written by ``pathtrack train``
(``config.yaml`` + ``best_model.zip``/``model.zip``) or by ``benchmarks/train_any_path.py``
(``config.yaml`` + ``best_actor.npz``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pathtrack.config import ConfigError, EnvConfig, RunConfig, load_run_config
from pathtrack.training.numpy_policy import NumpyActor

PRETRAINED_DIR = Path(__file__).parent
#: The tracker ``pathtrack track --robot ROBOT`` uses when no ``--policy`` is given: for the UR5 since session 20
#: ``ur5_any_path_sincos_near_axis`` (``ur5_any_path_sincos``'s config, 3 x 60 min at 2 updates per 8-env step on
#: any_path_v6, v7, v8: the most precise UR5 tracker on validation and every held-out suite, and the first general
#: tracker to hold the paper's own UR5 path as well as the single-path policy, 9.5 mm; the earlier ones stay shipped); for the
#: iiwa 7 since session 19 ``iiwa7_any_path_sincos`` (sin/cos joint angles, log reward, 60 min at 2 updates per 8-env
#: step: held-out v1 median 0.64 mm against ``iiwa7_any_path``'s 2.39, which stays shipped).
DEFAULT_TRACKER = {"ur5": "ur5_any_path_sincos_near_axis", "iiwa7": "iiwa7_any_path_sincos"}


@dataclass(frozen=True)
class LearnedTracker:
    """A deterministic actor and the environment configuration (observation, command mode) it acts in."""

    name: str
    actor: NumpyActor
    config: RunConfig
    source: Path
    shipped_benchmark: dict | None = None

    @property
    def env_config(self) -> EnvConfig:
        return self.config.env


class ActorTracker:
    """A :class:`~pathtrack.evaluation.Tracker` that acts with a NumPy actor on the observation alone."""

    def __init__(self, actor: NumpyActor, name: str = "policy") -> None:
        self.actor = actor
        self.name = name

    def reset(self, env) -> None:
        pass

    def act(self, obs: np.ndarray, env) -> np.ndarray:
        return self.actor(obs)


def shipped_trackers() -> list[str]:
    return sorted(p.name for p in PRETRAINED_DIR.iterdir() if (p / "actor.npz").is_file())


def default_tracker_name(robot: str) -> str:
    try:
        return DEFAULT_TRACKER[robot]
    except KeyError:
        raise ConfigError(
            f"no shipped tracker for robot {robot!r} (shipped for: {', '.join(sorted(DEFAULT_TRACKER))}); "
            "give --policy RUN with a run trained for it"
        ) from None


def load_tracker(spec: str | Path) -> LearnedTracker:
    """A shipped tracker by name, or the best policy of a run directory."""
    folder = Path(spec)
    shipped = PRETRAINED_DIR / str(spec)
    if not folder.is_dir() and (shipped / "actor.npz").is_file():
        folder = shipped
    if not folder.is_dir():
        raise ConfigError(
            f"--policy {spec}: neither a run directory nor a shipped tracker (shipped: {', '.join(shipped_trackers()) or 'none'})"
        )
    config_file = folder / "config.yaml"
    if not config_file.is_file():
        raise ConfigError(f"{folder} holds no config.yaml: not a run directory or shipped tracker")
    config = load_run_config(config_file)
    benchmark = json.loads((folder / "benchmark.json").read_text()) if (folder / "benchmark.json").is_file() else None
    for name in ("actor.npz", "best_actor.npz"):
        if (folder / name).is_file():
            actor = NumpyActor.load(folder / name)
            break
    else:
        from pathtrack.training.numpy_policy import actor_from_model
        from pathtrack.training.policy import load_policy
        from pathtrack.training.run_dir import RunDirectory

        if config.algorithm != "sac":
            raise ConfigError(f"{folder}: a {config.algorithm.upper()} run; only SAC actors can be loaded as trackers")
        actor = actor_from_model(load_policy(RunDirectory(folder).policy_file(), config.algorithm))
    return LearnedTracker(name=folder.name, actor=actor, config=config, source=folder, shipped_benchmark=benchmark)
