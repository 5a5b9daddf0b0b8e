# The numbered examples (examples/): each runs and checks its own physics (exit 1 and a FAIL line
# otherwise); the pass line is required too, so that a silent early exit cannot pass.
# (examples/ is added after tests/: the targets are resolved when ctest files are generated.)
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  return()
endif()
set(out ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME examples.ex1_rev_study COMMAND ex1_rev_study 100 0.02)
add_test(NAME examples.ex2_fem_run COMMAND ex2_fem_run ${out}/ex2-out)
add_test(NAME examples.ex3_custom_law COMMAND ex3_custom_law)
add_test(NAME examples.ex4_two_scale COMMAND ex4_two_scale 2)
set_tests_properties(examples.ex1_rev_study PROPERTIES PASS_REGULAR_EXPRESSION "ex1: all checks passed"
                     FAIL_REGULAR_EXPRESSION "FAIL" LABELS unit TIMEOUT 300)
set_tests_properties(examples.ex2_fem_run PROPERTIES PASS_REGULAR_EXPRESSION "ex2: all checks passed"
                     FAIL_REGULAR_EXPRESSION "FAIL" LABELS unit TIMEOUT 300)
set_tests_properties(examples.ex3_custom_law PROPERTIES PASS_REGULAR_EXPRESSION "ex3: all checks passed"
                     FAIL_REGULAR_EXPRESSION "FAIL" LABELS unit TIMEOUT 300)
set_tests_properties(examples.ex4_two_scale PROPERTIES PASS_REGULAR_EXPRESSION "ex4: all checks passed"
                     FAIL_REGULAR_EXPRESSION "FAIL" LABELS physics TIMEOUT 600)
# ex2's ParaView output: results.xdmf references resolve into results.h5 (h5py).
if(FEMDEM_PLOT_PYTHON_OK)
  add_test(NAME examples.ex2_xdmf
           COMMAND ${FEMDEM_PLOT_PYTHON} ${PROJECT_SOURCE_DIR}/tests/paraview/check_xdmf.py
                   ${out}/ex2-out/results.xdmf)
  set_tests_properties(examples.ex2_xdmf PROPERTIES DEPENDS examples.ex2_fem_run LABELS unit
                       PASS_REGULAR_EXPRESSION "PASS")
endif()
