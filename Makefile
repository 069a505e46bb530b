# gim-morl: `make reproduce` runs the paper end to end, `make test` the test suite.
# Each target installs what it needs into .venv first, so each works alone on a fresh machine.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# CPU build of torch; pip takes it from this machine's disk.  Override e.g. TORCH_SPEC='torch==2.5.1'.
TORCH_SPEC ?= torch==2.13.0
BUDGET ?= default
TEST_WORKERS ?= 2   # pytest-xdist processes (one per core here); 0 runs the suite in this process

export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1

comma := ,

.PHONY: install test test-peers bench bench-gpu reproduce lint clean slurm browser system

install: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -c "import torch" 2>/dev/null || $(BIN)/python -m pip install -q "$(TORCH_SPEC)"
	$(call deps,$(BIN)/python,.[test])
	touch $@

# the rest of the dependencies through uv (pip's resolver took 114 s here, uv 13 s, for the same 137 packages; torch,
# already installed, is kept); pip where uv cannot be installed or fails.  --compile-bytecode: uv writes no .pyc by
# default (pip does), and where PYTHONDONTWRITEBYTECODE is set (this machine, CI) Python never writes them, so every
# process compiled mlflow, SB3, pandas and the rest from source: 15 s of CPU per `gim` process here, 7 s with them
deps = $(1) -m pip install -q uv && $(1) -m uv pip install -q --compile-bytecode --python $(1) -e "$(2)" \
	|| $(1) -m pip install -q -e "$(2)"

# worksteal: an idle worker takes queued tests from a busy one, so the long tests do not finish on one worker alone;
# the 15 slowest tests are listed at the end (where the suite's time goes, on this machine)
test: install
	$(BIN)/python -m compileall -q gim  # the project's own bytecode (an editable install has none; silent when fine)
	$(BIN)/python -m pytest -n $(TEST_WORKERS) $(if $(filter 0,$(TEST_WORKERS)),,--dist worksteal) --durations=15

# the optional extra (MORL-Baselines: CAPQL and its evaluation functions) in a virtual environment of its own
# (it pulls wandb and cvxpy and pins an older pillow), and the tests that use it
PEERS_VENV ?= .venv-peers
test-peers:
	test -x $(PEERS_VENV)/bin/python || $(PYTHON) -m venv $(PEERS_VENV)
	$(PEERS_VENV)/bin/python -c "import torch" 2>/dev/null || $(PEERS_VENV)/bin/python -m pip install -q "$(TORCH_SPEC)"
	$(call deps,$(PEERS_VENV)/bin/python,.[test$(comma)peers])
	$(PEERS_VENV)/bin/python -m pytest -n $(TEST_WORKERS) tests/test_capql.py tests/test_coverage_set.py tests/test_fair_comparison.py

bench: install
	$(BIN)/gim bench

# the whole GPU check in a few minutes (needs a CUDA build of torch: see README "Speed"): the update on the
# CPU and the GPU side by side, N learners batched on the GPU, then the learning step on the GPU
bench-gpu: install
	$(BIN)/gim bench update compute.device=cpu
	$(BIN)/gim bench update compute.device=cuda
	$(BIN)/gim bench batched compute.device=cuda
	$(BIN)/gim bench step compute.device=cuda

# Debian's one-node SLURM (the daemons tests/test_slurm.py starts, and docs/scale-out.md's recipe); needs root
SLURM_PACKAGES := slurmctld slurmd slurm-client munge
slurm:
	command -v slurmctld >/dev/null || { DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(SLURM_PACKAGES) \
	  || { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(SLURM_PACKAGES); }; }

# Debian's headless chromium and its driver (tests/test_browser.py loads the report in it); needs root
BROWSER_PACKAGES := chromium chromium-driver
browser:
	command -v chromedriver >/dev/null || { DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(BROWSER_PACKAGES) \
	  || { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(BROWSER_PACKAGES); }; }

# the system packages of the tests that skip without them (SLURM, a browser)
system: slurm browser

reproduce: install
	$(BIN)/gim reproduce budget=$(BUDGET)

lint: install
	$(BIN)/ruff check gim tests

clean:
	rm -rf $(VENV) runs
