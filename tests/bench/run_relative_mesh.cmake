# `recede bench` on a problem folder given relative to the working folder: the mesh scenes
# (kitchen) must find their meshes, and every problem must reach the planner.
cmake_minimum_required(VERSION 3.20)
file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND ${RECEDE} bench data/mbm/kitchen --planner rrt --collision spheres
                        --collision-params "{model: collision/spheres/models/panda_reference_spheres_tight.yaml}"
                        --runs 1 --time-limit 2 --seed 1 --out "${OUT}"
                WORKING_DIRECTORY "${SOURCE}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "recede bench data/mbm/kitchen failed (${rc})\nstdout: ${out}\nstderr: ${err}")
endif()
file(READ "${OUT}/summary.csv" summary)
# family,problems,runs,...: all 10 kitchen problems ran
if(NOT summary MATCHES "(^|\n)kitchen,10,10,")
  message(FATAL_ERROR "expected 10 kitchen problems with one run each:\n${summary}")
endif()
