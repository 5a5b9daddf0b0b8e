# Biaxial shear-band study with the Drucker-Prager softening law (docs/fem.md, section
# "Softening biaxial study"). Runs fem-run on the 8x16 and 16x32 Q8 scenes and makes the
# figures (docs/img/fem-softening-*.png) and the band-width table (band_widths.csv).
#   make            everything (about 45 s on 2 cores)
#   make runs       the two fem-run calls only
#   make figures    figures and band widths from existing runs
ROOT    ?= ../..
BUILD   ?= $(ROOT)/build
FEM_RUN ?= $(BUILD)/bin/fem-run
PYTHON  ?= /usr/bin/python3
OUT     ?= out
IMG     ?= $(ROOT)/docs/img

MESHES := 8x16 16x32

.PHONY: all runs figures clean
all: figures

runs: $(foreach m,$(MESHES),$(OUT)/$(m)/history.csv)

$(OUT)/%/history.csv: biaxial_%.yaml $(FEM_RUN)
	$(FEM_RUN) --scene $< --out $(OUT)/$* --quiet --overwrite

figures: runs
	MPLBACKEND=Agg $(PYTHON) plot_softening.py --runs $(foreach m,$(MESHES),$(OUT)/$(m)) \
	  --img $(IMG) --csv band_widths.csv

clean:
	rm -rf $(OUT)
