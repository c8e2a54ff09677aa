"""Multi-panel figures of a reproduction: several cells' tracks (Figures 6, 9) or learning curves (7, 10) side by side.

Each panel is plain data (no run store access here), so a figure can be redrawn from saved JSON.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pathtrack.paths.obstacles import Obstacle  # noqa: E402
from pathtrack.reports.plots import draw_obstacle, equal_3d_axes, save_figure  # noqa: E402


@dataclass
class TrackPanel:
    title: str
    desired: np.ndarray
    tracks: Mapping[str, np.ndarray]
    obstacles: Sequence[Obstacle] = ()


@dataclass
class CurvePanel:
    """Learning curves: label -> (steps, mean, low, high); low/high may equal mean (one seed)."""

    title: str
    curves: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=dict)
    ylabel: str = "mean tracking error (m)"
    log_y: bool = True


def _grid_shape(n: int) -> tuple[int, int]:
    cols = 1 if n == 1 else 2
    return (n + cols - 1) // cols, cols


def plot_track_panels(out: str | Path, panels: Sequence[TrackPanel], suptitle: str = "") -> Path:
    rows, cols = _grid_shape(len(panels))
    three_d = np.asarray(panels[0].desired).shape[1] == 3
    fig = plt.figure(figsize=(6.0 * cols, 5.0 * rows))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, panel in enumerate(panels, start=1):
        ax = fig.add_subplot(rows, cols, i, projection="3d" if three_d else None)
        desired = np.asarray(panel.desired)
        ax.plot(*desired.T, "r-", lw=1.8, label="desired path")
        ax.plot(*desired[-1], "r*", ms=9)
        for j, (label, track) in enumerate(panel.tracks.items()):
            ax.plot(*np.asarray(track).T, color=colours[j % len(colours)], lw=1.0, ls="-" if j < 3 else "--", label=label)
        if three_d:
            for ob in panel.obstacles:
                draw_obstacle(ax, ob)
            equal_3d_axes(ax, [desired, *map(np.asarray, panel.tracks.values())], panel.obstacles)
            chord = desired[-1] - desired[0]
            ax.view_init(elev=20, azim=float(np.degrees(np.arctan2(chord[1], chord[0]))) + 90.0)
        else:
            ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(panel.title, fontsize=10)
        ax.legend(fontsize=7, loc="best")
    if suptitle:
        fig.suptitle(suptitle)
    return save_figure(fig, out)


def plot_curve_panels(out: str | Path, panels: Sequence[CurvePanel], suptitle: str = "") -> Path:
    rows, cols = _grid_shape(len(panels))
    fig, axes = plt.subplots(rows, cols, figsize=(6.0 * cols, 4.0 * rows), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, panel in zip(axes.ravel(), panels):
        for j, (label, (steps, mean, low, high)) in enumerate(panel.curves.items()):
            c = colours[j % len(colours)]
            ax.plot(steps, mean, color=c, lw=1.2, ls="-" if j < 3 else "--", label=label)
            if np.any(np.asarray(high) > np.asarray(low)):
                ax.fill_between(steps, low, high, color=c, alpha=0.2)
        if panel.log_y:
            ax.set_yscale("log")
        ax.set_title(panel.title, fontsize=10)
        ax.set_xlabel("environment steps")
        ax.set_ylabel(panel.ylabel)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="best")
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    if suptitle:
        fig.suptitle(suptitle)
    fig.tight_layout()
    return save_figure(fig, out)
