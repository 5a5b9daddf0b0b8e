# Stability on stiff and extreme cases (issue 6, docs/stability.md): every case of
# stability_cases.py either completes (energy balance and stress-control error reported) or is
# refused with a message; anything else makes the target fail.
#   make -C workflows/stability quick   the fast cases (about a minute on 2 cores): out-quick/
#   make -C workflows/stability full    every case: out/
# Each leaves outcomes.csv (case, outcome, message, wall_s, ...) and outcomes.md.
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
	$(PYTHON) stability.py --bin $(BIN) --out $(OUT) --jobs $(JOBS) $(if $(ONLY),--only $(ONLY))
quick:
	$(PYTHON) stability.py --bin $(BIN) --out $(OUT_QUICK) --quick --jobs $(JOBS) $(if $(ONLY),--only $(ONLY))
clean:
	rm -rf out out-quick
