# dem-bench: time the DEM step of one REV on one core (docs/benchmarks.md).
add_executable(dem-bench dem_bench.cpp)
target_include_directories(dem-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../tools/common)
target_link_libraries(dem-bench PRIVATE femdem::dem)
# static-bench: the quasi-static REV against damped dynamics to the same equilibrium.
add_executable(static-bench static_bench.cpp)
target_link_libraries(static-bench PRIVATE femdem::dem)
