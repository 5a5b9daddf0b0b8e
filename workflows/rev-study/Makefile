# REV studies of the paper's REV (issue 2): peak strength with and without cohesion over seeds,
# and quasi-statics as error against run time for inertial numbers and time-step fractions.
#   make -C workflows/rev-study            full study (400 grains, 5 seeds; ~10 min on 2 cores)
#   make -C workflows/rev-study quick      small variant (100 grains, 3 seeds; ~1 min)
# Outputs in out/ (or out-quick/): runs.csv (one line per run), summary.md, error_vs_time.png.
BUILD ?= ../../build
BIN := $(abspath $(BUILD))/bin
PYTHON ?= /usr/bin/python3
JOBS ?= 2
OUT ?= out
OUT_QUICK ?= out-quick

.PHONY: all full quick clean
all: full
full:
	$(PYTHON) rev_study.py --bin $(BIN) --out $(OUT) --grains 400 --seeds 1 2 3 4 5 --jobs $(JOBS)
quick:
	$(PYTHON) rev_study.py --bin $(BIN) --out $(OUT_QUICK) --grains 100 --seeds 1 2 3 \
	  --inertial 2e-3 1e-3 5e-4 --dt-fractions 0.1 0.2 0.3 --strain 0.04 --jobs $(JOBS)
clean:
	rm -rf out out-quick
