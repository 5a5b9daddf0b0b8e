# Tolerances without units and strict input (docs/couple.md, docs/fem-scene.md, docs/rev-config.md).
set(units_work ${CMAKE_CURRENT_BINARY_DIR})

# The same femdem scene at sigma2 = 1, 1e-8, 1e-6, 1e6 (tiny.yaml: one Q8, 60-grain REVs, about
# 0.1 s a run): the same q/sigma2 and Newton iterations. 1e-8 is where the former absolute force
# tolerance (1e-9) converged in 0 iterations to a wrong q/sigma2.
femdem_expect_test(NAME units.femdem_sigma2_scaling EXPECT "^PASS$"
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scale_invariance.py femdem
          $<TARGET_FILE:femdem> ${PROJECT_SOURCE_DIR}/tests/couple/data/tiny.yaml
          ${units_work}/femdem-sigma2 1 1e-8 1e-6 1e6)
# A fem-run scene with its Young's modulus and pressures x 1e-6 and x 1e6 (the neo-Hookean
# block, 5 increments): the same iterations and displacements, forces scaled.
femdem_expect_test(NAME units.fem_run_stress_scaling EXPECT "^PASS$"
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scale_invariance.py fem-run
          $<TARGET_FILE:fem-run> ${PROJECT_SOURCE_DIR}/examples/fem/block_compression.yaml
          ${units_work}/fem-run-stress 1 1e-6 1e6)
set_tests_properties(units.femdem_sigma2_scaling units.fem_run_stress_scaling PROPERTIES
  TIMEOUT 120 LABELS units)

# Each refusal: exit 1, the file, line and key named, nothing written (refusals.py CASES).
foreach(case rev_config_duplicate rev_config_duplicate_nested rev_config_two_documents
             rev_config_p_star rev_config_no_document f_path_duplicate f_path_two_documents
             fem_scene_no_document fem_scene_duplicate
             fem_scene_duplicate_in_list fem_scene_two_documents fem_scene_young
             femdem_duplicate femdem_duplicate_rev_config femdem_two_documents
             femdem_sigma2_large femdem_sigma2_small femdem_p_star femdem_rev_config_p_star)
  femdem_expect_test(NAME units.refuse.${case} EXPECT "^PASS ${case}:"
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/refusals.py
            $<TARGET_FILE_DIR:femdem> ${PROJECT_SOURCE_DIR} ${units_work}/refusals ${case})
  set_tests_properties(units.refuse.${case} PROPERTIES TIMEOUT 60 LABELS units)
endforeach()
