# ParaView outputs, read back with h5py and checked against the XDMF schema (check_xdmf.py):
# rev-paraview on REV files (a prepared REV and the same REV after 1 % of biaxial compression)
# and on its own biaxial run, and libfem's results.xdmf of an example scene.
if(NOT FEMDEM_PLOT_PYTHON_OK OR NOT TARGET rev-paraview OR NOT TARGET dem-pack OR NOT TARGET dem-run)
  return()
endif()
set(work ${CMAKE_CURRENT_BINARY_DIR})
set(check ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py)
file(WRITE ${work}/rev.yaml "n_grains: 100\nseed: 11\n")
add_test(NAME paraview.prepare
         COMMAND sh -c "$<TARGET_FILE:dem-pack> --config ${work}/rev.yaml --out ${work}/rev0.h5 && \
$<TARGET_FILE:dem-run> --rev ${work}/rev0.h5 --strain 0.01 --out ${work}/rev1.h5 --quiet")
set_tests_properties(paraview.prepare PROPERTIES FIXTURES_SETUP paraview_revs LABELS unit)

add_test(NAME paraview.rev_files
         COMMAND $<TARGET_FILE:rev-paraview> --rev ${work}/rev0.h5,${work}/rev1.h5
                 --out ${work}/from-files --overwrite --quiet)
set_tests_properties(paraview.rev_files PROPERTIES FIXTURES_REQUIRED paraview_revs
                     FIXTURES_SETUP paraview_files LABELS unit)
femdem_expect_test(NAME paraview.rev_files_check EXPECT "PASS"
         COMMAND ${check} ${work}/from-files/rev.xdmf --rev-series ${work}/rev0.h5,${work}/rev1.h5)
set_tests_properties(paraview.rev_files_check PROPERTIES FIXTURES_REQUIRED paraview_files
                     LABELS unit)

femdem_expect_test(NAME paraview.rev_run EXPECT "frames=5"
         COMMAND $<TARGET_FILE:rev-paraview> --rev ${work}/rev0.h5 --strain 0.01 --every 0.0025
                 --out ${work}/from-run --overwrite --quiet)
set_tests_properties(paraview.rev_run PROPERTIES FIXTURES_REQUIRED paraview_revs
                     FIXTURES_SETUP paraview_run LABELS unit)
femdem_expect_test(NAME paraview.rev_run_check EXPECT "PASS" COMMAND ${check} ${work}/from-run/rev.xdmf)
set_tests_properties(paraview.rev_run_check PROPERTIES FIXTURES_REQUIRED paraview_run
                     LABELS unit)

# A missing input: exit 1 and the file named.
femdem_expect_test(NAME paraview.missing_rev EXIT 1
                   COMMAND $<TARGET_FILE:rev-paraview> --rev ${work}/no-such.h5 --out ${work}/none)
set_tests_properties(paraview.missing_rev PROPERTIES LABELS unit)
femdem_expect_test(NAME paraview.missing_rev_message EXIT 1 EXPECT "no-such\\.h5"
                   COMMAND $<TARGET_FILE:rev-paraview> --rev ${work}/no-such.h5 --out ${work}/none)
set_tests_properties(paraview.missing_rev_message PROPERTIES LABELS unit)

# libfem's FEM time series (fem-run on the block example): displacement, stress, strain
# invariants and the law's Gauss-point fields as cell averages.
if(TARGET fem-run)
  add_test(NAME paraview.fem_run
           COMMAND $<TARGET_FILE:fem-run> --scene ${PROJECT_SOURCE_DIR}/examples/fem/block_compression.yaml
                   --out ${work}/fem-block --overwrite --quiet)
  set_tests_properties(paraview.fem_run PROPERTIES FIXTURES_SETUP paraview_fem LABELS unit)
  femdem_expect_test(NAME paraview.fem_run_check EXPECT "PASS" COMMAND ${check} ${work}/fem-block/results.xdmf)
  set_tests_properties(paraview.fem_run_check PROPERTIES FIXTURES_REQUIRED paraview_fem
                       LABELS unit)
endif()
