# Install and export: `cmake --install build --prefix P` puts the public headers under
# P/include/femdem/, the static libraries and a CMake package under P/lib/, and the tools under
# P/bin/. An outside project then writes
#   find_package(femdem 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE femdem::couple)   # or femdem::dem, femdem::fem
# The libraries are static, so their private dependencies (HDF5, yaml-cpp, gmsh, METIS, Threads)
# are part of their link interface: femdemConfig.cmake finds the packages that ship a CMake
# config (Eigen3, yaml-cpp, Threads, HDF5), and the HDF5 wrapper target is exported with the
# libraries (as femdem::femdem_hdf5), holding the absolute HDF5 paths found at build time.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(FEMDEM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/femdem CACHE STRING
    "where femdemConfig.cmake is installed, relative to the prefix")

# The exported names are femdem::dem, femdem::fem, femdem::couple (the same as the in-tree
# aliases, so that a consumer's CMake reads the same either way).
set_target_properties(femdem_dem PROPERTIES EXPORT_NAME dem)
set_target_properties(femdem_fem PROPERTIES EXPORT_NAME fem)
set_target_properties(femdem_couple PROPERTIES EXPORT_NAME couple)

foreach(lib dem fem couple)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib${lib}/include/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
endforeach()

install(TARGETS femdem_dem femdem_fem femdem_couple femdem_hdf5
        EXPORT femdemTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT femdemTargets NAMESPACE femdem:: DESTINATION ${FEMDEM_INSTALL_CMAKEDIR})

# The command-line tools that exist in this build (a partial tree may lack some).
set(_femdem_tools dem-pack dem-run dem-export dem-bench fem-run fem-bench femdem rev-paraview)
# OPTIONAL: a tool that was not built (a build of selected targets, docs/getting-started.md) is
# skipped; the libraries and headers are always required.
foreach(tool ${_femdem_tools})
  if(TARGET ${tool})
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
  endif()
endforeach()

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/femdemConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/femdemConfig.cmake
                              INSTALL_DESTINATION ${FEMDEM_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/femdemConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/femdemConfig.cmake
              ${PROJECT_BINARY_DIR}/femdemConfigVersion.cmake
        DESTINATION ${FEMDEM_INSTALL_CMAKEDIR})
