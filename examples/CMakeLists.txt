# Numbered examples in the style of MFEM's: short complete programs using the libraries directly
# (each built into build/bin/ and run by tests/examples). examples/fem/ holds fem-run scenes.
foreach(example ex1_rev_study ex2_fem_run ex3_custom_law ex4_two_scale)
  add_executable(${example} ${example}.cpp)
endforeach()
target_link_libraries(ex1_rev_study PRIVATE femdem::dem)
target_link_libraries(ex2_fem_run PRIVATE femdem::fem)
target_link_libraries(ex3_custom_law PRIVATE femdem::fem)
target_link_libraries(ex4_two_scale PRIVATE femdem::couple)
