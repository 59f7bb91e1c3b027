# Shared planner utilities (seeding, k-d tree, path post-processing): a small static PIC library
# linked into the planner plugins.
add_library(recede_planner_common STATIC path_tools.cpp kd_tree.cpp)
target_include_directories(recede_planner_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(recede_planner_common PUBLIC recede_core PRIVATE recede_warnings)
set_target_properties(recede_planner_common PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(RECEDE_BUILD_TESTS)
  # Test helpers shared by the planner tests: a small planar arm, scenes, a test Context.
  add_library(recede_planner_test_support STATIC test/planner_test_support.cpp)
  target_include_directories(recede_planner_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/test)
  target_compile_definitions(recede_planner_test_support PRIVATE
    RECEDE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  target_link_libraries(recede_planner_test_support PUBLIC recede_core recede_fcl_backend
                        recede_planner_common GTest::gtest PRIVATE recede_warnings)

  add_executable(planner_common_test test/path_tools_test.cpp test/kd_tree_test.cpp)
  target_link_libraries(planner_common_test PRIVATE recede_planner_test_support GTest::gtest_main
                        recede_warnings)
  gtest_discover_tests(planner_common_test)
endif()
