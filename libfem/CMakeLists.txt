# libfem: gmsh-mesh plane-strain FEM. Depends on neither libdem nor libcouple.
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)

add_library(femdem_fem
  src/element.cpp
  src/mesh.cpp
  src/mesh_topology.cpp
  src/mesh_rectangle.cpp
  src/mesh_gmsh.cpp
  src/pointwise_material.cpp
  src/strain_measure_law.cpp
  src/elastic_laws.cpp
  src/drucker_prager_law.cpp
  src/follower_pressure.cpp
  src/element_kernel.cpp
  src/static_solver.cpp
  src/scene.cpp
  src/results_writer.cpp
)
add_library(femdem::fem ALIAS femdem_fem)
target_include_directories(femdem_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${GMSH_INCLUDE_DIR} ${METIS_INCLUDE_DIR})
target_link_libraries(femdem_fem PUBLIC Eigen3::Eigen PRIVATE ${GMSH_LIBRARY} ${METIS_LIBRARY} yaml-cpp femdem_hdf5)
