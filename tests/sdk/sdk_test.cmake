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
          include/recede/conformance/suite.hpp bin/recede
          share/recede/data/README.md share/recede/data/mbm/box/box_0001.yaml
          share/recede/data/panda_reference/panda.urdf
          share/recede/data/conformance/mbm/fixtures.yaml)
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

# The installed conformance suite passes for waypoints. aabb never misses a collision, but its
# boxes of the Panda's checked link pairs overlap in every configuration: the agreement cases fail
# it as useless (a collision reported where fcl finds the robot far from everything), nothing else.
step(conformance "${prefix}/bin/recede" conformance waypoints --junit "${WORK_DIR}/waypoints.xml")
execute_process(COMMAND "${prefix}/bin/recede" conformance aabb --junit "${WORK_DIR}/aabb.xml"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(REPLACE ";" "," out "${out}")  # messages contain ';', a list separator
string(REGEX MATCHALL "[a-z_]+\\.[a-z_]+ +FAIL[^\n]*" aabb_fails "${out}")
list(LENGTH aabb_fails n_fails)
string(REGEX MATCHALL "collision\\.agree_[a-z]+ +FAIL [^\n]*reports a collision at" aabb_useless "${out}")
list(LENGTH aabb_useless n_useless)
if(NOT rc EQUAL 1 OR n_fails EQUAL 0 OR NOT n_fails EQUAL n_useless)
  message(FATAL_ERROR "sdk: aabb should fail exactly its agreement cases as too coarse (${rc}):\n${out}${err}")
endif()
message(STATUS "sdk: conformance aabb: fails as too coarse, as expected")
# A built-in scene plugin finds its fixtures in the installed data, without --scene-fixtures.
step(conformance_mbm "${prefix}/bin/recede" conformance mbm --junit "${WORK_DIR}/mbm.xml")
if(NOT step_output MATCHES "scene.reference_files +PASS[^\n]*${prefix}/share/recede/data/conformance/mbm/fixtures.yaml")
  message(FATAL_ERROR "sdk: the installed conformance suite did not use the installed fixtures:\n${step_output}")
endif()
message(STATUS "sdk: all steps passed")
