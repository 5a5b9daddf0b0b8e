# Quick variants of the workflows, run on the tools of this build; outputs stay in the build dir.
find_program(FEMDEM_MAKE make REQUIRED)
femdem_expect_test(NAME workflow/rev-study-quick EXPECT "Error against run time"
  COMMAND ${FEMDEM_MAKE} -C ${PROJECT_SOURCE_DIR}/workflows/rev-study quick
          BUILD=${CMAKE_BINARY_DIR} OUT_QUICK=${CMAKE_BINARY_DIR}/workflow-out/rev-study-quick)
set_tests_properties(workflow/rev-study-quick PROPERTIES LABELS "workflow" TIMEOUT 600)
# The quick FEM x DEM biaxial case (2 x 4 Q8, 80-grain REVs, 5 %): ~70 s on 2 cores, always
# rerun (make -B: a second ctest must not pass on the outputs of the first). It writes
# workflows/paper-biaxial/out-quick/ (git-ignored), as `make -C workflows/paper-biaxial quick`.
femdem_expect_test(NAME workflow/paper-biaxial-quick EXPECT "FEMxDEM peak q/s2"
  COMMAND ${FEMDEM_MAKE} -B -C ${PROJECT_SOURCE_DIR}/workflows/paper-biaxial quick
          BUILD=${CMAKE_BINARY_DIR} THREADS=2)
set_tests_properties(workflow/paper-biaxial-quick PROPERTIES LABELS "workflow" TIMEOUT 1200
  RUN_SERIAL TRUE)
