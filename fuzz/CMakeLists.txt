# Fuzz targets of every file reader (docs/robustness.md). Built only with -DFEMDEM_FUZZ=ON and
# clang (libFuzzer): `make test-fuzz` configures build-fuzz that way, builds them and runs each
# for a bounded time from its committed corpus (fuzz/corpus/<target>/).
if(NOT FEMDEM_FUZZ)
  return()
endif()
set(targets fuzz_rev_config fuzz_couple_scene fuzz_fem_scene fuzz_gmsh_mesh fuzz_rev_h5
            fuzz_exchange_h5 fuzz_checkpoint_h5)
foreach(target ${targets})
  add_executable(${target} ${target}.cpp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_rev_config PRIVATE femdem::dem)
target_link_libraries(fuzz_couple_scene PRIVATE femdem::couple)
target_link_libraries(fuzz_fem_scene PRIVATE femdem::fem)
target_link_libraries(fuzz_gmsh_mesh PRIVATE femdem::fem)
target_link_libraries(fuzz_rev_h5 PRIVATE femdem::dem femdem_hdf5)
target_link_libraries(fuzz_exchange_h5 PRIVATE femdem::couple femdem_hdf5)
target_link_libraries(fuzz_checkpoint_h5 PRIVATE femdem::couple femdem_hdf5)
add_custom_target(fuzz_all DEPENDS ${targets})
