# Bad inputs and outputs of the plotting tools (tools/plot): every case must exit 1 (2 for a
# usage error) with one line naming the file at fault, no traceback, and leave an existing output
# untouched (check_bad_inputs.py). The input files are made by the driver (no dem-pack needed).
if(NOT FEMDEM_PLOT_PYTHON_OK)
  message(STATUS "femdem plot-input tests skipped (no Python with numpy/matplotlib/h5py)")
  return()
endif()
set(driver ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_inputs.py
    --bin ${FEMDEM_PLOT_BIN_DIR} --work ${CMAKE_CURRENT_BINARY_DIR})
foreach(tool dem-draw rev-plot-biaxial fem-plot-map plot-newton plot-error-time)
  add_test(NAME plot-input.${tool} COMMAND ${driver} ${tool})
  set_tests_properties(plot-input.${tool} PROPERTIES LABELS plot TIMEOUT 300)
endforeach()
add_test(NAME plot-input.make-figures COMMAND ${driver} --build ${CMAKE_BINARY_DIR} make-figures)
set_tests_properties(plot-input.make-figures PROPERTIES LABELS plot TIMEOUT 60)
