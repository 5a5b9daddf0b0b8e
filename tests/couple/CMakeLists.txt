add_executable(test_couple test_rev_material.cpp test_placement.cpp test_tangent_objectivity.cpp
  test_static_tangent.cpp)
target_include_directories(test_couple PRIVATE ${PROJECT_SOURCE_DIR}/libdem/src)  # contact_loop.hpp
target_link_libraries(test_couple PRIVATE femdem::couple femdem_catch_main)
add_test(NAME couple.rev_material COMMAND test_couple)
set_tests_properties(couple.rev_material PROPERTIES TIMEOUT 600)
# A REV law forced to fail: step cutting and the divergence diagnosis (seconds).
add_executable(test_couple_divergence test_rev_divergence.cpp)
target_link_libraries(test_couple_divergence PRIVATE femdem::couple femdem_catch_main)
add_test(NAME couple.divergence COMMAND test_couple_divergence)
set_tests_properties(couple.divergence PROPERTIES TIMEOUT 120)

# The driver: help, a refused scene (the file and the key named), a tiny end-to-end run.
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
femdem_expect_test(NAME couple.femdem_help EXPECT "--scene" COMMAND $<TARGET_FILE:femdem> run --help)
# A refused scene: exit 1 with the file and the key named.
femdem_expect_test(NAME couple.femdem_bad_scene EXIT 1 EXPECT "bad_key.yaml"
  COMMAND $<TARGET_FILE:femdem> run --scene ${data}/bad_key.yaml --out couple-bad)
femdem_expect_test(NAME couple.femdem_bad_scene_message EXIT 1
  EXPECT "bad_key.yaml: key 'geometry.depth': unknown key"
  COMMAND $<TARGET_FILE:femdem> run --scene ${data}/bad_key.yaml --out couple-bad)
femdem_expect_test(NAME couple.femdem_bad_rev_solver EXIT 1
  EXPECT "bad_rev_solver.yaml: key 'law.rev_solver': expected dynamic or static, got 'quasistatic'"
  COMMAND $<TARGET_FILE:femdem> run --scene ${data}/bad_rev_solver.yaml --out couple-bad)
femdem_expect_test(NAME couple.femdem_static_unused_key EXIT 1
  EXPECT "static_unused_key.yaml: key 'law.inertial_number': not used with law.rev_solver: static"
  COMMAND $<TARGET_FILE:femdem> run --scene ${data}/static_unused_key.yaml --out couple-bad)
femdem_expect_test(NAME couple.femdem_tiny_run EXPECT "increments=[1-9]"
  COMMAND $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out couple-tiny --overwrite)
set_tests_properties(couple.femdem_tiny_run PROPERTIES TIMEOUT 300)
# OUT/timing.csv: the per-increment split REV (DEM, tangent) / FEM / I/O adds up.
femdem_expect_test(NAME couple.femdem_timing_split EXPECT "all checks passed"
  COMMAND ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/timing_split.py $<TARGET_FILE:femdem>
          ${data}/tiny.yaml ${CMAKE_CURRENT_BINARY_DIR}/timing-split)
set_tests_properties(couple.femdem_timing_split PROPERTIES TIMEOUT 300)

# File-based co-simulation (docs/cosim.md): the workflow's own check target runs the tiny scene
# through request/response files with 3 femdem-rev parts launched by make -j2, then in-process,
# and compares history.csv (all but wall_s) and gauss.csv byte for byte.
femdem_expect_test(NAME couple.cosim_files_equal_in_process EXPECT "agree exactly"
  COMMAND make -s -C ${PROJECT_SOURCE_DIR}/workflows/cosim clean check BUILD=${PROJECT_BINARY_DIR}
          SCENE=${data}/tiny.yaml OUT=${CMAKE_CURRENT_BINARY_DIR}/cosim-tiny PARTS=3 JOBS=2)
