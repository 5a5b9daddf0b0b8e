# One target per part of one request: make -f parts.mk REQUEST=dir/request-N.h5 PARTS=K -jJ
# (called by `femdem run --launch`, see Makefile). Each part is one femdem-rev process.
BIN ?= ../../build/bin
last := $(shell expr $(PARTS) - 1)
stem := $(patsubst %.h5,%,$(subst request-,response-,$(REQUEST)))
responses := $(foreach i,$(shell seq 0 $(last)),$(stem)-part-$(i)-of-$(PARTS).h5)

.PHONY: all
all: $(responses)

$(stem)-part-%-of-$(PARTS).h5: $(REQUEST)
	@$(BIN)/femdem-rev --request $(REQUEST) --part $*/$(PARTS) > /dev/null
