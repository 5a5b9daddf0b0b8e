# Full disk and damaged checkpoints (docs/robustness.md): every tool that writes, on a disk that
# fills up (a small tmpfs where the test may mount one, else a file size limit with SIGXFSZ
# ignored), exits 1 naming the file and the cause, keeps the previous files byte-identical and
# leaves no temporary file; femdem run --resume falls back to the previous checkpoint when the
# latest is truncated. About 6 s. Python's standard library only.
foreach(tool dem-pack dem-run fem-run femdem)
  if(NOT TARGET ${tool})
    return()
  endif()
endforeach()
femdem_expect_test(NAME faults.disk_full_and_damaged_checkpoints
  EXPECT "^PASS" REJECT "^FAIL"
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_faults.py
          --bin $<TARGET_FILE_DIR:femdem> --data ${PROJECT_SOURCE_DIR}/tests/couple/data
          --work ${CMAKE_CURRENT_BINARY_DIR}/work)
# The same under a file size limit only (where the first uses a tmpfs, this covers the other way).
femdem_expect_test(NAME faults.file_size_limit
  EXPECT "^PASS" REJECT "^FAIL"
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_faults.py --mode ulimit
          --bin $<TARGET_FILE_DIR:femdem> --data ${PROJECT_SOURCE_DIR}/tests/couple/data
          --work ${CMAKE_CURRENT_BINARY_DIR}/work-ulimit)
set_tests_properties(faults.disk_full_and_damaged_checkpoints faults.file_size_limit
                     PROPERTIES LABELS "faults;unit" TIMEOUT 300)

# The helpers themselves (libdem's and libfem's checked writes, the CSV appender, the in-memory
# HDF5 file) under a file size limit set in the test process.
add_executable(test_checked_writes test_checked_writes.cpp)
target_link_libraries(test_checked_writes PRIVATE femdem::fem femdem::dem femdem_catch_main)
add_test(NAME faults.checked_writes COMMAND test_checked_writes)
set_tests_properties(faults.checked_writes PROPERTIES LABELS "faults;unit")
