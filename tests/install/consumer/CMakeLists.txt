# An outside project that uses the installed femdem package (tests/install/CMakeLists.txt builds
# it against a temporary install prefix). Nothing here refers to femdem's source tree.
cmake_minimum_required(VERSION 3.20)
project(femdem_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(femdem 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE femdem::couple femdem::fem femdem::dem)
