# `recede bench`: a tiny bench end to end (2 problems x 1 run, 1 s) and its bad inputs.
set(RECEDE_BENCH_ROBOT "${PROJECT_SOURCE_DIR}/configs/robots/panda/panda.urdf")
add_test(NAME bench.tiny
  COMMAND ${CMAKE_COMMAND} -DRECEDE=$<TARGET_FILE:recede> -DPROBLEMS=${CMAKE_CURRENT_SOURCE_DIR}/problems
          -DROBOT=${RECEDE_BENCH_ROBOT} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out_tiny
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_tiny_bench.cmake)

# Bad input: exit 2 (usage) or 3 (plugin) with a clear message, before any run (no runs.csv).
function(recede_bench_bad name code regex)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/out_bad_${name})
  add_test(NAME bench.bad.${name}
    COMMAND ${CMAKE_COMMAND} -DRECEDE=$<TARGET_FILE:recede> -DCODE=${code} "-DREGEX=${regex}"
            "-DARGS=bench;${ARGN};--robot-urdf;${RECEDE_BENCH_ROBOT};--out;${out}"
            -DNO_OUT=${out}/runs.csv -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
endfunction()
set(P ${CMAKE_CURRENT_SOURCE_DIR}/problems)
recede_bench_bad(empty_folder 2 "no MotionBenchMaker problem files" ${CMAKE_CURRENT_SOURCE_DIR}/empty --planner rrt)
recede_bench_bad(unknown_planner 3 "unknown planner 'rrrt'" ${P} --planner rrrt)
recede_bench_bad(unknown_collision 3 "unknown collision 'fclx'" ${P} --planner rrt --collision fclx)
recede_bench_bad(zero_runs 2 "--runs must be at least 1" ${P} --planner rrt --runs 0)
recede_bench_bad(zero_time 2 "--time-limit must be a positive" ${P} --planner rrt --time-limit 0)

# The sweep runner (`recede bench EXPERIMENT.yaml`): resume, OMPL log format through Debian's
# ompl_benchmark_statistics, shards + merge == one process, bad input, the xargs route, and a
# single-node Slurm array (SKIP where Slurm cannot run). Debian's Python (matplotlib, sqlite3).
find_program(RECEDE_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(RECEDE_DEBIAN_PYTHON)
  foreach(case resume interrupt controller ompl_stats shards bad_input xargs slurm)
    add_test(NAME bench.sweep.${case}
      COMMAND ${RECEDE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.py ${case}
              $<TARGET_FILE:recede> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sweep_${case})
    set_tests_properties(bench.sweep.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 170)
  endforeach()
  set_tests_properties(bench.sweep.slurm PROPERTIES TIMEOUT 100 RUN_SERIAL TRUE)
endif()

# `recede report`: figures of a run, p2p, sweep and run-comparison folder are valid PNG/SVG.
if(RECEDE_DEBIAN_PYTHON)
  add_test(NAME bench.report
    COMMAND ${RECEDE_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report_test.py
            $<TARGET_FILE:recede> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report)
  set_tests_properties(bench.report PROPERTIES TIMEOUT 120)
endif()

# OMPL's BIT* into a goal in a pocket with endpoint sampling (MBM table_pick_0003 from data/mbm).
add_test(NAME bench.bitstar_pocket
  COMMAND ${CMAKE_COMMAND} -DRECEDE=$<TARGET_FILE:recede> -DDATA=${PROJECT_SOURCE_DIR}/data
          -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out_bitstar_pocket
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_bitstar_pocket.cmake)
set_tests_properties(bench.bitstar_pocket PROPERTIES TIMEOUT 120)

# A relative problem folder with mesh scenes (paths resolved against the working folder).
add_test(NAME bench.relative_mesh_paths
  COMMAND ${CMAKE_COMMAND} -DRECEDE=$<TARGET_FILE:recede> -DSOURCE=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/out_relative_mesh
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_relative_mesh.cmake)
set_tests_properties(bench.relative_mesh_paths PROPERTIES TIMEOUT 300)
