# CMake install and export (cmake/femdemInstall.cmake): install this build to a temporary prefix,
# then configure, build and run tests/install/consumer/ (an outside project that calls
# find_package(femdem)) against it. The install needs every target built (as `make test` does).
femdem_expect_test(NAME install.consumer EXPECT "consumer: PASS"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/install-test
                 ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER})
set_tests_properties(install.consumer PROPERTIES LABELS unit TIMEOUT 600)
