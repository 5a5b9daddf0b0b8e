# libdem: standalone periodic 2D DEM of cohesive-frictional disks (no libfem, no libcouple).
# Every source under src/ belongs to the library (one concept per file; no list to merge).
file(GLOB femdem_dem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(femdem_dem ${femdem_dem_sources})
add_library(femdem::dem ALIAS femdem_dem)
target_include_directories(femdem_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(femdem_dem PUBLIC Eigen3::Eigen PRIVATE femdem_hdf5 yaml-cpp)
set_target_properties(femdem_dem PROPERTIES POSITION_INDEPENDENT_CODE ON)
# sqrt without errno handling lets GCC emit a bare sqrtsd in the contact loop; results unchanged.
target_compile_options(femdem_dem PRIVATE -fno-math-errno)
