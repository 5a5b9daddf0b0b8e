# docs/getting-started.md followed from a fresh clone of this tree's committed HEAD, block by
# block (follow_page.py): configure, a build of the targets the page names, the REV, ParaView,
# FEM, FEM x DEM and install + consumer steps. Most of its time is the build (~4 min, 2 cores).
find_program(FEMDEM_GIT git)
if(NOT FEMDEM_GIT OR NOT EXISTS ${PROJECT_SOURCE_DIR}/.git OR NOT FEMDEM_PLOT_PYTHON_OK)
  message(STATUS "getting-started test skipped (needs git, a git checkout and the plot Python)")
  return()
endif()
femdem_expect_test(NAME getting-started EXPECT "[0-9]+ blocks run, [0-9]+ skipped" REJECT "FAIL:"
         COMMAND ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/follow_page.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(getting-started PROPERTIES LABELS workflow TIMEOUT 1200 RUN_SERIAL TRUE)
