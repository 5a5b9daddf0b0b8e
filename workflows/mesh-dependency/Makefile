# Mesh dependency of the shear band with the classical (local) softening continuum
# (docs/second-gradient.md). The biaxial test of band_study.py on several Q8 meshes; each
# output folder gets bands.csv (mesh, element_size, band_width, band_angle_deg,
# peak_q_over_s2, wall_s, ...), curves.png (q/sigma2 against eps11, all meshes),
# band_width.png (band width against element size) and maps.png (sqrt(J2) maps, profiles).
#   make quick     4x8 and 8x16, 40 increments to eps11 = 6 %     -> out-quick/
#   make full      8x16, 12x24, 16x32, 32x64, 100 increments to 10 %  -> out/
#                  (FULL_MESHES=... for others; Newton stops on 20x40 near the peak and on 64x128 at
#                  5.7 %: docs/second-gradient.md)
#   make femdem    FEMxDEM (`femdem run`, 80-grain REVs) on 2x4 and 4x8 Q8 to eps11 = 3 %
#                  -> out-femdem/ (about 1.5 + 16 min on 2 shared cores; docs/second-gradient.md)
HERE    := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
ROOT    ?= ../..
BUILD   ?= $(ROOT)/build
SG_RUN  ?= $(BUILD)/bin/sg-run
FEMDEM  ?= $(BUILD)/bin/femdem
PYTHON  ?= /usr/bin/python3
STUDY_PY := $(HERE)band_study.py
STUDY   := $(PYTHON) $(STUDY_PY)
OUT_QUICK ?= out-quick
OUT     ?= out
# Regularization of this study: none (the workflows/regularization Makefile sets D).
D       ?= 0
TITLE   ?= classical
COMPARE ?= $(HERE)../regularization/out-quick/bands.csv

QUICK_MESHES := 4x8 8x16
FULL_MESHES  ?= 8x16 12x24 16x32 32x64

# FEMxDEM variant: meshes, REV size, strain, nominal increments, threads, and its modulus (Pa m^2,
# sigma2 = 100 kPa; 0 = classical; the regularization Makefile sets it).
OUT_FEMDEM       ?= out-femdem
FEMDEM_MESHES    ?= 2x4 4x8
FEMDEM_GRAINS    ?= 80
FEMDEM_STRAIN    ?= 0.03
FEMDEM_INCREMENTS ?= 15
FEMDEM_THREADS   ?= 2
FEMDEM_D         ?= 0
# The other study's FEMxDEM output, drawn in the band-width and q/sigma2 plots when it exists.
FEMDEM_OTHER     ?= $(HERE)../regularization/out-femdem

.PHONY: quick full femdem clean
quick: $(OUT_QUICK)/bands.csv
full: $(OUT)/bands.csv
femdem: $(OUT_FEMDEM)/bands.csv

$(OUT_QUICK)/%/history.csv: $(SG_RUN) $(STUDY_PY)
	$(STUDY) run --mesh $* --out $(OUT_QUICK) --D $(D) --increments 40 --eps-end 0.06 --sg-run $(SG_RUN)

$(OUT)/%/history.csv: $(SG_RUN) $(STUDY_PY)
	$(STUDY) run --mesh $* --out $(OUT) --D $(D) --increments 100 --eps-end 0.1 --sg-run $(SG_RUN)

$(OUT_QUICK)/bands.csv: $(foreach m,$(QUICK_MESHES),$(OUT_QUICK)/$(m)/history.csv)
	MPLBACKEND=Agg $(STUDY) report --runs $(foreach m,$(QUICK_MESHES),$(OUT_QUICK)/$(m)) \
	  --out $(OUT_QUICK) --title "$(TITLE)" --compare $(COMPARE)

$(OUT)/bands.csv: $(foreach m,$(FULL_MESHES),$(OUT)/$(m)/history.csv)
	MPLBACKEND=Agg $(STUDY) report --runs $(foreach m,$(FULL_MESHES),$(OUT)/$(m)) \
	  --out $(OUT) --title "$(TITLE)" --compare $(subst out-quick,out,$(COMPARE))

# wall_s.txt is written only when femdem run succeeded (a failed run leaves its partial
# history.csv, which must not count as done). The binary and the script are order-only
# prerequisites: these runs cost minutes each, so a rebuild or an edit of the report does not
# redo them (make -B femdem, or make clean, does).
$(OUT_FEMDEM)/%/wall_s.txt: | $(FEMDEM) $(STUDY_PY)
	$(STUDY) run-femdem --mesh $* --out $(OUT_FEMDEM) --D $(FEMDEM_D) --grains $(FEMDEM_GRAINS) \
	  --increments $(FEMDEM_INCREMENTS) --eps-end $(FEMDEM_STRAIN) --threads $(FEMDEM_THREADS) \
	  --femdem $(FEMDEM)

$(OUT_FEMDEM)/bands.csv: $(foreach m,$(FEMDEM_MESHES),$(OUT_FEMDEM)/$(m)/wall_s.txt) $(STUDY_PY)
	MPLBACKEND=Agg $(STUDY) report --runs $(foreach m,$(FEMDEM_MESHES),$(OUT_FEMDEM)/$(m)) \
	  --out $(OUT_FEMDEM) --title "FEMxDEM, $(TITLE)" --compare $(FEMDEM_OTHER)/bands.csv \
	  --compare-runs $(foreach m,$(FEMDEM_MESHES),$(FEMDEM_OTHER)/$(m))

clean:
	rm -rf $(OUT_QUICK) $(OUT) $(OUT_FEMDEM)
