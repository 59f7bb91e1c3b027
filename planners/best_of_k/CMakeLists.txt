# planner: best_of_k — K parallel seeded runs of an inner planner, scored by a controller.
recede_add_plugin(NAME best_of_k SOURCES best_of_k.cpp LIBRARIES recede_planner_common)

if(RECEDE_BUILD_TESTS)
  add_executable(best_of_k_test test/best_of_k_test.cpp)
  target_link_libraries(best_of_k_test PRIVATE recede_planner_test_support GTest::gtest_main
                        recede_warnings)
  add_dependencies(best_of_k_test recede_plugin_best_of_k recede_plugin_rrt recede_plugin_ompl
                   recede_plugin_fcl)
  gtest_discover_tests(best_of_k_test)
endif()
