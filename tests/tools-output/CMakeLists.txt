# The tools never destroy earlier results, refuse bad command lines and resume sensibly
# (docs/tools.md, "Outputs"; docs/restart.md): one test per case of check_tools_output.py,
# seconds each.
if(NOT TARGET fem-run OR NOT TARGET femdem OR NOT TARGET dem-pack)
  return()
endif()
set(_script ${CMAKE_CURRENT_SOURCE_DIR}/check_tools_output.py)
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
foreach(case refuse lock bad_out integers resume_msgs)
  femdem_expect_test(NAME tools_output.${case} EXPECT "PASS: ${case}"
    COMMAND ${Python3_EXECUTABLE} ${_script} $<TARGET_FILE_DIR:fem-run> ${_work} ${case})
  set_tests_properties(tools_output.${case} PROPERTIES LABELS unit TIMEOUT 120)
endforeach()
# The kill-and-resume comparison reads results.h5 with h5py (the Python the plot tools use).
if(FEMDEM_PLOT_PYTHON_OK)
  femdem_expect_test(NAME tools_output.fem_resume EXPECT "PASS: fem_resume"
    COMMAND ${FEMDEM_PLOT_PYTHON} ${_script} $<TARGET_FILE_DIR:fem-run> ${_work} fem_resume)
  set_tests_properties(tools_output.fem_resume PROPERTIES LABELS unit TIMEOUT 120)
endif()
