# make figures: environment (if needed), the paper studies, the figures.
# make test:    environment (if needed), the test suite.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
RUNS   := results/runs
FIGS   := results/figures
AUXBEAR := $(BIN)/auxbear

.PHONY: env figures test test-fast lint bench clean

env: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

$(RUNS)/%.h5: studies/%.yaml $(STAMP) auxbear/*.py auxbear/kernel/*.py
	@mkdir -p $(RUNS)
	$(AUXBEAR) run $< -o $@ --force -j 2

figures: $(RUNS)/paper-fig3.h5 $(RUNS)/paper-fig4.h5 $(RUNS)/paper-fig6.h5
	@mkdir -p $(FIGS)
	$(AUXBEAR) figure 3 $(RUNS)/paper-fig3.h5 -o $(FIGS)/fig3.png
	$(AUXBEAR) figure 4 $(RUNS)/paper-fig4.h5 -o $(FIGS)/fig4.png
	$(AUXBEAR) figure 5 $(RUNS)/paper-fig4.h5 -o $(FIGS)/fig5.png
	$(AUXBEAR) figure 6 $(RUNS)/paper-fig6.h5 -o $(FIGS)/fig6.png
	$(AUXBEAR) show $(RUNS)/paper-fig3.h5
	$(AUXBEAR) show $(RUNS)/paper-fig4.h5
	$(AUXBEAR) show $(RUNS)/paper-fig6.h5

test: $(STAMP)
	$(BIN)/pytest -q

test-fast: $(STAMP)
	$(BIN)/pytest -q -m "not slow"

lint: $(STAMP)
	$(BIN)/ruff check auxbear tests
	$(BIN)/ruff format --check auxbear tests

bench: $(STAMP)
	$(AUXBEAR) bench

clean:
	rm -rf $(RUNS) .pytest_cache