set_tests_properties(couple.cosim_files_equal_in_process PROPERTIES TIMEOUT 600)
# A part index that does not match the request's split is refused, naming the file.
# (The last committed request is the one file left in the exchange folder.)
femdem_expect_test(NAME couple.cosim_part_mismatch EXIT 1
  EXPECT "request-[0-9]+\\.h5: the request is split in 3 parts, not 5"
  COMMAND sh -c "$<TARGET_FILE:femdem-rev> --request ${CMAKE_CURRENT_BINARY_DIR}/cosim-tiny/exchange/domain/request-*.h5 --part 0/5")
set_tests_properties(couple.cosim_part_mismatch PROPERTIES DEPENDS couple.cosim_files_equal_in_process)

# REV servers (femdem run --servers, docs/cosim.md): three femdem-rev --serve processes keep the
# REV states in memory; distinct REVs (rev.seeds), so each server must start its points from
# their own initial REVs. Same numbers as in-process, byte for byte.
femdem_expect_test(NAME couple.cosim_servers_equal_in_process EXPECT "agree exactly"
  COMMAND make -s -C ${PROJECT_SOURCE_DIR}/workflows/cosim clean check BUILD=${PROJECT_BINARY_DIR}
          SCENE=${data}/tiny_seeds.yaml OUT=${CMAKE_CURRENT_BINARY_DIR}/cosim-servers PARTS=3
          SERVERS=1)
set_tests_properties(couple.cosim_servers_equal_in_process PROPERTIES TIMEOUT 600)
# Two servers through a peak: the FEM moves points between them by their measured cost at some
# commits (the servers read the moved states from a gather's files), and the numbers stay the
# in-process ones bit for bit.
femdem_expect_test(NAME couple.cosim_servers_rebalance
  EXPECT "agree exactly" "^server 0/2: .*, [1-9][0-9]* moves"
  COMMAND sh -c "make -s -C ${PROJECT_SOURCE_DIR}/workflows/cosim clean check BUILD=${PROJECT_BINARY_DIR} \
    SCENE=${data}/servers_rebalance.yaml OUT=${CMAKE_CURRENT_BINARY_DIR}/cosim-rebalance PARTS=2 SERVERS=1 \
    || exit 1; grep -E '^server 0/2: .*, [1-9][0-9]* moves' ${CMAKE_CURRENT_BINARY_DIR}/cosim-rebalance.log \
    || { echo 'FAIL: no move between the servers'; exit 1; }")
set_tests_properties(couple.cosim_servers_rebalance PROPERTIES TIMEOUT 600 LABELS workflow)
# A request written for servers holds no states in its responses: the one-shot tool refuses it.
femdem_expect_test(NAME couple.cosim_servers_request_refused EXIT 1
  EXPECT "written for REV servers .*femdem-rev --serve"
  COMMAND sh -c "$<TARGET_FILE:femdem-rev> --request ${CMAKE_CURRENT_BINARY_DIR}/cosim-servers/exchange/domain/request-*.h5 --part 0/3")
set_tests_properties(couple.cosim_servers_request_refused PROPERTIES DEPENDS couple.cosim_servers_equal_in_process)
# A server started with the wrong part count writes its error, which ends the run with it (not
# a wait of a day); a servers command that ends early ends the run too.
femdem_expect_test(NAME couple.cosim_servers_wrong_part EXIT 1
  EXPECT "REV server failed .*error-part-0-of-3\\.txt.*split in 2 parts, this server is part 0/3"
  COMMAND sh -c "rm -rf ${CMAKE_CURRENT_BINARY_DIR}/servers-wrong && $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/servers-wrong --exchange ${CMAKE_CURRENT_BINARY_DIR}/servers-wrong/exchange --parts 2 --wait-s 120 --servers '$<TARGET_FILE:femdem-rev> --serve {exchange} --part 0/3 & $<TARGET_FILE:femdem-rev> --serve {exchange} --part 1/{parts} & wait'")
