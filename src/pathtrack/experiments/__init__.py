"""The paper's experiments as data, and the runner that reproduces them (``pathtrack reproduce``).

* :mod:`~pathtrack.experiments.registry` — every cell of Tables 1-6 and Figures 3-10, by name;
* :mod:`~pathtrack.experiments.budgets` — how long each cell trains (``quick``, ``paper``, ``smoke``);
* :mod:`~pathtrack.experiments.cells` — one (cell, seed): train / resume / reuse, then evaluate;
* :mod:`~pathtrack.experiments.executors` — local worker processes or Ray tasks;
* :mod:`~pathtrack.experiments.aggregate` — statistics over seeds;
* :mod:`~pathtrack.experiments.runner` — :func:`reproduce`, which ties them together.
"""

from pathtrack.experiments.budgets import BUDGETS, Budget, get_budget
from pathtrack.experiments.cells import CellOutcome, CellTask, run_cell
from pathtrack.experiments.executors import LocalExecutor, RayExecutor, make_executor
from pathtrack.experiments.registry import EXPERIMENTS, Cell, Experiment, experiment_names, plan_cells, select
from pathtrack.experiments.runner import ReproduceResult, build_tasks, reproduce

__all__ = [
    "BUDGETS", "Budget", "get_budget", "CellOutcome", "CellTask", "run_cell", "LocalExecutor", "RayExecutor",
    "make_executor", "EXPERIMENTS", "Cell", "Experiment", "experiment_names", "plan_cells", "select",
    "ReproduceResult", "build_tasks", "reproduce",
]
