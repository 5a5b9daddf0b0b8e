# File-based FEMxDEM co-simulation (docs/cosim.md): `femdem run --exchange` writes one request
# file per REV evaluation and runs the launch command below, which is make itself: parts.mk has
# one target per part (a femdem-rev run), so `make -j` evaluates the parts side by side. On a
# cluster, replace LAUNCH by a scheduler call that waits (e.g. sbatch --wait --array=0-K-1 ...).
#
#   make quick            the quick paper scene (2 x 4 Q8, 80-grain REVs), PARTS parts
#   make check            quick, then the same scene in-process, and compare the numbers
#   PARTS=1 JOBS=1 REV_THREADS=2   one femdem-rev per request on 2 threads (one machine: the
#                         thread pool balances the points; docs/benchmarks.md)
#   SERVERS=1             REV servers instead: PARTS femdem-rev --serve processes started once,
#                         keeping the REV states in memory between requests (docs/cosim.md); on
#                         a cluster, replace SERVE by a command that starts them on other machines
BUILD ?= ../../build
BIN := $(abspath $(BUILD))/bin
SCENE ?= ../paper-biaxial/quick.yaml
PARTS ?= 4
JOBS ?= 2
REV_THREADS ?= 1
OUT ?= out-quick
LAUNCH ?= $(MAKE) -s --no-print-directory -f $(CURDIR)/parts.mk BIN=$(BIN) REQUEST={request} PARTS={parts} REV_THREADS=$(REV_THREADS) -j$(JOBS)
SERVERS ?= 0
SERVE ?= i=0; while [ $$i -lt {parts} ]; do $(BIN)/femdem-rev --serve {exchange} --part $$i/{parts} --threads $(REV_THREADS) & i=$$((i + 1)); done; wait
ifeq ($(SERVERS),1)
DRIVE := --servers '$(SERVE)'
else
DRIVE := --launch '$(LAUNCH)'
endif

.PHONY: quick check clean
quick: $(OUT)/done

# A killed run (the machine, the job's time limit, Ctrl-C) leaves a checkpoint: `make` again
# resumes it (femdem run --resume, docs/restart.md) instead of starting over. The stamp `done`
# appears only when the run completed. An earlier run that completed is redone from the start
# (the scene or the tools changed).
$(OUT)/done: $(SCENE) $(BIN)/femdem $(BIN)/femdem-rev parts.mk
	@mkdir -p $(OUT)
	resume=--overwrite; \
	if grep -qs '^complete = false' $(OUT)/checkpoints/manifest.txt; then \
	  echo "resuming $(OUT) from its latest checkpoint"; resume="--resume $(OUT)"; fi; \
	$(BIN)/femdem run --scene $(SCENE) --out $(OUT) $$resume --exchange $(OUT)/exchange \
	  --parts $(PARTS) --threads 1 $(DRIVE) >> $(OUT).log
	@tail -5 $(OUT).log
	@touch $@

$(OUT)/in-process/history.csv: $(SCENE) $(BIN)/femdem
	$(BIN)/femdem run --scene $(SCENE) --out $(OUT)/in-process --overwrite > $(OUT)/in-process.log

# Identical numbers (all columns but the wall-clock time).
check: $(OUT)/done $(OUT)/in-process/history.csv
	cut -d, -f10 --complement $(OUT)/history.csv > $(OUT)/files.csv
	cut -d, -f10 --complement $(OUT)/in-process/history.csv > $(OUT)/memory.csv
	cmp $(OUT)/files.csv $(OUT)/memory.csv
	cmp $(OUT)/gauss.csv $(OUT)/in-process/gauss.csv
	@echo "file-based and in-process runs agree exactly"

clean:
	rm -rf $(OUT) $(OUT).log
