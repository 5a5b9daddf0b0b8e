# libcouple: the scale transition F -> REV -> (sigma, P, A), one DEM REV per Gauss point.
# Every source under src/ belongs to the library (one concept per file; no list to merge).
file(GLOB femdem_couple_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(femdem_couple ${femdem_couple_sources})
add_library(femdem::couple ALIAS femdem_couple)
target_include_directories(femdem_couple PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(femdem_couple PUBLIC femdem::dem femdem::fem Threads::Threads
                                    PRIVATE yaml-cpp femdem_hdf5)
target_compile_options(femdem_couple PRIVATE -fno-math-errno)
