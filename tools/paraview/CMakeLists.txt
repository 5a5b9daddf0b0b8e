add_executable(rev-paraview rev_paraview.cpp)
target_include_directories(rev-paraview PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(rev-paraview PRIVATE femdem::dem femdem_hdf5)
