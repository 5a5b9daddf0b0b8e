# Quick variants of the workflows, run on the tools of this build; outputs stay in the build dir.
find_program(FEMDEM_MAKE make REQUIRED)
add_test(NAME workflow/rev-study-quick
  COMMAND ${FEMDEM_MAKE} -C ${PROJECT_SOURCE_DIR}/workflows/rev-study quick
          BUILD=${CMAKE_BINARY_DIR} OUT_QUICK=${CMAKE_BINARY_DIR}/workflow-out/rev-study-quick)
set_tests_properties(workflow/rev-study-quick PROPERTIES LABELS "workflow" TIMEOUT 600
  PASS_REGULAR_EXPRESSION "Error against run time")
