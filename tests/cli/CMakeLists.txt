# The tools' shared command line: progress display (Catch2), --quiet / --log-level on every
# long-running tool, and the default scene of `femdem run`.
add_executable(test_progress test_progress.cpp)
target_include_directories(test_progress PRIVATE ${PROJECT_SOURCE_DIR}/tools/common)
target_link_libraries(test_progress PRIVATE femdem_catch_main)
add_test(NAME cli.progress COMMAND test_progress)
set_tests_properties(cli.progress PROPERTIES LABELS unit)

# A bad --log-level is a usage error (exit 2) that names the accepted levels.
foreach(tool fem-run dem-run rev-paraview)
  if(TARGET ${tool})
    femdem_expect_test(NAME cli.log_level.${tool} EXIT 2 EXPECT "error, warn, info, debug"
                       COMMAND $<TARGET_FILE:${tool}> --log-level loud)
    set_tests_properties(cli.log_level.${tool} PROPERTIES LABELS unit)
  endif()
endforeach()
if(TARGET femdem)
  femdem_expect_test(NAME cli.log_level.femdem EXIT 2 EXPECT "error, warn, info, debug"
                     COMMAND $<TARGET_FILE:femdem> run --log-level loud)
  set_tests_properties(cli.log_level.femdem PROPERTIES LABELS unit)
  # The embedded default scene is the quick paper case, byte for byte (diff exits 1 otherwise).
  femdem_expect_test(NAME cli.femdem_default_scene EXPECT "^same$"
    COMMAND sh -c "$<TARGET_FILE:femdem> run --print-default-scene | diff - \
${PROJECT_SOURCE_DIR}/workflows/paper-biaxial/quick.yaml && echo same")
  set_tests_properties(cli.femdem_default_scene PROPERTIES LABELS unit)
  # Without --scene, `femdem run` starts that scene, stopped after 8 s by timeout (exit 124: it
  # was still running; the full run is the workflow/paper-biaxial-quick test).
  femdem_expect_test(NAME cli.femdem_no_scene EXIT 124
    EXPECT "running the embedded default scene[\\s\\S]*REV: prepared 80 grains"
    COMMAND sh -c "rm -rf ${CMAKE_CURRENT_BINARY_DIR}/default-run && exec timeout 8 \
$<TARGET_FILE:femdem> run --out ${CMAKE_CURRENT_BINARY_DIR}/default-run --threads 1 --log-level info")
  set_tests_properties(cli.femdem_no_scene PROPERTIES LABELS unit TIMEOUT 60)
endif()
# fem-run --quiet prints nothing on success; the default prints an increment line per increment
# with the time left.
if(TARGET fem-run)
  set(block ${PROJECT_SOURCE_DIR}/examples/fem/block_compression.yaml)
  femdem_expect_test(NAME cli.fem_run_quiet REJECT "[\\s\\S]"
    COMMAND $<TARGET_FILE:fem-run> --scene ${block} --out ${CMAKE_CURRENT_BINARY_DIR}/q --overwrite --quiet)
  set_tests_properties(cli.fem_run_quiet PROPERTIES LABELS unit)
  femdem_expect_test(NAME cli.fem_run_progress
    EXPECT "fem-run: increment 1  t = 0.2  iterations [0-9]+  \\(elapsed [0-9]+s, left ~[0-9]+s\\)"
    COMMAND sh -c "$<TARGET_FILE:fem-run> --scene ${block} --out ${CMAKE_CURRENT_BINARY_DIR}/p --overwrite 2>&1 >/dev/null")
  set_tests_properties(cli.fem_run_progress PROPERTIES LABELS unit)
endif()
