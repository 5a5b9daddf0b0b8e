# Restart after a kill (issue 7, docs/restart.md): SIGKILL at random moments, kills inside a
# checkpoint write, SIGTERM, and the file-based workflow killed under make, each resumed to the
# uninterrupted run's numbers exactly (tests/restart/kill_resume.py).
# (h5py reads the outputs: the Python the plot tools use.)
if(NOT FEMDEM_PLOT_PYTHON_OK OR NOT TARGET femdem)
  return()
endif()
femdem_expect_test(NAME restart.kill_resume EXPECT "resumed to the uninterrupted run's numbers exactly"
  COMMAND ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.py
          $<TARGET_FILE_DIR:femdem> ${CMAKE_CURRENT_SOURCE_DIR}/data/kill.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/kill-resume)
# workflow: it runs femdem and make end to end (not in the sanitizer pass).
set_tests_properties(restart.kill_resume PROPERTIES TIMEOUT 900 LABELS "restart;workflow")

# A forced Newton divergence: the step cutting, the diagnosis and the checkpoint it leaves.
femdem_expect_test(NAME restart.divergence_diagnosis EXPECT "resumed with fixed settings"
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/diverge_resume.sh $<TARGET_FILE:femdem>
          ${CMAKE_CURRENT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/diverge)
set_tests_properties(restart.divergence_diagnosis PROPERTIES TIMEOUT 300 LABELS "restart;unit")
