# cmake -DBUILD_DIR=.. -DSOURCE_DIR=.. -DWORK_DIR=.. [-DGENERATOR=Ninja] -P sdk_test.cmake
cmake_minimum_required(VERSION 3.22)
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "sdk_test.cmake: -D${v}= is required")
  endif()
endforeach()
if(NOT GENERATOR)
  set(GENERATOR "Ninja")
endif()
set(prefix "${WORK_DIR}/prefix")
set(examples "${WORK_DIR}/examples")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "sdk test step '${name}' failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}${err}" PARENT_SCOPE)
  message(STATUS "sdk: ${name}: ok")
endfunction()

step(install ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f lib/cmake/recede/recedeConfig.cmake lib/cmake/recede/recedeConfigVersion.cmake
          lib/cmake/recede/RecedePlugin.cmake lib/cmake/recede/recedeTargets.cmake
          include/recede/plugin_export.hpp include/recede/version.hpp
          include/recede/conformance/suite.hpp bin/recede)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "sdk: ${f} is not installed")
  endif()
endforeach()

step(configure_examples ${CMAKE_COMMAND} -S "${SOURCE_DIR}/plugins/examples" -B "${examples}" -G "${GENERATOR}"
     -DCMAKE_BUILD_TYPE=Release "-DCMAKE_PREFIX_PATH=${prefix}")
step(build_examples ${CMAKE_COMMAND} --build "${examples}" -j 1)

# The installed recede lists its installed built-in plugins and, via RECEDE_PLUGIN_PATH, the examples.
set(ENV{RECEDE_PLUGIN_PATH} "${examples}")
step(plugins "${prefix}/bin/recede" plugins)
foreach(want "planner +waypoints" "collision +aabb" "planner +direct +[0-9.]+ +${prefix}/lib/recede/plugins"
             "collision +fcl")
  if(NOT step_output MATCHES "${want}")
    message(FATAL_ERROR "sdk: `recede plugins` does not list '${want}':\n${step_output}")
  endif()
endforeach()

# A pipeline run with the example planner (and one with the example collision backend).
step(run_waypoints "${prefix}/bin/recede" run "${SOURCE_DIR}/tests/sdk/waypoints_wall.yaml" --out "${WORK_DIR}/out_waypoints")
if(NOT step_output MATCHES "success")
  message(FATAL_ERROR "sdk: the waypoints run did not succeed:\n${step_output}")
endif()
file(READ "${WORK_DIR}/out_waypoints/metrics.json" metrics)
if(NOT metrics MATCHES "\"waypoints\": [3-9]")
  message(FATAL_ERROR "sdk: the waypoints planner should have needed a waypoint around the wall:\n${metrics}")
endif()
step(run_aabb "${prefix}/bin/recede" run "${SOURCE_DIR}/tests/sdk/aabb_free.yaml" --out "${WORK_DIR}/out_aabb")

# The installed conformance suite passes for both examples.
step(conformance "${prefix}/bin/recede" conformance waypoints --junit "${WORK_DIR}/waypoints.xml")
step(conformance "${prefix}/bin/recede" conformance aabb --junit "${WORK_DIR}/aabb.xml")
message(STATUS "sdk: all steps passed")
