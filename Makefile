# Every target builds the venv when it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: venv test demo bench lint fuzz soak docs clean

venv: $(STAMP)

$(STAMP): requirements.txt setup.py scripts/build_interfaces.sh
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	bash scripts/build_interfaces.sh $(VENV)
	$(BIN)/python -m pip install --quiet --no-deps -e .
	$(BIN)/python -m auv_afhsmc.core.warmup
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q test

demo: $(STAMP)
	bash scripts/demo.sh

fuzz: $(STAMP)
	HYPOTHESIS_PROFILE=fuzz FUZZ_TALLY=runs/fuzz_tally.json $(BIN)/python -m pytest -q \
		-p no:timeout test/test_fuzz.py
	$(BIN)/python scripts/reliability_doc.py --fuzz runs/fuzz_tally.json

soak: $(STAMP)
	$(BIN)/python scripts/soak.py

bench: $(STAMP)
	$(BIN)/python scripts/bench.py

docs: $(STAMP)
	$(BIN)/python -m auv_afhsmc.paramdoc

lint: $(STAMP)
	$(BIN)/flake8 auv_afhsmc test scripts launch setup.py

clean:
	rm -rf $(VENV) build install log runs *.egg-info
