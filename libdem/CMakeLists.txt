# libdem: standalone periodic 2D DEM of cohesive-frictional disks (no libfem, no libcouple).
# Every source under src/ belongs to the library (one concept per file; no list to merge).
file(GLOB femdem_dem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(femdem_dem ${femdem_dem_sources})
add_library(femdem::dem ALIAS femdem_dem)
# The public headers use C++20 (std::span): exported, so a consumer needs no flag.
target_compile_features(femdem_dem PUBLIC cxx_std_20)
target_include_directories(femdem_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(femdem_dem PUBLIC Eigen3::Eigen PRIVATE femdem_hdf5 yaml-cpp)
set_target_properties(femdem_dem PROPERTIES POSITION_INDEPENDENT_CODE ON)
# sqrt without errno handling lets GCC emit a bare sqrtsd in the contact loop; results unchanged.
target_compile_options(femdem_dem PRIVATE -fno-math-errno)
# The two contact loops and the clones of the grain loops must round alike (contact_loop.hpp,
# grain_motion.cpp): no fused multiply-add in any, also under FEMDEM_NATIVE.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/contact_loop_avx512.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/contact_loop_scalar.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/grain_motion.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
