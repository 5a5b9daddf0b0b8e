# Error against run time of the numerical settings (issue 6, docs/studies.md). The sweeps are the
# entries of study_table.py (REV inertial number, time-step fraction, REV size over seeds,
# FEMxDEM tangent x Newton strategy, relaxation, load increments, FEM mesh size, ...).
#   make -C workflows/studies quick   small sizes (about 1.5 min on 2 cores): out-quick/
#   make -C workflows/studies full    the full table (hours on 2 cores): out/
# Each leaves error_vs_time.csv, summary.md and pareto.png.
BUILD ?= ../../build
BIN := $(abspath $(BUILD))/bin
PYTHON ?= /usr/bin/python3
JOBS ?= 2
OUT ?= out
OUT_QUICK ?= out-quick
ONLY ?=

.PHONY: all full quick clean
all: full
full:
	$(PYTHON) studies.py --bin $(BIN) --out $(OUT) --table full --jobs $(JOBS) $(if $(ONLY),--only $(ONLY))
quick:
	$(PYTHON) studies.py --bin $(BIN) --out $(OUT_QUICK) --table quick --jobs $(JOBS) --timeout 120 $(if $(ONLY),--only $(ONLY))
clean:
	rm -rf out out-quick
