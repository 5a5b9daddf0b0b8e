# The same biaxial study as workflows/mesh-dependency with the second-gradient element
# (docs/second-gradient.md): regularization {type: second_gradient, D: $(D)}.
#   make quick     4x8 and 8x16 -> out-quick/bands.csv, curves.png, band_width.png, maps.png
#   make full      8x16, 12x24, 16x32, 20x40 -> out/ (about 20 min on one core: the LU of the
#                  extra fields; 32x64 would take ~2 h, FULL_MESHES="..." to choose)
#   make femdem    FEMxDEM (femdem run) on 2x4 and 4x8 Q8 with {type: second_gradient, D: $(DF)}
#                  (DF in Pa m^2: the FEMxDEM scene is in physical units, sigma2 = 100 kPa)
#                  -> out-femdem/ (about 1 + 11 min on 2 shared cores; on these coarse meshes
#                  D = 100 and D = 25 give a diffuse field, no band: docs/second-gradient.md)
#   make femdem DF=25 OUT_FEMDEM=out-femdem-D25    another modulus, another folder
ROOT ?= ../..
D    ?= 1e-5
FULL_MESHES ?= 8x16 12x24 16x32 20x40
DF   ?= 100
.PHONY: quick full clean
quick full clean:
	$(MAKE) -f $(CURDIR)/../mesh-dependency/Makefile -C $(CURDIR) $@ ROOT=$(abspath $(ROOT)) \
	  D=$(D) FULL_MESHES="$(FULL_MESHES)" TITLE="second gradient, D = $(D)" COMPARE=$(CURDIR)/../mesh-dependency/out-quick/bands.csv
.PHONY: femdem
femdem:
	$(MAKE) -f $(CURDIR)/../mesh-dependency/Makefile -C $(CURDIR) $@ ROOT=$(abspath $(ROOT)) \
	  FEMDEM_D=$(DF) TITLE="second gradient, D = $(DF) Pa m2" \
	  FEMDEM_OTHER=$(CURDIR)/../mesh-dependency/out-femdem
