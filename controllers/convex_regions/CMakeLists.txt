# Convex regions of joint space (IRIS-ZO-style growth, coverage, YAML files, region graph) and the
# controller mpc.convex_regions (jerk-model MPC with region constraints, ADMM).
add_library(recede_regions STATIC src/polytope.cpp src/iris.cpp src/region_graph.cpp src/refine.cpp)
target_include_directories(recede_regions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(recede_regions PUBLIC recede_core PRIVATE recede_qp recede_warnings)
set_target_properties(recede_regions PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_regions_test test/regions_test.cpp)
  target_link_libraries(recede_regions_test PRIVATE recede_regions recede_fcl_backend
                        GTest::gtest_main recede_warnings)
  target_compile_definitions(recede_regions_test PRIVATE RECEDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(recede_regions_test DISCOVERY_TIMEOUT 60)
endif()

add_library(recede_convex_mpc STATIC src/convex_mpc.cpp)
target_include_directories(recede_convex_mpc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(recede_convex_mpc PUBLIC recede_regions PRIVATE recede_qp recede_scurve
                      recede_warnings)
set_target_properties(recede_convex_mpc PROPERTIES POSITION_INDEPENDENT_CODE ON)
recede_add_plugin(NAME convex_regions SOURCES src/convex_mpc_plugin.cpp LIBRARIES recede_convex_mpc)
# planner region_chain: the region chain as a path (the planner for mpc.convex_regions)
recede_add_plugin(NAME region_chain SOURCES src/region_chain_planner.cpp LIBRARIES recede_regions)

if(RECEDE_BUILD_TESTS)
  add_executable(recede_convex_mpc_test test/convex_mpc_test.cpp)
  target_link_libraries(recede_convex_mpc_test PRIVATE recede_convex_mpc GTest::gtest_main
                        recede_warnings)
  gtest_discover_tests(recede_convex_mpc_test DISCOVERY_TIMEOUT 60)
endif()

if(RECEDE_BUILD_TESTS)
  # Bad input through the CLI (each fails before any control step).
  set(_cfg ${PROJECT_SOURCE_DIR}/configs/experiments/convex_map1.yaml)
  foreach(case empty_file:empty_regions.yaml:has\ no\ regions
               wrong_dimension:region_2d.yaml:has\ 2\ values,\ expected\ 7
               start_in_no_region:far_region.yaml:the\ start\ is\ in\ no\ region)
    string(REPLACE ":" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 file)
    list(GET parts 2 expect)
    add_test(NAME convex_regions.bad_input.${name}
             COMMAND recede run ${_cfg} --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/bad_${name}
                     --set controller.params.regions_file=${CMAKE_CURRENT_SOURCE_DIR}/test/${file}
                     --set planner.params.regions_file=${CMAKE_CURRENT_SOURCE_DIR}/test/${file})
    set_tests_properties(convex_regions.bad_input.${name} PROPERTIES
                         PASS_REGULAR_EXPRESSION "${expect}")
  endforeach()
endif()
