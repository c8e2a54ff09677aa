"""Reports: figures in the paper's style and metric tables."""

from pathtrack.reports.plots import plot_tracks, plot_training_curve
from pathtrack.reports.tables import metrics_table

__all__ = ["plot_tracks", "plot_training_curve", "metrics_table"]
