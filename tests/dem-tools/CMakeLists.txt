# Tests of the dem tools (dem-export); they never need LAMMPS.
add_executable(test_dem_tools test_dem_export.cpp)
target_link_libraries(test_dem_tools PRIVATE femdem::dem femdem_catch_main)
target_compile_definitions(test_dem_tools PRIVATE
  DEM_EXPORT_EXE="$<TARGET_FILE:dem-export>"
  DEM_TOOLS_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_dem_tools dem-export)
add_test(NAME dem-tools.export COMMAND test_dem_tools)

# dem-bench smoke test: runs, prints every key, exits 0; usage errors exit 2. (No timing checked.)
if(TARGET dem-bench AND TARGET dem-pack)
  add_test(NAME dem-tools.bench-smoke
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.sh $<TARGET_FILE:dem-pack>
            $<TARGET_FILE:dem-bench> ${CMAKE_CURRENT_BINARY_DIR})
endif()
