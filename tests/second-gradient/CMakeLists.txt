# The second-gradient regularization (docs/second-gradient.md): the mixed element of libcouple
# through libfem's ElementFormulation seam, its driver sg-run, and the quick variants of the
# mesh-dependency and regularization workflows.
add_executable(sg-run sg_run.cpp)
target_link_libraries(sg-run PRIVATE femdem::couple)

add_executable(test_second_gradient test_second_gradient_element.cpp test_second_gradient_bar.cpp)
target_link_libraries(test_second_gradient PRIVATE femdem::couple femdem_catch_main)
add_test(NAME second-gradient.element COMMAND test_second_gradient "[element]")
set_tests_properties(second-gradient.element PROPERTIES LABELS "unit")
add_test(NAME second-gradient.bar COMMAND test_second_gradient "[bar]")
set_tests_properties(second-gradient.bar PROPERTIES LABELS "physics" TIMEOUT 300)

set(sg_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
femdem_expect_test(NAME second-gradient.sg_run_help EXPECT "regularization"
  COMMAND $<TARGET_FILE:sg-run> --help)
set_tests_properties(second-gradient.sg_run_help PROPERTIES LABELS "unit")
# A scene with a bad D is refused, naming the file and the key.
femdem_expect_test(NAME second-gradient.bad_D EXIT 1
  EXPECT "bad_D\\.yaml: key 'regularization\\.D': expected a number > 0"
  COMMAND $<TARGET_FILE:sg-run> --scene ${sg_data}/bad_D.yaml --out sg-bad)
set_tests_properties(second-gradient.bad_D PROPERTIES LABELS "unit")
# fem-run refuses a regularized scene instead of running the classical model.
femdem_expect_test(NAME second-gradient.fem_run_refuses EXIT 1 EXPECT "is provided by libcouple"
  COMMAND $<TARGET_FILE:fem-run> --scene ${sg_data}/small_sg.yaml --out sg-fem-run-refused --quiet)
set_tests_properties(second-gradient.fem_run_refuses PROPERTIES LABELS "unit")
femdem_expect_test(NAME second-gradient.sg_run_small EXPECT "sg-run: wrote"
  COMMAND $<TARGET_FILE:sg-run> --scene ${sg_data}/small_sg.yaml --out sg-small)
set_tests_properties(second-gradient.sg_run_small PROPERTIES LABELS "unit")

find_program(FEMDEM_MAKE make REQUIRED)
set(sg_python ${FEMDEM_PLOT_PYTHON})
if(NOT sg_python)
  set(sg_python /usr/bin/python3)
endif()
# (One string: it goes into sh -c commands.)
set(sg_check "${sg_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_bands.py")
# The quick variants of workflows/mesh-dependency (classical) and workflows/regularization
# (second gradient): 4x8 and 8x16 Q8 each, ~25 s on 2 cores, always rerun (make -B). They
# write out-quick/ (git-ignored) in each workflow folder, as `make -C workflows/<name> quick`.
# check_bands.py quick: the classical band narrows with the mesh, the regularized one keeps its
# width, both inclined, the same peak, softening (its ranges and the measured values).
set(sg_md ${PROJECT_SOURCE_DIR}/workflows/mesh-dependency)
set(sg_reg ${PROJECT_SOURCE_DIR}/workflows/regularization)
femdem_expect_test(NAME workflow/second-gradient-quick EXPECT "^quick: all checks passed$"
  COMMAND sh -c "${FEMDEM_MAKE} -B -C ${sg_md} quick BUILD=${CMAKE_BINARY_DIR} && ${FEMDEM_MAKE} -B -C ${sg_reg} quick BUILD=${CMAKE_BINARY_DIR} && test -s ${sg_reg}/out-quick/band_width.png && ${sg_check} quick ${sg_md}/out-quick/bands.csv ${sg_reg}/out-quick/bands.csv")
set_tests_properties(workflow/second-gradient-quick PROPERTIES LABELS "workflow" TIMEOUT 600
  RUN_SERIAL TRUE)

# An unknown regularization type, and the scalar form without D, are refused with the expected form.
femdem_expect_test(NAME second-gradient.bad_type EXIT 1
  EXPECT "bad_type\\.yaml: key 'regularization\\.type': expected one of none second_gradient, got 'gradient'"
  COMMAND $<TARGET_FILE:sg-run> --scene ${sg_data}/bad_type.yaml --out sg-bad)
set_tests_properties(second-gradient.bad_type PROPERTIES LABELS "unit")
femdem_expect_test(NAME second-gradient.bad_scalar EXIT 1
  EXPECT "bad_scalar\\.yaml: key 'regularization': expected none or \\{type: second_gradient, D: a number > 0\\}, got 'second_gradient'"
  COMMAND $<TARGET_FILE:sg-run> --scene ${sg_data}/bad_scalar.yaml --out sg-bad)
set_tests_properties(second-gradient.bad_scalar PROPERTIES LABELS "unit")

# A test-sized variant of the FEMxDEM target of workflows/regularization (the full one takes
# ~12 min and is not a test): 2x4 and 4x8 Q8 with 40-grain REVs, D = 10 Pa m^2, to eps11 = 0.6 %
# in 3 nominal increments (~45 s on 2 shared cores). The pipeline (scene written by
# band_study.py run-femdem, femdem run, the report reading history.csv and fields/results.h5)
# and its numbers (check_bands.py femdem-smoke): the peak at 0.2 %, the softening that follows
# it, a concentrated strain field and its width.
set(sg_femdem_out ${CMAKE_BINARY_DIR}/workflow-out/sg-femdem-smoke)
femdem_expect_test(NAME workflow/second-gradient-femdem-smoke
  EXPECT "^femdem-smoke: all checks passed$"
  COMMAND sh -c "rm -rf ${sg_femdem_out} && ${FEMDEM_MAKE} -C ${sg_reg} femdem BUILD=${CMAKE_BINARY_DIR} OUT_FEMDEM=${sg_femdem_out} FEMDEM_GRAINS=40 FEMDEM_STRAIN=0.006 FEMDEM_INCREMENTS=3 DF=10 FEMDEM_OTHER=${sg_femdem_out}/none && test -s ${sg_femdem_out}/maps.png && test -s ${sg_femdem_out}/curves.png && ${sg_check} femdem-smoke ${sg_femdem_out}/bands.csv")
set_tests_properties(workflow/second-gradient-femdem-smoke PROPERTIES LABELS "workflow"
  TIMEOUT 300 RUN_SERIAL TRUE)
