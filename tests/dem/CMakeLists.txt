# libdem tests. Unit and physics tests use Catch2; the internal headers of libdem/src are on the
# include path so that the contact law is tested as the very code the contact loop inlines.
set(dem_unit_tests
  test_contact_law.cpp
  test_periodic_cell.cpp
  test_objectivity.cpp
  test_state_io.cpp
  test_rev_config.cpp
  test_contact_kernels.cpp
  test_static_equilibrium.cpp
)
add_executable(dem-unit-tests ${dem_unit_tests})
target_include_directories(dem-unit-tests PRIVATE ${PROJECT_SOURCE_DIR}/libdem/src)
target_link_libraries(dem-unit-tests PRIVATE femdem::dem femdem_catch_main)
# Its reference loops must round as the library's (no FMA even in a FEMDEM_NATIVE build).
set_source_files_properties(test_contact_kernels.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
catch_discover_tests(dem-unit-tests TEST_PREFIX "dem/" PROPERTIES LABELS "unit")

add_executable(dem-physics-tests test_rev_biaxial.cpp)
target_link_libraries(dem-physics-tests PRIVATE femdem::dem femdem_catch_main)
# One process for the whole file: its cases share the prepared REVs.
add_test(NAME dem/physics COMMAND dem-physics-tests --durations yes)
set_tests_properties(dem/physics PROPERTIES LABELS "physics" TIMEOUT 1200)
