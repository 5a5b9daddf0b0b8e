# Table-driven malformed-input test (docs/bad-input.md): every format the tools read, fed
# malformed, must give exit 1 or 2 with a message naming the file (and the key), never a crash,
# a hang, a NaN result or an overwritten output. Labelled unit so that it runs in the sanitizer
# build too; the tools are those of the build the test is registered from.
set(_bad_input_tools dem-pack dem-run dem-export fem-run femdem femdem-rev rev-paraview)
foreach(tool ${_bad_input_tools})
  if(NOT TARGET ${tool})
    return()
  endif()
endforeach()
# The driver needs h5py and numpy (to write the malformed HDF5 files).
set(_bad_input_python ${FEMDEM_PLOT_PYTHON})
if(NOT _bad_input_python)
  set(_bad_input_python /usr/bin/python3)
endif()
execute_process(COMMAND ${_bad_input_python} -c "import h5py, numpy"
                RESULT_VARIABLE _bad_input_python_status OUTPUT_QUIET ERROR_QUIET)
if(NOT _bad_input_python_status EQUAL 0)
  message(STATUS "bad-input test skipped: ${_bad_input_python} lacks h5py/numpy")
  return()
endif()
# fem-plot-map (the reader of FEM results files) needs matplotlib as well.
set(_bad_input_plot "")
if(FEMDEM_PLOT_PYTHON_OK)
  set(_bad_input_plot --with-plot)
endif()
femdem_expect_test(NAME bad-input.all_formats EXPECT " cases, 0 failed"
         COMMAND ${_bad_input_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_input.py
                 --bin $<TARGET_FILE_DIR:dem-pack> --work ${CMAKE_CURRENT_BINARY_DIR}/work
                 --timeout 30 ${_bad_input_plot})
set_tests_properties(bad-input.all_formats PROPERTIES LABELS unit TIMEOUT 600)
