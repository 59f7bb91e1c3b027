# planner: rrt — RRT / RRT-Connect written here.
recede_add_plugin(NAME rrt SOURCES rrt_planner.cpp LIBRARIES recede_planner_common)

if(RECEDE_BUILD_TESTS)
  add_executable(rrt_planner_test test/rrt_planner_test.cpp)
  target_link_libraries(rrt_planner_test PRIVATE recede_planner_test_support GTest::gtest_main
                        recede_warnings)
  add_dependencies(rrt_planner_test recede_plugin_rrt recede_plugin_fcl)
  gtest_discover_tests(rrt_planner_test)
endif()
