# Error against run time (issue 6): the quick study table (workflows/studies) on the tools of this
# build. The driver exits non-zero if a run it needs cannot start; failed settings are rows.
find_program(FEMDEM_MAKE make REQUIRED)
add_test(NAME workflow/studies-quick
  COMMAND ${FEMDEM_MAKE} -C ${PROJECT_SOURCE_DIR}/workflows/studies quick
          BUILD=${CMAKE_BINARY_DIR} OUT_QUICK=${CMAKE_BINARY_DIR}/workflow-out/studies-quick)
set_tests_properties(workflow/studies-quick PROPERTIES LABELS "workflow" TIMEOUT 900
  RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "studies: [0-9]+ rows")
