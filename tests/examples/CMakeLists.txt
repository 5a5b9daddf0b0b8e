# The numbered examples (examples/): each runs and checks its own physics (exit 1 and a FAIL line
# otherwise); the pass line is required too, so that a silent early exit cannot pass.
# (examples/ is added after tests/: the targets are resolved when ctest files are generated.)
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  return()
endif()
set(out ${CMAKE_CURRENT_BINARY_DIR})
# REJECT "FAIL": an example that prints a FAIL line fails even if it exits 0.
femdem_expect_test(NAME examples.ex1_rev_study EXPECT "ex1: all checks passed" REJECT "FAIL"
                   COMMAND $<TARGET_FILE:ex1_rev_study> 100 0.02)
femdem_expect_test(NAME examples.ex2_fem_run EXPECT "ex2: all checks passed" REJECT "FAIL"
                   COMMAND $<TARGET_FILE:ex2_fem_run> ${out}/ex2-out)
femdem_expect_test(NAME examples.ex3_custom_law EXPECT "ex3: all checks passed" REJECT "FAIL"
                   COMMAND $<TARGET_FILE:ex3_custom_law>)
femdem_expect_test(NAME examples.ex4_two_scale EXPECT "ex4: all checks passed" REJECT "FAIL"
                   COMMAND $<TARGET_FILE:ex4_two_scale> 2)
set_tests_properties(examples.ex1_rev_study examples.ex2_fem_run examples.ex3_custom_law
                     PROPERTIES LABELS unit TIMEOUT 300)
set_tests_properties(examples.ex4_two_scale PROPERTIES LABELS physics TIMEOUT 600)
# ex2's ParaView output: results.xdmf references resolve into results.h5 (h5py).
if(FEMDEM_PLOT_PYTHON_OK)
  femdem_expect_test(NAME examples.ex2_xdmf EXPECT "PASS"
           COMMAND ${FEMDEM_PLOT_PYTHON} ${PROJECT_SOURCE_DIR}/tests/paraview/check_xdmf.py
                   ${out}/ex2-out/results.xdmf)
  set_tests_properties(examples.ex2_xdmf PROPERTIES DEPENDS examples.ex2_fem_run LABELS unit)
endif()
