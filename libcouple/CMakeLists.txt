# libcouple: the scale transition F -> REV -> (sigma, P, A), one DEM REV per Gauss point.
# Every source under src/ belongs to the library (one concept per file; no list to merge).
file(GLOB femdem_couple_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(femdem_couple ${femdem_couple_sources})
add_library(femdem::couple ALIAS femdem_couple)
# The public headers use C++20 (std::span): exported, so a consumer needs no flag.
target_compile_features(femdem_couple PUBLIC cxx_std_20)
target_include_directories(femdem_couple PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(femdem_couple PUBLIC femdem::dem femdem::fem Threads::Threads
                                    PRIVATE yaml-cpp femdem_hdf5)
target_compile_options(femdem_couple PRIVATE -fno-math-errno)

# MPI across machines (docs/cosim.md): a separate target, so that libcouple itself never needs
# MPI. Built when CMake finds MPI (OpenMPI from Debian: scripts/install-deps.sh).
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(femdem_couple_mpi mpi/mpi_exchange.cpp)
  add_library(femdem::couple_mpi ALIAS femdem_couple_mpi)
  target_link_libraries(femdem_couple_mpi PUBLIC femdem_couple MPI::MPI_CXX)
  target_compile_features(femdem_couple_mpi PUBLIC cxx_std_20)
  target_compile_definitions(femdem_couple_mpi PUBLIC FEMDEM_WITH_MPI=1)
else()
  message(STATUS "MPI not found: femdem run will not support mpirun")
endif()
