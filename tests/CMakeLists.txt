# Catch2 2.13 (Debian) provides the header and Catch.cmake; each folder adds its own executables.
find_package(Catch2 2 REQUIRED)
include(Catch)
add_library(femdem_catch_main STATIC ${CMAKE_CURRENT_SOURCE_DIR}/catch_main.cpp)
target_link_libraries(femdem_catch_main PUBLIC Catch2::Catch2)

# A test whose command must exit with EXIT (default 0) and whose output must match every EXPECT
# pattern (tests/expect_run.py). Used instead of CTest's pass-regex property, which makes CTest
# ignore the exit status.
#   femdem_expect_test(NAME n [EXIT status] [EXPECT regex...] [REJECT regex...] COMMAND cmd...)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
function(femdem_expect_test)
  # PARSE_ARGV keeps the ';' inside an argument (sh -c "a; b"), which ${ARGN} would split.
  cmake_parse_arguments(PARSE_ARGV 0 E "" "NAME;EXIT;WORKING_DIRECTORY" "EXPECT;REJECT;COMMAND")
  if(NOT DEFINED E_EXIT)
    set(E_EXIT 0)
  endif()
  set(checks --exit ${E_EXIT})
  # --expect=PATTERN: a pattern that starts with '-' (such as "--scene") is not an option.
  foreach(p ${E_EXPECT})
    list(APPEND checks --expect=${p})
  endforeach()
  foreach(p ${E_REJECT})
    list(APPEND checks --reject=${p})
  endforeach()
  if(NOT DEFINED E_WORKING_DIRECTORY)
    set(E_WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endif()
  add_test(NAME ${E_NAME} COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/expect_run.py
           ${checks} -- ${E_COMMAND} WORKING_DIRECTORY ${E_WORKING_DIRECTORY})
endfunction()

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
