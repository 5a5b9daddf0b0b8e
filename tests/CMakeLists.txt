# Catch2 2.13 (Debian) provides the header and Catch.cmake; each folder adds its own executables.
find_package(Catch2 2 REQUIRED)
include(Catch)
add_library(femdem_catch_main STATIC ${CMAKE_CURRENT_SOURCE_DIR}/catch_main.cpp)
target_link_libraries(femdem_catch_main PUBLIC Catch2::Catch2)

file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
