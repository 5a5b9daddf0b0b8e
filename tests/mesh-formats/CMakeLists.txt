# MSH formats (libfem/src/mesh_gmsh.cpp): one mesh exported by the gmsh binary as ASCII and
# binary 4.1, ASCII 4.0, ASCII and binary 2.2 gives fem-run the results of the .geo meshed
# directly; MSH 1 and unknown versions are refused (check_mesh_formats.py). Needs the gmsh
# binary and a Python with numpy and h5py (FEMDEM_PLOT_PYTHON, as the plot tests).
find_program(FEMDEM_GMSH_EXECUTABLE gmsh)
if(NOT FEMDEM_GMSH_EXECUTABLE OR NOT FEMDEM_PLOT_PYTHON_OK OR NOT TARGET fem-run)
  message(STATUS "femdem mesh-formats test skipped (no gmsh binary, no Python with h5py, or "
                 "no fem-run)")
  return()
endif()
add_test(NAME mesh-formats.same-results
         COMMAND ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_mesh_formats.py
                 --gmsh ${FEMDEM_GMSH_EXECUTABLE} --fem-run $<TARGET_FILE:fem-run>
                 --work ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(mesh-formats.same-results PROPERTIES LABELS unit TIMEOUT 300)
