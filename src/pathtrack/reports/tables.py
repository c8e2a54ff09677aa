"""Plain-text tables of tracking metrics, one column per tracker, for the terminal and the README."""

from __future__ import annotations

from typing import Mapping

ROWS = (
    ("mean_tracking_error", "average error between tracks (m)", "{:.4f}"),
    ("final_distance", "distance between end-point and goal (m)", "{:.4f}"),
    ("max_tracking_error", "max tracking error (m)", "{:.4f}"),
    ("mean_path_deviation", "mean deviation from path polyline (m)", "{:.4f}"),
    ("smoothness", "smoothness, mean turning angle (rad)", "{:.4f}"),
    ("energy", "energy, net (J)", "{:.3f}"),
    ("energy_abs", "energy, absolute (J)", "{:.3f}"),
    ("contact_steps", "steps in contact with obstacles", "{:.0f}"),
    ("return", "return", "{:.3f}"),
    ("steps", "steps", "{:.0f}"),
)


def _cell(value, fmt: str) -> str:
    if isinstance(value, Mapping):
        text = fmt.format(value["mean"])
        return text + (" ± " + fmt.format(value["std"]) if value.get("std") else "")
    return fmt.format(value)


def metrics_table(columns: Mapping[str, Mapping]) -> str:
    """Markdown table: rows are metrics, columns are trackers; values are floats or {mean, std}."""
    names = list(columns)
    lines = ["| metric | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]
    for key, label, fmt in ROWS:
        if not any(key in columns[n] for n in names):
            continue
        cells = [_cell(columns[n][key], fmt) if key in columns[n] else "–" for n in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
