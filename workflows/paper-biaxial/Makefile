# The paper's FEMxDEM biaxial test (docs/couple.md).
#   make quick   2 x 4 Q8, 80-grain REVs, 5 % axial strain: about two minutes on 2 cores
#   make paper   8 x 16 Q8 (512 REVs of 400 grains), 10 % in 100 increments: about 13 minutes
#                on 2 cores (757 s measured on 15 Dec 2026, docs/benchmarks.md)
# Data and figures land in out-quick/ and out-paper/ (fig5.png: macro q/sigma2 and eps_v against
# eps11 with the single-REV dem-run curve; fig7.png: principal stresses of two Gauss points;
# fig2-in-band.png, fig2-outside.png: the final REVs of those two points, with contact forces;
# fig6.png: deformed mesh and strain-invariant map at eps11 = 3 %; fields/results.xdmf: ParaView).
BUILD   ?= ../../build
FEMDEM  ?= $(BUILD)/bin/femdem
DEMRUN  ?= $(BUILD)/bin/dem-run
DEMDRAW ?= $(BUILD)/bin/dem-draw
PYTHON  ?= /usr/bin/python3
THREADS ?= 0
STRAIN_quick = 0.05
STRAIN_paper = 0.1

.PHONY: quick paper clean
quick: out-quick/fig5.png out-quick/fig2-in-band.png out-quick/fig6.png
paper: out-paper/fig5.png out-paper/fig2-in-band.png out-paper/fig6.png

.PRECIOUS: out-%/history.csv out-%/rev-biaxial.csv
out-%/history.csv: %.yaml $(FEMDEM)
	$(FEMDEM) run --scene $< --out out-$* --threads $(THREADS) --overwrite

# The single REV (the one every Gauss point starts from) under the stand-alone biaxial path, at
# the scene's loading time step (law.time_step_scale, 1 where the scene has none).
time_step_scale = $(or $(shell sed -n 's/^ *time_step_scale: *\([0-9.eE+-]*\).*/\1/p' $(1)),1)
out-%/rev-biaxial.csv: out-%/history.csv
	$(DEMRUN) --rev out-$*/rev.h5 --path biaxial --strain $(STRAIN_$*) --inertial-number 1e-3 \
	  --time-step-scale $(call time_step_scale,$*.yaml) --output-every 0.0005 --csv $@

out-%/fig5.png: out-%/history.csv out-%/rev-biaxial.csv plot.py
	$(PYTHON) plot.py out-$*

# Fig. 2 for a Gauss point: the final REVs of the points of Fig. 7 (in the band, outside).
out-%/fig2-in-band.png: out-%/history.csv
	$(DEMDRAW) --rev out-$*/rev-in-band.h5 --out $@ --title "REV in the band (end of the run)"
	$(DEMDRAW) --rev out-$*/rev-outside.h5 --out out-$*/fig2-outside.png \
	  --title "REV outside the band (end of the run)"

# Fig. 6: deformed mesh coloured by sqrt(J2) of the strain deviator at eps11 = 3 %.
out-%/fig6.png: out-%/history.csv
	$(BUILD)/bin/fem-plot-map --results out-$*/fields/results.h5 --out $@ --eps11 0.03 \
	  --scale 5 --title "FEMxDEM, eps11 = 3 % (displacements x5)"

clean:
	rm -rf out-quick out-paper
