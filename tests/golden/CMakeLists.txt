# Golden files (docs/golden.md): tables recomputed from the code and compared with the committed
# data/*.golden. golden-check runs under ctest; golden-regenerate rewrites the files (by hand,
# never under CI).
add_library(femdem_golden_tables STATIC golden_file.cpp contact_law_golden.cpp rev_golden.cpp)
# The contact law is checked as the very code the contact loop inlines (libdem/src).
target_include_directories(femdem_golden_tables PRIVATE ${PROJECT_SOURCE_DIR}/libdem/src
                           PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(femdem_golden_tables PUBLIC femdem::couple femdem::dem)

foreach(tool golden-check golden-regenerate)
  add_executable(${tool} golden_main.cpp)
  target_link_libraries(${tool} PRIVATE femdem_golden_tables)
  target_compile_definitions(${tool} PRIVATE FEMDEM_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                             FEMDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
target_compile_definitions(golden-regenerate PRIVATE FEMDEM_GOLDEN_REGENERATE)

foreach(table contact_law rev_homogenized)
  add_test(NAME golden.${table} COMMAND golden-check ${table})
  set_tests_properties(golden.${table} PROPERTIES LABELS golden TIMEOUT 120)
endforeach()
# The regeneration refuses under CI (exit 1, a message) and writes nothing.
femdem_expect_test(NAME golden.regenerate_refused_under_ci EXIT 1
                   EXPECT "refused: the environment variable CI is set"
                   COMMAND ${CMAKE_COMMAND} -E env CI=1 $<TARGET_FILE:golden-regenerate>)
set_tests_properties(golden.regenerate_refused_under_ci PROPERTIES LABELS golden)
