# The same biaxial study as workflows/mesh-dependency with the second-gradient element
# (docs/second-gradient.md): regularization {type: second_gradient, D: $(D)}.
#   make quick     4x8 and 8x16 -> out-quick/bands.csv, curves.png, band_width.png, maps.png
#   make full      16x32, 32x64, 64x128 -> out/
#   make femdem    not available yet
ROOT ?= ../..
D    ?= 1e-5
.PHONY: quick full femdem clean
quick full femdem clean:
	$(MAKE) -f $(CURDIR)/../mesh-dependency/Makefile -C $(CURDIR) $@ ROOT=$(abspath $(ROOT)) \
	  D=$(D) TITLE="second gradient, D = $(D)" COMPARE=$(CURDIR)/../mesh-dependency/out-quick/bands.csv
