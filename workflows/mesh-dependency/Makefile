# Mesh dependency of the shear band with the classical (local) softening continuum
# (docs/second-gradient.md). The biaxial test of band_study.py on several Q8 meshes; each
# output folder gets bands.csv (mesh, element_size, band_width, band_angle_deg,
# peak_q_over_s2, wall_s, ...), curves.png (q/sigma2 against eps11, all meshes),
# band_width.png (band width against element size) and maps.png (sqrt(J2) maps, profiles).
#   make quick     4x8 and 8x16, 40 increments to eps11 = 6 %     -> out-quick/
#   make full      16x32, 32x64, 64x128, 100 increments to 10 %    -> out/
#   make femdem    not available yet (the FEMxDEM scene has no regularization key yet)
HERE    := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
ROOT    ?= ../..
BUILD   ?= $(ROOT)/build
SG_RUN  ?= $(BUILD)/bin/sg-run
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
FULL_MESHES  := 16x32 32x64 64x128

.PHONY: quick full femdem clean
quick: $(OUT_QUICK)/bands.csv
full: $(OUT)/bands.csv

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

femdem:
	@echo "femdem: the FEMxDEM variant needs the regularization key in femdem scenes" \
	  "(libcouple couple_scene.cpp), not done yet: see docs/second-gradient.md" >&2; exit 1

clean:
	rm -rf $(OUT_QUICK) $(OUT)
