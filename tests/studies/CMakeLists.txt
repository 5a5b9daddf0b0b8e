# Error against run time (issue 6): the driver's error measures on curves with known answers,
# the quick study table (workflows/studies) on the tools of this build, and a check of what it
# leaves (columns, finite errors, zero error at the reference, the plot, the D sweep run).
find_program(FEMDEM_MAKE make REQUIRED)
find_program(FEMDEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME studies/error-metrics
  COMMAND ${FEMDEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_error_metrics.py)
set_tests_properties(studies/error-metrics PROPERTIES LABELS "unit")

set(studies_quick_out ${CMAKE_BINARY_DIR}/workflow-out/studies-quick)
femdem_expect_test(NAME workflow/studies-quick EXPECT "studies: [0-9]+ rows"
  COMMAND ${FEMDEM_MAKE} -C ${PROJECT_SOURCE_DIR}/workflows/studies quick
          BUILD=${CMAKE_BINARY_DIR} OUT_QUICK=${studies_quick_out})
set_tests_properties(workflow/studies-quick PROPERTIES LABELS "workflow" TIMEOUT 900
  RUN_SERIAL TRUE FIXTURES_SETUP studies_quick)
add_test(NAME workflow/studies-quick-outputs
  COMMAND ${FEMDEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_error_metrics.py --check ${studies_quick_out})
set_tests_properties(workflow/studies-quick-outputs PROPERTIES LABELS "workflow"
  FIXTURES_REQUIRED studies_quick)
