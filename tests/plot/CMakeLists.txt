# Tests of the Python plotting tools (tools/plot): a small REV from dem-pack, a short biaxial
# run from dem-run, then dem-draw and rev-plot-biaxial on them, checked by check_plot.py.
set(FEMDEM_PLOT_TEST_GRAIN_COUNTS "60;200" CACHE STRING
    "grains of the REV the plotting tests draw (later counts are fallbacks if dem-pack fails)")
if(NOT FEMDEM_PLOT_PYTHON_OK OR NOT TARGET dem-pack OR NOT TARGET dem-run)
  message(STATUS "femdem plot tests skipped (no Python with numpy/matplotlib/h5py, or no "
                 "dem-pack/dem-run)")
  return()
endif()

set(work ${CMAKE_CURRENT_BINARY_DIR})
set(check ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_plot.py)
set(draw ${FEMDEM_PLOT_BIN_DIR}/dem-draw)
set(biaxial ${FEMDEM_PLOT_BIN_DIR}/rev-plot-biaxial)

add_test(NAME plot.pack
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pack_small_rev.sh $<TARGET_FILE:dem-pack>
                 ${work}/plot-rev.h5 ${FEMDEM_PLOT_TEST_GRAIN_COUNTS})
set_tests_properties(plot.pack PROPERTIES FIXTURES_SETUP plot_rev LABELS plot TIMEOUT 600)

add_test(NAME plot.run
         COMMAND $<TARGET_FILE:dem-run> --rev ${work}/plot-rev.h5 --path biaxial --strain 0.02
                 --output-every 0.001 --csv ${work}/plot-run.csv --out ${work}/plot-final.h5)
set_tests_properties(plot.run PROPERTIES FIXTURES_REQUIRED plot_rev FIXTURES_SETUP plot_run
                     LABELS plot TIMEOUT 600)

femdem_expect_test(NAME plot.draw_reference EXPECT "PASS"
         COMMAND ${check} draw --tool ${draw} --rev ${work}/plot-rev.h5
                 --out ${work}/plot-forces-reference.png
                 --segments ${work}/plot-forces-reference.csv)
set_tests_properties(plot.draw_reference PROPERTIES FIXTURES_REQUIRED plot_rev LABELS plot)

femdem_expect_test(NAME plot.draw_final EXPECT "PASS"
         COMMAND ${check} draw --tool ${draw} --rev ${work}/plot-final.h5
                 --out ${work}/plot-forces-final.png --segments ${work}/plot-forces-final.csv)
set_tests_properties(plot.draw_final PROPERTIES FIXTURES_REQUIRED "plot_rev;plot_run"
                     LABELS plot)

femdem_expect_test(NAME plot.biaxial EXPECT "PASS"
         COMMAND ${check} biaxial --tool ${biaxial} --csv ${work}/plot-run.csv
                 --csv ${work}/plot-run.csv --out ${work}/plot-fig3.png
                 --micro ${work}/plot-micro.png)
set_tests_properties(plot.biaxial PROPERTIES FIXTURES_REQUIRED "plot_rev;plot_run" LABELS plot)

foreach(tool dem-draw rev-plot-biaxial)
  femdem_expect_test(NAME plot.usage.${tool} EXPECT "PASS"
           COMMAND ${check} usage --tool ${FEMDEM_PLOT_BIN_DIR}/${tool})
  set_tests_properties(plot.usage.${tool} PROPERTIES LABELS plot)
endforeach()

# The docs' figure script, end to end on a small REV (one seed, short run).
set(FEMDEM_PLOT_TEST_FIGURE_GRAINS 200 CACHE STRING "grains of the plot.make_rev_figures test")
add_test(NAME plot.make_rev_figures
         COMMAND ${CMAKE_COMMAND} -E env N_GRAINS=${FEMDEM_PLOT_TEST_FIGURE_GRAINS} SEEDS=1
                 STRAIN=0.01
                 WORK_DIR=${work}/make-rev-figures-work
                 ${FEMDEM_PLOT_BIN_DIR}/make-rev-figures ${CMAKE_BINARY_DIR}
                 ${work}/make-rev-figures)
set_tests_properties(plot.make_rev_figures PROPERTIES FIXTURES_SETUP plot_figures LABELS plot
                     TIMEOUT 600)
femdem_expect_test(NAME plot.make_rev_figures_check EXPECT "PASS"
         COMMAND ${check} png ${work}/make-rev-figures/rev-fig2-reference.png
                 ${work}/make-rev-figures/rev-fig2-final.png
                 ${work}/make-rev-figures/rev-fig3.png ${work}/make-rev-figures/rev-micro.png)
set_tests_properties(plot.make_rev_figures_check PROPERTIES FIXTURES_REQUIRED plot_figures
                     LABELS plot)

# FEM plots (fem-plot-map, plot-newton) and the generic error-against-run-time plot
# (check_fem_plots.py). fem-plot-map reads ex2's homogeneous block (examples/).
set(check_fem ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fem_plots.py)
if(TARGET fem-run)
  add_test(NAME plot.fem_map_run COMMAND ex2_fem_run ${work}/ex2-map)
  set_tests_properties(plot.fem_map_run PROPERTIES FIXTURES_SETUP plot_ex2 LABELS plot)
  femdem_expect_test(NAME plot.fem_map EXPECT "PASS"
           COMMAND ${check_fem} map --tool ${FEMDEM_PLOT_BIN_DIR}/fem-plot-map
                   --results ${work}/ex2-map/results.h5 --out ${work}/fem-map.png)
  set_tests_properties(plot.fem_map PROPERTIES FIXTURES_REQUIRED plot_ex2 LABELS plot)
  femdem_expect_test(NAME plot.newton EXPECT "PASS"
           COMMAND ${check_fem} newton --tool ${FEMDEM_PLOT_BIN_DIR}/plot-newton
                   --fem-run $<TARGET_FILE:fem-run>
                   --scene ${PROJECT_SOURCE_DIR}/examples/fem/block_compression.yaml
                   --work ${work}/newton)
  set_tests_properties(plot.newton PROPERTIES LABELS plot)
endif()
femdem_expect_test(NAME plot.error_time EXPECT "PASS"
         COMMAND ${check_fem} error --tool ${FEMDEM_PLOT_BIN_DIR}/plot-error-time
                 --work ${work}/error-time)
set_tests_properties(plot.error_time PROPERTIES LABELS plot)
foreach(tool fem-plot-map plot-newton plot-error-time)
  femdem_expect_test(NAME plot.usage.${tool} EXPECT "PASS"
           COMMAND ${check} usage --tool ${FEMDEM_PLOT_BIN_DIR}/${tool})
  set_tests_properties(plot.usage.${tool} PROPERTIES LABELS plot)
endforeach()
