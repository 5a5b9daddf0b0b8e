# An outside project that uses the installed femdem package (tests/install/CMakeLists.txt builds
# it against a temporary install prefix). Nothing here refers to femdem's source tree, and no
# C++ standard is set here: the imported targets must carry the C++20 they need.
cmake_minimum_required(VERSION 3.20)
project(femdem_consumer LANGUAGES CXX)
find_package(femdem 0.1 REQUIRED)
if(DEFINED CMAKE_CXX_STANDARD)
  message(FATAL_ERROR "consumer: CMAKE_CXX_STANDARD is set (${CMAKE_CXX_STANDARD}); this test "
                      "checks that femdem's targets carry C++20 themselves")
endif()

# One translation unit per installed public header (femdem/dem, fem, couple), each including
# only that header: every header compiles on its own with the flags the targets carry.
get_target_property(_includes femdem::dem INTERFACE_INCLUDE_DIRECTORIES)
set(header_units "")
foreach(dir ${_includes})
  file(GLOB_RECURSE _headers RELATIVE ${dir} ${dir}/femdem/dem/*.hpp ${dir}/femdem/fem/*.hpp
       ${dir}/femdem/couple/*.hpp)
  foreach(h ${_headers})
    # mpi_exchange.hpp needs MPI, which a consumer of femdem::couple does not link.
    if(h MATCHES "mpi_exchange")
      continue()
    endif()
    string(MAKE_C_IDENTIFIER ${h} unit)
    set(unit ${CMAKE_CURRENT_BINARY_DIR}/headers/${unit}.cpp)
    file(WRITE ${unit}.new "#include \"${h}\"\n")
    file(COPY_FILE ${unit}.new ${unit} ONLY_IF_DIFFERENT)
    list(APPEND header_units ${unit})
  endforeach()
endforeach()
list(LENGTH header_units n_headers)
if(n_headers LESS 20)
  message(FATAL_ERROR "consumer: only ${n_headers} public headers found under ${_includes}")
endif()
message(STATUS "consumer: compiling ${n_headers} public headers, no CMAKE_CXX_STANDARD")

add_executable(consumer main.cpp ${header_units})
target_link_libraries(consumer PRIVATE femdem::couple femdem::fem femdem::dem)
