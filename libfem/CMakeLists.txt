# libfem: gmsh-mesh plane-strain FEM. Depends on neither libdem nor libcouple.
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)

# Every source under src/ belongs to the library (one concept per file; no list to merge).
file(GLOB femdem_fem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(femdem_fem ${femdem_fem_sources})
add_library(femdem::fem ALIAS femdem_fem)
# The public headers use C++20 (std::span): exported, so a consumer needs no flag.
target_compile_features(femdem_fem PUBLIC cxx_std_20)
target_include_directories(femdem_fem PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                                      PRIVATE ${GMSH_INCLUDE_DIR} ${METIS_INCLUDE_DIR})
target_link_libraries(femdem_fem PUBLIC Eigen3::Eigen PRIVATE ${GMSH_LIBRARY} ${METIS_LIBRARY} yaml-cpp femdem_hdf5)
