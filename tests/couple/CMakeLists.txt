add_executable(test_couple test_rev_material.cpp)
target_link_libraries(test_couple PRIVATE femdem::couple femdem_catch_main)
add_test(NAME couple.rev_material COMMAND test_couple)
set_tests_properties(couple.rev_material PROPERTIES TIMEOUT 600)

# The driver: help, a refused scene (the file and the key named), a tiny end-to-end run.
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME couple.femdem_help COMMAND femdem run --help)
set_tests_properties(couple.femdem_help PROPERTIES PASS_REGULAR_EXPRESSION "--scene")
add_test(NAME couple.femdem_bad_scene COMMAND femdem run --scene ${data}/bad_key.yaml --out couple-bad)
set_tests_properties(couple.femdem_bad_scene PROPERTIES WILL_FAIL TRUE)
add_test(NAME couple.femdem_bad_scene_message COMMAND femdem run --scene ${data}/bad_key.yaml --out couple-bad)
set_tests_properties(couple.femdem_bad_scene_message PROPERTIES
  PASS_REGULAR_EXPRESSION "bad_key.yaml: key 'geometry.depth': unknown key")
add_test(NAME couple.femdem_tiny_run COMMAND femdem run --scene ${data}/tiny.yaml --out couple-tiny)
set_tests_properties(couple.femdem_tiny_run PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "increments=[1-9]")
