# Verification tests of libfem. Each executable is one topic; ctest runs them in parallel.
set(fem_tests
  test_fem_patch
  test_fem_laws
  test_fem_newton
  test_fem_lame
  test_fem_cook
  test_fem_block
  test_fem_mesh
  test_fem_scene
  test_fem_softening
  test_fem_restart
  test_fem_divergence
  test_fem_path_following
)
foreach(t ${fem_tests})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
    add_executable(${t} ${t}.cpp)
    target_link_libraries(${t} PRIVATE femdem::fem femdem_catch_main)
    target_compile_definitions(${t} PRIVATE FEMDEM_FEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
    # Internal headers (anderson_accelerator.hpp) are tested directly.
    target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/libfem/src)
    add_test(NAME fem.${t} COMMAND ${t})
    set_tests_properties(fem.${t} PROPERTIES LABELS fem)
  endif()
endforeach()

# End-to-end: fem-run on the example scenes (writes under the build tree).
foreach(scene block_compression cook_membrane lame_cylinder)
  add_test(NAME fem.fem_run_${scene}
           COMMAND fem-run --scene ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/fem/${scene}.yaml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/fem_run_${scene} --overwrite --quiet)
  set_tests_properties(fem.fem_run_${scene} PROPERTIES LABELS fem)
endforeach()
# A refused scene: exit 1 (not a crash, which WILL_FAIL would pass) with the file and key named.
femdem_expect_test(NAME fem.fem_run_bad_scene EXIT 1 EXPECT "bad_scene\\.yaml: key 'materials'"
                   COMMAND $<TARGET_FILE:fem-run> --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_scene.yaml
                           --out ${CMAKE_CURRENT_BINARY_DIR}/fem_run_bad --quiet)
set_tests_properties(fem.fem_run_bad_scene PROPERTIES LABELS fem)
