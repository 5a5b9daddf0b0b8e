# Quick variants of the workflows, run on the tools of this build; outputs stay in the build dir.
# Each test runs the workflow and then a check of its physics on what it wrote (a script beside
# this file, with its ranges and the measured values they come from), in one command whose exit
# status the test checks (femdem_expect_test): a workflow that prints its line and then fails,
# or whose numbers leave their ranges, fails the test.
find_program(FEMDEM_MAKE make REQUIRED)
set(_workflows_python ${FEMDEM_PLOT_PYTHON})
if(NOT _workflows_python)
  set(_workflows_python /usr/bin/python3)
endif()
set(rev_study_out ${CMAKE_BINARY_DIR}/workflow-out/rev-study-quick)
femdem_expect_test(NAME workflow/rev-study-quick
  EXPECT "Error against run time" "^rev-study-quick: all checks passed$"
  COMMAND sh -c "${FEMDEM_MAKE} -C ${PROJECT_SOURCE_DIR}/workflows/rev-study quick \
BUILD=${CMAKE_BINARY_DIR} OUT_QUICK=${rev_study_out} && \
${_workflows_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_rev_study.py ${rev_study_out}")
set_tests_properties(workflow/rev-study-quick PROPERTIES LABELS "workflow" TIMEOUT 600)
# The quick FEM x DEM biaxial case (2 x 4 Q8, 80-grain REVs, 5 %): ~75 s on 2 cores, always
# rerun (make -B: a second ctest must not pass on the outputs of the first). It writes
# workflows/paper-biaxial/out-quick/ (git-ignored), as `make -C workflows/paper-biaxial quick`.
# check_paper_quick.py: a peak before 2 %, softening below 0.9 of it, the band through the
# weak element.
femdem_expect_test(NAME workflow/paper-biaxial-quick
  EXPECT "FEMxDEM peak q/s2" "^paper-biaxial-quick: all checks passed$"
  COMMAND sh -c "${FEMDEM_MAKE} -B -C ${PROJECT_SOURCE_DIR}/workflows/paper-biaxial quick \
BUILD=${CMAKE_BINARY_DIR} THREADS=2 && ${_workflows_python} \
${CMAKE_CURRENT_SOURCE_DIR}/check_paper_quick.py ${PROJECT_SOURCE_DIR}/workflows/paper-biaxial/out-quick")
set_tests_properties(workflow/paper-biaxial-quick PROPERTIES LABELS "workflow" TIMEOUT 1200
  RUN_SERIAL TRUE)
