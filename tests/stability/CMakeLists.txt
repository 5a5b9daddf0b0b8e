# Stability on stiff and extreme cases (issue 6): unit tests that pin each libdem fix, and the
# quick stability suite (workflows/stability) run on the tools of this build.
add_executable(stability-tests test_servo_stability.cpp test_extreme_refusals.cpp)
target_link_libraries(stability-tests PRIVATE femdem::dem femdem_catch_main)
target_compile_definitions(stability-tests PRIVATE
  DEM_PACK_EXE="$<TARGET_FILE:dem-pack>" DEM_RUN_EXE="$<TARGET_FILE:dem-run>"
  STABILITY_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(stability-tests dem-pack dem-run)
catch_discover_tests(stability-tests TEST_PREFIX "stability/" PROPERTIES LABELS "unit")

find_program(FEMDEM_MAKE make REQUIRED)
femdem_expect_test(NAME workflow/stability-quick EXPECT "cases completed or refused as expected"
  COMMAND ${FEMDEM_MAKE} -C ${PROJECT_SOURCE_DIR}/workflows/stability quick
          BUILD=${CMAKE_BINARY_DIR} OUT_QUICK=${CMAKE_BINARY_DIR}/workflow-out/stability-quick)
set_tests_properties(workflow/stability-quick PROPERTIES LABELS "workflow" TIMEOUT 900
  RUN_SERIAL TRUE)
