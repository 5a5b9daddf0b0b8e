# One target per part of one request: make -f parts.mk REQUEST=dir/request-N.h5 PARTS=K -jJ
# (called by `femdem run --launch`, see Makefile). Each part is one femdem-rev process, with
# REV_THREADS threads over its points (1 by default; one part of N threads balances its points
# dynamically, N parts of one thread only by the planned cost).
BIN ?= ../../build/bin
REV_THREADS ?= 1
last := $(shell expr $(PARTS) - 1)
stem := $(patsubst %.h5,%,$(subst request-,response-,$(REQUEST)))
responses := $(foreach i,$(shell seq 0 $(last)),$(stem)-part-$(i)-of-$(PARTS).h5)

.PHONY: all
all: $(responses)

$(stem)-part-%-of-$(PARTS).h5: $(REQUEST)
	@$(BIN)/femdem-rev --request $(REQUEST) --part $*/$(PARTS) --threads $(REV_THREADS) > /dev/null
