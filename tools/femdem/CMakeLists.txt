add_executable(femdem femdem.cpp)
target_include_directories(femdem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(femdem PRIVATE femdem::couple)
# The REV tool of the file-based co-simulation (docs/cosim.md).
add_executable(femdem-rev femdem_rev.cpp)
target_include_directories(femdem-rev PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(femdem-rev PRIVATE femdem::couple)
