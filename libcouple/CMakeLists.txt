# libcouple: the scale transition F -> REV -> (sigma, P, A), one DEM REV per Gauss point.
add_library(femdem_couple
  src/rev_material.cpp
  src/elastic_tangent.cpp
  src/thread_pool.cpp
  src/couple_scene.cpp
  src/biaxial_driver.cpp
)
add_library(femdem::couple ALIAS femdem_couple)
target_include_directories(femdem_couple PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(femdem_couple PUBLIC femdem::dem femdem::fem Threads::Threads
                                    PRIVATE yaml-cpp femdem_hdf5)
target_compile_options(femdem_couple PRIVATE -fno-math-errno)
