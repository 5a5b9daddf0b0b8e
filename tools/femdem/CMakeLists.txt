add_executable(femdem femdem.cpp)
target_include_directories(femdem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(femdem PRIVATE femdem::couple)
