cmake_minimum_required(VERSION 3.20)
# C is enabled because CMake's FindHDF5 needs it.
project(femdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# gnu++20 (extensions on) keeps GCC's default floating-point contraction; no -march=native in the
# default build so that the same binary gives the same numbers on every machine.
set(CMAKE_CXX_EXTENSIONS ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(FEMDEM_NATIVE "Opt-in: compile for this machine's CPU (-march=native); numbers may differ" OFF)
if(FEMDEM_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Fuzzing build (fuzz/, `make test-fuzz`): clang, every library instrumented for libFuzzer with
# AddressSanitizer and UndefinedBehaviorSanitizer.
option(FEMDEM_FUZZ "Build the fuzz targets of fuzz/ (needs clang)" OFF)
if(FEMDEM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# HDF5's imported target differs across CMake versions: wrap it once.
add_library(femdem_hdf5 INTERFACE)
target_include_directories(femdem_hdf5 INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(femdem_hdf5 INTERFACE ${HDF5_LIBRARIES})
target_compile_definitions(femdem_hdf5 INTERFACE ${HDF5_DEFINITIONS})

enable_testing()

foreach(part libdem libfem libcouple)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
foreach(part tools bench tests examples fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()

# `cmake --install build --prefix P` and find_package(femdem) (cmake/femdemInstall.cmake).
include(cmake/femdemInstall.cmake)
# The default scene of `femdem run` (workflows/paper-biaxial/quick.yaml, embedded).
include(cmake/femdemDefaultScene.cmake)
