# BIT* on MotionBenchMaker's table_pick_0003 (data/mbm), whose goal sits in a pocket: OMPL's BIT*
# with uniform samples does not reach it within 10 s; with endpoint_sample_fraction it solves every
# run within the limit, and the validator (fcl on the reference meshes, 0.005 rad) accepts each.
cmake_minimum_required(VERSION 3.20)
set(problems "${OUT}/problems/table_pick")
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${problems}")
file(CREATE_LINK "${DATA}/mbm/table_pick/table_pick_0003.yaml"
     "${problems}/table_pick_0003.yaml" SYMBOLIC)
execute_process(COMMAND ${RECEDE} bench "${OUT}/problems" --planner ompl.BITstar
                        --planner-params "{stop_on_each_solution_improvement: true, lazy_search_factor: 8, final_check_resolution_rad: 0.005, endpoint_sample_fraction: 0.85, endpoint_sample_sigma_rad: 0.6}"
                        --collision spheres
                        --collision-params "{model: ${SOURCE}/collision/spheres/models/panda_reference_spheres_tight.yaml}"
                        --runs 2 --time-limit 10 --seed 1
                        --robot-urdf ${DATA}/panda_reference/panda.urdf
                        --package-path ${DATA}/panda_reference --out "${OUT}/bench"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "recede bench failed (${rc})\nstdout: ${out}\nstderr: ${err}")
endif()
file(READ "${OUT}/bench/summary.csv" summary)
# family,problems,runs,solved,...: both runs solved and validated
if(NOT summary MATCHES "(^|\n)table_pick,1,2,2,")
  message(FATAL_ERROR "BIT* with endpoint sampling should solve both runs:\n${summary}\n${out}")
endif()
file(READ "${OUT}/bench/runs.csv" runs)
if(NOT runs MATCHES "endpoint_samples=[1-9]")
  message(FATAL_ERROR "runs.csv lacks a positive endpoint_samples stat:\n${runs}")
endif()
