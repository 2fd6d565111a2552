# Two set-up commands for a fresh machine: `make demo` and `make test`.
# Every install is locked by constraints.txt (exact versions); `make lock` regenerates it.
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
EXTRAS := test,ray,franka
LOCK := constraints.txt

.PHONY: demo test bench lock clean

$(STAMP): pyproject.toml $(LOCK)
	python3 -m venv $(VENV)
	$(PY) -m pip install -q -c $(LOCK) pip setuptools
	$(PY) -m pip install -q -c $(LOCK) -e '.[$(EXTRAS)]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/tasktune demo

test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist worksteal --durations=15

bench: $(STAMP)
	$(VENV)/bin/tasktune bench sim

# The lock: the newest releases pyproject.toml allows, installed into a scratch venv, frozen with
# exact versions (pip and setuptools included; tasktune itself left out).
lock:
	rm -rf .lock-venv
	python3 -m venv .lock-venv
	.lock-venv/bin/python -m pip install -q --upgrade pip setuptools
	.lock-venv/bin/python -m pip install -q -e '.[$(EXTRAS)]'
	.lock-venv/bin/python -m pip freeze --all --exclude-editable | grep -v -i '^tasktune' > $(LOCK)
	rm -rf .lock-venv

clean:
	rm -rf $(VENV) build src/*.egg-info
