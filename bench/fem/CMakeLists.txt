add_executable(fem-bench fem_bench.cpp)
target_link_libraries(fem-bench PRIVATE femdem::fem)
