# Two commands on a fresh machine: `make demo` (train + evaluate the default tracker) and
# `make test`. Both create .venv and install pathtrack into it on first use.
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,ray]"
	touch $@

.PHONY: install demo test bench
install: $(BIN)/.installed

demo: $(BIN)/.installed
	$(BIN)/pathtrack demo

test: $(BIN)/.installed
	$(BIN)/python -m pytest -q

# The quick measurements (a few minutes); benchmarks/learned_trackers.py trains for an hour and runs by hand, and so
# does the full benchmarks/time_to_accuracy.py (its reduced run here checks that it works).
bench: $(BIN)/.installed
	$(BIN)/python benchmarks/fk_accuracy.py
	$(BIN)/python benchmarks/pid_settling.py
	$(BIN)/python benchmarks/baseline_metrics.py
	$(BIN)/python benchmarks/env_throughput.py
	$(BIN)/python benchmarks/training_throughput.py
	$(BIN)/python benchmarks/action_latency.py
	$(BIN)/python benchmarks/train_memory.py
	$(BIN)/python benchmarks/time_to_accuracy.py --seeds 0 --max-steps 6000 --eval-every 1000
