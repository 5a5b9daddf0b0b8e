add_executable(fem-run fem_run.cpp)
target_link_libraries(fem-run PRIVATE femdem::fem)