set_tests_properties(couple.cosim_servers_wrong_part PROPERTIES TIMEOUT 300)
femdem_expect_test(NAME couple.cosim_servers_command_ends EXIT 1
  EXPECT "REV servers: the command ended \\(exit status 3\\)"
  COMMAND sh -c "rm -rf ${CMAKE_CURRENT_BINARY_DIR}/servers-ends && $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/servers-ends --exchange ${CMAKE_CURRENT_BINARY_DIR}/servers-ends/exchange --wait-s 120 --servers 'exit 3'")
set_tests_properties(couple.cosim_servers_command_ends PROPERTIES TIMEOUT 300)

# MPI (docs/cosim.md): the tiny scene on 1 rank (in-process) and on 2 ranks gives the same
# history.csv (all columns but wall_s) and gauss.csv byte for byte.
if(TARGET femdem::couple_mpi)
  find_program(MPIEXEC_PROGRAM NAMES mpirun mpiexec)
  femdem_expect_test(NAME couple.mpi_ranks_equal_in_process EXPECT "1 and 2 ranks agree exactly"
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi_identity.sh ${MPIEXEC_PROGRAM} $<TARGET_FILE:femdem>
            ${data}/tiny.yaml ${CMAKE_CURRENT_BINARY_DIR}/mpi-tiny)
  set_tests_properties(couple.mpi_ranks_equal_in_process PROPERTIES TIMEOUT 600)
  # The same on the scene with distinct seeds, the secant tangent and reused evaluations
  # (law.reuse: each rank decides from the same numbers which of its points it reuses).
  femdem_expect_test(NAME couple.mpi_ranks_equal_in_process_seeds
    EXPECT "1 and 2 ranks agree exactly"
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mpi_identity.sh ${MPIEXEC_PROGRAM} $<TARGET_FILE:femdem>
            ${data}/tiny_seeds.yaml ${CMAKE_CURRENT_BINARY_DIR}/mpi-tiny-seeds)
  set_tests_properties(couple.mpi_ranks_equal_in_process_seeds PROPERTIES TIMEOUT 600)
endif()
# The Gauss-point scaling benchmark (bench/couple/points.sh) on its smallest mesh: it runs, its
# table has the columns, and threads / ranks give the 1-thread numbers.
femdem_expect_test(NAME couple.bench_points_smoke EXPECT "every variant gives the 1-thread numbers"
  COMMAND env BIN=$<TARGET_FILE_DIR:femdem> sh ${PROJECT_SOURCE_DIR}/bench/couple/points.sh
          ${CMAKE_CURRENT_BINARY_DIR}/bench-points 2 1x2)
# (Label workflow: it runs mpirun, which the sanitizer tier leaves out, as it does the mpi tests.)
set_tests_properties(couple.bench_points_smoke PROPERTIES TIMEOUT 300 LABELS workflow)
# The REV-server benchmark (bench/couple/servers.sh) on the tiny scene, one round: it runs and
# every variant gives the in-process numbers.
femdem_expect_test(NAME couple.bench_servers_smoke
  EXPECT "every variant gives the in-process numbers exactly"
  COMMAND env BIN=$<TARGET_FILE_DIR:femdem> sh ${PROJECT_SOURCE_DIR}/bench/couple/servers.sh
          ${data}/tiny.yaml ${CMAKE_CURRENT_BINARY_DIR}/bench-servers 2 1)
set_tests_properties(couple.bench_servers_smoke PROPERTIES TIMEOUT 300 LABELS workflow)
# The line-search floor benchmark (bench/couple/line_search_floor.sh) on the tiny scene for both
# of its scenes, one round: it runs and writes a row per variant.
femdem_expect_test(NAME couple.bench_line_search_floor_smoke
  EXPECT "floor benchmark: 5 variants written"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/bench-floor; \
    env BIN=$<TARGET_FILE_DIR:femdem> SMALL=${data}/tiny.yaml PAPER=${data}/tiny.yaml \
      sh ${PROJECT_SOURCE_DIR}/bench/couple/line_search_floor.sh $d 1 || exit 1; \
    test $(wc -l < $d/floor.csv) -eq 6 && echo 'floor benchmark: 5 variants written'")
set_tests_properties(couple.bench_line_search_floor_smoke PROPERTIES TIMEOUT 300 LABELS workflow)
# The stall_iterations_at_floor benchmark (bench/couple/stall_at_floor.sh), one round on the
# noisy peak and its FROM mode from a checkpoint of the tiny scene: it runs and writes its rows.
femdem_expect_test(NAME couple.bench_stall_at_floor_smoke
  EXPECT "stall benchmark: 2 variants and 2 resumed increments written"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/bench-stall; rm -rf $d.from;     FEMDEM_TEST_KILL_IN_CHECKPOINT=2 $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out $d.from --quiet > /dev/null 2>&1;     grep -q '^increment = 1$' $d.from/checkpoints/manifest.txt || exit 1;     env BIN=$<TARGET_FILE_DIR:femdem> SMALL=${data}/noisy_peak.yaml FROM=$d.from FROM_SCENE=${data}/tiny.yaml FROM_SECONDS=120 \
      sh ${PROJECT_SOURCE_DIR}/bench/couple/stall_at_floor.sh $d 1 || exit 1;     test $(wc -l < $d/stall.csv) -eq 3 && test $(wc -l < $d/from.csv) -eq 3 &&     echo 'stall benchmark: 2 variants and 2 resumed increments written'")
set_tests_properties(couple.bench_stall_at_floor_smoke PROPERTIES TIMEOUT 300 LABELS workflow)
# The loading time step benchmark (bench/couple/time_step_scale.sh), one round of two scales on
# the tiny scene and its FROM mode from a checkpoint of it: it runs, writes its rows, and the
# larger step takes fewer DEM steps (column 9 of scale.csv).
femdem_expect_test(NAME couple.bench_time_step_scale_smoke
  EXPECT "time step benchmark: 2 scales and 2 resumed increments written"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/bench-time-step; rm -rf $d.from; \
    FEMDEM_TEST_KILL_IN_CHECKPOINT=2 $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out $d.from --quiet > /dev/null 2>&1; \
    grep -q '^increment = 1$' $d.from/checkpoints/manifest.txt || exit 1; \
    env BIN=$<TARGET_FILE_DIR:femdem> SMALL=${data}/tiny.yaml SCALES='1 1.5' FROM=$d.from FROM_SCENE=${data}/tiny.yaml FROM_SECONDS=120 \
      sh ${PROJECT_SOURCE_DIR}/bench/couple/time_step_scale.sh $d 1 || exit 1; \
    test $(wc -l < $d/scale.csv) -eq 3 && test $(wc -l < $d/from.csv) -eq 3 && \
    awk -F, 'NR == 2 { a = \$9 } NR == 3 { b = \$9 } END { exit !(b < a) }' $d/scale.csv && \
    echo 'time step benchmark: 2 scales and 2 resumed increments written'")
set_tests_properties(couple.bench_time_step_scale_smoke PROPERTIES TIMEOUT 300 LABELS workflow)
# The secant tangent benchmark (bench/couple/secant_tangent.sh), one round of off / on on the
# tiny scene (PAPER: the scene the benchmark edits; SCENES=paper leaves its mesh and loading) and
# its FROM mode from a checkpoint of it: it runs and writes its rows.
femdem_expect_test(NAME couple.bench_secant_tangent_smoke
  EXPECT "secant benchmark: 2 modes and 2 resumed increments written"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/bench-secant; rm -rf $d.from; \
    FEMDEM_TEST_KILL_IN_CHECKPOINT=2 $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out $d.from --quiet > /dev/null 2>&1; \
    grep -q '^increment = 1$' $d.from/checkpoints/manifest.txt || exit 1; \
    env BIN=$<TARGET_FILE_DIR:femdem> PAPER=${data}/tiny.yaml SCENES=paper MODES='off on' FROM=$d.from FROM_SECONDS=120 \
      sh ${PROJECT_SOURCE_DIR}/bench/couple/secant_tangent.sh $d 1 || exit 1; \
    test $(wc -l < $d/secant.csv) -eq 3 && test $(wc -l < $d/from.csv) -eq 3 && \
    grep -q '^  secant_tangent: on$' $d/paper-on-1.yaml && \
    echo 'secant benchmark: 2 modes and 2 resumed increments written'")
set_tests_properties(couple.bench_secant_tangent_smoke PROPERTIES TIMEOUT 300 LABELS workflow)
# The same with the condensed tangent: the request carries the tangent kind to femdem-rev. Its
# two parts run one after the other, each on 2 threads (REV_THREADS: femdem-rev --threads).
femdem_expect_test(NAME couple.cosim_condensed_files_equal_in_process EXPECT "agree exactly"
  COMMAND make -s -C ${PROJECT_SOURCE_DIR}/workflows/cosim clean check BUILD=${PROJECT_BINARY_DIR}
          SCENE=${data}/tiny_condensed.yaml OUT=${CMAKE_CURRENT_BINARY_DIR}/cosim-condensed PARTS=2
          JOBS=1 REV_THREADS=2)
set_tests_properties(couple.cosim_condensed_files_equal_in_process PROPERTIES TIMEOUT 600)
# REVs in static equilibrium through request/response files: the solver's choice travels in the
# requests, and the parts give the in-process numbers exactly.
femdem_expect_test(NAME couple.cosim_static_files_equal_in_process EXPECT "agree exactly"
  COMMAND make -s -C ${PROJECT_SOURCE_DIR}/workflows/cosim clean check BUILD=${PROJECT_BINARY_DIR}
          SCENE=${data}/tiny_static.yaml OUT=${CMAKE_CURRENT_BINARY_DIR}/cosim-static PARTS=2
          JOBS=2)
set_tests_properties(couple.cosim_static_files_equal_in_process PROPERTIES TIMEOUT 600)
# The same with distinct REVs (rev.seeds): each point's initial REV must follow it to its part.
femdem_expect_test(NAME couple.cosim_seeds_files_equal_in_process EXPECT "agree exactly"
  COMMAND make -s -C ${PROJECT_SOURCE_DIR}/workflows/cosim clean check BUILD=${PROJECT_BINARY_DIR}
          SCENE=${data}/tiny_seeds.yaml OUT=${CMAKE_CURRENT_BINARY_DIR}/cosim-seeds PARTS=3 JOBS=2)
set_tests_properties(couple.cosim_seeds_files_equal_in_process PROPERTIES TIMEOUT 600)

# Second gradient at the FEM x DEM level: on one Q8 under homogeneous strain the relaxed gradient
# equals the displacement gradient and the second-gradient terms vanish, so the regularized run
# must give the classical numbers (all history.csv columns but wall_s); a bad D is refused.
femdem_expect_test(NAME couple.second_gradient_homogeneous_equals_classical
  EXPECT "regularized = classical"
  COMMAND sh -c "set -e; d=${CMAKE_CURRENT_BINARY_DIR}/sg-patch; rm -rf $d; \
    $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out $d/classical --quiet > /dev/null; \
    $<TARGET_FILE:femdem> run --scene ${data}/tiny_second_gradient.yaml --out $d/sg 2> $d/sg.log > /dev/null; \
    grep -q 'second gradient, D = 0.01' $d/sg.log; \
    for r in classical sg; do cut -d, -f10 --complement $d/$r/history.csv > $d/$r.csv; done; \
    cmp $d/classical.csv $d/sg.csv && echo 'regularized = classical'")
set_tests_properties(couple.second_gradient_homogeneous_equals_classical PROPERTIES TIMEOUT 300)

# The cycling policy (docs/couple.md): through the REVs' peak at a tolerance below their noise,
# the run stops with a divergence without the policy and completes with it.
femdem_expect_test(NAME couple.cycling_policy EXPECT "completed to 1.2 %"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/cycling; rm -rf $d; \
    if $<TARGET_FILE:femdem> run --scene ${data}/noisy_peak_off.yaml --out $d/off --quiet > /dev/null 2> $d.off.txt; then echo 'FAIL: converged without the policy'; exit 1; fi; \
    grep -q 'no convergence' $d.off.txt || exit 1; \
    $<TARGET_FILE:femdem> run --scene ${data}/noisy_peak.yaml --out $d/on --quiet || exit 1; \
    tail -1 $d/on/history.csv | cut -d, -f3 | grep -q '^0.012$' || exit 1; \
    head -1 $d/on/history.csv | cut -d, -f14 | grep -q '^accepted_at_floor$' || exit 1; \
    n=$(cut -d, -f14 $d/on/history.csv | grep -c '^1$'); test $n -ge 1 || exit 1; \
    echo \"cycling policy: completed to 1.2 %, $n increments accepted at the floor\"")
set_tests_properties(couple.cycling_policy PROPERTIES TIMEOUT 300)

# The line-search floor (docs/couple.md, "Newton at the noise floor"): the noisy peak with the
# line search on, without and with newton.line_search_floor at the acceptance level. Both reach
# 1.2 %; with the floor the REVs are evaluated fewer times (timing.csv's evaluations column:
# no halvings of trials below the floor).
femdem_expect_test(NAME couple.line_search_floor EXPECT "line-search floor: completed"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/line-search-floor; rm -rf $d; mkdir -p $d; \
    sed 's/stall_accept: 3.0e-2}/stall_accept: 3.0e-2, line_search: true}/' ${data}/noisy_peak.yaml > $d/off.yaml; \
    sed 's/stall_accept: 3.0e-2}/stall_accept: 3.0e-2, line_search: true, line_search_floor: 3.0e-2}/' ${data}/noisy_peak.yaml > $d/on.yaml; \
    grep -q 'line_search_floor: 3.0e-2' $d/on.yaml || exit 1; \
    for v in off on; do $<TARGET_FILE:femdem> run --scene $d/$v.yaml --out $d/$v --quiet > /dev/null || exit 1; \
      tail -1 $d/$v/history.csv | cut -d, -f3 | grep -q '^0.012$' || exit 1; done; \
    off=$(awk -F, 'NR > 1 { n += $9 } END { print n }' $d/off/timing.csv); \
    on=$(awk -F, 'NR > 1 { n += $9 } END { print n }' $d/on/timing.csv); \
    test $on -lt $off || { echo \"FAIL: $on evaluations with the floor, $off without\"; exit 1; }; \
    echo \"line-search floor: completed to 1.2 %, $on REV evaluations against $off\"")
set_tests_properties(couple.line_search_floor PROPERTIES TIMEOUT 300)

# newton.stall_iterations_at_floor (docs/couple.md, "Newton at the noise floor"): fewer REV
# evaluations on the noisy peak, the same run until the first increment at the floor, and the
# window carried by the checkpoint (tests/couple/stall_at_floor.sh says how). h5py removes the
# attribute to make an older checkpoint.
if(FEMDEM_PLOT_PYTHON_OK)
  femdem_expect_test(NAME couple.stall_iterations_at_floor EXPECT "resumed = uninterrupted"
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/stall_at_floor.sh $<TARGET_FILE:femdem>
            ${FEMDEM_PLOT_PYTHON} ${data}/noisy_peak.yaml ${CMAKE_CURRENT_BINARY_DIR}/stall-at-floor)
  set_tests_properties(couple.stall_iterations_at_floor PROPERTIES TIMEOUT 300 LABELS restart)
endif()

# law.reuse (docs/couple.md, "Reusing a point's evaluation"): the error against the run without
# reuse falls with the limits, DEM steps are saved, and a resumed run is the uninterrupted one
# (tests/couple/reuse.sh).
femdem_expect_test(NAME couple.reuse EXPECT "resumed = uninterrupted"
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/reuse.sh $<TARGET_FILE:femdem> ${data}/tiny.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/reuse)
set_tests_properties(couple.reuse PROPERTIES TIMEOUT 300 LABELS restart)
# The reuse benchmark (bench/couple/reuse.sh) on the tiny scene (PAPER: the scene it edits;
# SCENES=paper leaves its mesh and loading): it runs and writes a row per variant.
femdem_expect_test(NAME couple.bench_reuse_smoke EXPECT "reuse benchmark: 2 variants written"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/bench-reuse; \
    env BIN=$<TARGET_FILE_DIR:femdem> PAPER=${data}/tiny.yaml SCENES=paper VARIANTS='off 0.2:0.02' \
      sh ${PROJECT_SOURCE_DIR}/bench/couple/reuse.sh $d 1 || exit 1; \
    test $(wc -l < $d/reuse.csv) -eq 3 && grep -q '^  reuse: {along: 0.2, across: 0.02}$' $d/paper-0.2_0.02-1.yaml && \
    echo 'reuse benchmark: 2 variants written'")
set_tests_properties(couple.bench_reuse_smoke PROPERTIES TIMEOUT 300 LABELS workflow)

# law.secant_tangent (docs/couple.md, "The secant tangent"): off, on and before_peak on the noisy
# peak; before_peak is on's run until its switch past the peak, with fewer REV evaluations than
# off to there, and the switch is carried by the checkpoint (tests/couple/secant_tangent.sh).
if(FEMDEM_PLOT_PYTHON_OK)
  femdem_expect_test(NAME couple.secant_tangent EXPECT "resumed = uninterrupted"
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/secant_tangent.sh $<TARGET_FILE:femdem>
            ${FEMDEM_PLOT_PYTHON} ${data}/noisy_peak.yaml ${CMAKE_CURRENT_BINARY_DIR}/secant-tangent)
  set_tests_properties(couple.secant_tangent PROPERTIES TIMEOUT 300 LABELS restart)
endif()

# A run whose history.csv predates the accepted_at_floor and residual columns and whose
# timing.csv predates the evaluations / dem_steps columns (simulated: killed inside its 2nd
# checkpoint write, the columns cut off) resumes with those files' 13 and 8 columns, and its
# history rows are the uninterrupted run's without those columns (all but wall_s).
femdem_expect_test(NAME couple.resume_keeps_history_columns EXPECT "resumed with the older columns"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/history-columns; rm -rf $d; mkdir -p $d; \
    $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out $d/ref --quiet > /dev/null || exit 1; \
    FEMDEM_TEST_KILL_IN_CHECKPOINT=2 $<TARGET_FILE:femdem> run --scene ${data}/tiny.yaml --out $d/old --quiet > /dev/null 2>&1 && { echo 'FAIL: not killed'; exit 1; }; \
    cut -d, -f1-13 $d/old/history.csv > $d/h.csv && mv $d/h.csv $d/old/history.csv; \
    cut -d, -f1-8 $d/old/timing.csv > $d/t.csv && mv $d/t.csv $d/old/timing.csv; \
    $<TARGET_FILE:femdem> run --resume $d/old --quiet > /dev/null 2>&1 || exit 1; \
    [ \"$(awk -F, '{print NF}' $d/old/history.csv | sort -u)\" = 13 ] || { echo 'FAIL: mixed columns'; exit 1; }; \
    [ \"$(awk -F, '{print NF}' $d/old/timing.csv | sort -u)\" = 8 ] || { echo 'FAIL: mixed timing columns'; exit 1; }; \
    [ \"$(awk -F, '{print NF}' $d/ref/timing.csv | sort -u)\" = 10 ] || { echo 'FAIL: no count columns'; exit 1; }; \
    [ $(wc -l < $d/old/history.csv) = 4 ] || { echo 'FAIL: rows'; exit 1; }; \
    cut -d, -f10,14- --complement $d/ref/history.csv > $d/a.csv; cut -d, -f10 --complement $d/old/history.csv > $d/b.csv; \
    cmp $d/a.csv $d/b.csv && echo 'resumed with the older columns'")
set_tests_properties(couple.resume_keeps_history_columns PROPERTIES TIMEOUT 120 LABELS restart)

# Path following (docs/couple.md): arc length through the REVs' peak to the end of the loading,
# every increment after the first path-controlled; killed inside the 6th checkpoint write and
# resumed, the run ends with the uninterrupted history (all columns but wall_s).
femdem_expect_test(NAME couple.path_following EXPECT "resumed = uninterrupted"
  COMMAND sh -c "set -u; d=${CMAKE_CURRENT_BINARY_DIR}/path-following; rm -rf $d; mkdir -p $d; \
    $<TARGET_FILE:femdem> run --scene ${data}/path_peak.yaml --out $d/ref > $d/ref.log 2>&1 || exit 1; \
    tail -1 $d/ref/history.csv | cut -d, -f3 | grep -q '^0.012$' || { echo 'FAIL: not at 1.2 %'; exit 1; }; \
    n=$(grep -c 'cuts.*path' $d/ref.log); all=$(grep -c 'femdem run: increment' $d/ref.log); \
    [ $n -ge 5 ] && [ $n -lt $all ] || { echo \"FAIL: $n of $all increments path-controlled\"; exit 1; }; \
    FEMDEM_TEST_KILL_IN_CHECKPOINT=6 $<TARGET_FILE:femdem> run --scene ${data}/path_peak.yaml --out $d/killed --quiet > /dev/null 2>&1 && { echo 'FAIL: not killed'; exit 1; }; \
    $<TARGET_FILE:femdem> run --resume $d/killed --quiet > /dev/null 2>&1 || exit 1; \
    for r in ref killed; do cut -d, -f10 --complement $d/$r/history.csv > $d/$r.csv; done; \
    cmp $d/ref.csv $d/killed.csv && echo \"path following: $n of $all increments path-controlled, resumed = uninterrupted\"")
set_tests_properties(couple.path_following PROPERTIES TIMEOUT 300 LABELS couple)
# The slender column with a weak element (docs/couple.md, "Path following"): with the consistent
# condensed tangent it softens without a snap-back; the weak_zone control and displacement
# control both go to the end on the same curve (measured largest gap 0.065 in q/sigma2, q at the
# end 0.19 of the peak). ~1 min on 2 cores.
if(FEMDEM_PLOT_PYTHON_OK)
  # REVs in static equilibrium (law.rev_solver: static): full Newton with the condensed tangent
  # converges to 1e-6 in at most 6 iterations per increment, the works balance over the run.
  femdem_expect_test(NAME couple.static_rev EXPECT "static REVs: all checks passed"
    COMMAND ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/static_rev.py $<TARGET_FILE:femdem>
            ${data}/tiny_static.yaml ${CMAKE_CURRENT_BINARY_DIR}/static-rev)
  set_tests_properties(couple.static_rev PROPERTIES TIMEOUT 300 LABELS couple)
  femdem_expect_test(NAME couple.snap_back EXPECT "all checks passed"
    COMMAND ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/snap_back.py $<TARGET_FILE:femdem>
            ${data}/snap_back_column.yaml ${CMAKE_CURRENT_BINARY_DIR}/snap-back
            --follows 0.1 --q-fraction 0.3)
  set_tests_properties(couple.snap_back PROPERTIES TIMEOUT 600 LABELS physics)
  # The stocky column (two Q8 across, no buckling): its snap-back followed the same way, as an
  # inclined band through the weak row (at most 8 of the 32 elements shorten while the others
  # unload); q falls to 0.72 of the peak on the way back (0.65 with the old condensed tangent).
  # ~4 min on 2 cores.
  femdem_expect_test(NAME couple.snap_back_stocky EXPECT "all checks passed"
    COMMAND ${FEMDEM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/snap_back.py $<TARGET_FILE:femdem>
            ${data}/snap_back_stocky.yaml ${CMAKE_CURRENT_BINARY_DIR}/snap-back-stocky --nx 2
            --q-fraction 0.8 --band-size 8)
  set_tests_properties(couple.snap_back_stocky PROPERTIES TIMEOUT 900 LABELS physics)
endif()
